"""camdyn defines none of the line-editing libraries' functions or variables
(issue 22): the global symbols that the program's own object files define
(nm --defined-only; the linked program also shows the libraries' variables,
copied there by the linker) hold no readline, history or libedit name, so
the libraries' calls reach their own code and readline links statically as
well (it once failed with multiple definitions of the ten functions camdyn
redefined)."""
import re, shutil, subprocess, sys

NAMES = re.compile(r"^(_?rl_\w+|_?readline\w*|add_history|\w*_history(_\w+)?|history_\w+|_?hist_\w+|el_\w+|tok_\w+)$")
nm = shutil.which("nm")
if not nm:
    print("SKIP: no nm (binutils)")
    sys.exit(77)
bad = []
for exe in [p for a in sys.argv[1:] for p in a.split(";") if p]:   # (CMake passes a ;-list)
    out = subprocess.run([nm, "--defined-only", exe], capture_output=True, text=True, check=True).stdout
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[1] in "TDBRCVW" and NAMES.match(parts[2]) and not parts[2].startswith("cd_"):
            bad.append("%s: %s %s" % (exe, parts[1], parts[2]))
for b in bad:
    print("FAIL " + b)
print("%d passed, %d failed" % (0 if bad else 1, 1 if bad else 0))
sys.exit(1 if bad else 0)
