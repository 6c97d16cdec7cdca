"""camdyn.1: groff renders it without warnings, man -l at 80 columns too, it
names every option `camdyn -h` lists (and --shard's environment variable),
its FILES are the ones the program writes, and cmake --install puts it in
share/man/man1."""
import os, re, shutil, subprocess, sys, tempfile

EXE, SRC, BUILD = sys.argv[1], sys.argv[2], sys.argv[3]
PAGE = os.path.join(SRC, "camdyn.1")
failed = 0


def check(cond, what):
    global failed
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failed += 1


groff = shutil.which("groff")
check(groff is not None, "groff is installed (DEB_PKGS has groff-base)")
if groff:
    r = subprocess.run([groff, "-man", "-Tutf8", "-ww", "-z", PAGE], capture_output=True, text=True)
    check(r.returncode == 0 and r.stderr == "", "groff -ww renders camdyn.1 without warnings: " + r.stderr)
    r = subprocess.run([groff, "-man", "-Tutf8", "-rLL=78n", PAGE], capture_output=True, text=True)
    text = re.sub(r".\x08", "", r.stdout)
    check(all(len(l) <= 80 for l in text.splitlines()), "the page fits 80 columns")
    for section in ("NAME", "SYNOPSIS", "DESCRIPTION", "OPTIONS", "THE REPL", "ENVIRONMENT", "FILES",
                    "EXAMPLES", "SEE ALSO"):
        check(re.search(r"^" + section + r"$", text, re.M) is not None, "section " + section)
    usage = subprocess.run([EXE, "-h"], capture_output=True, text=True).stdout
    for opt in re.findall(r"^\s+(-[-\w]+)", usage, re.M):
        check(re.search(r"(^|[\s,])" + re.escape(opt) + r"\b", text) is not None, "the page documents " + opt)
    for word in ("CAMDYN_SHARD", "--shard=", "--lesson=", "XDG_STATE_HOME", "camdyn/history", "camdyn/lessons",
                 "Ctrl-C", "Tab", "lesson.list()", "NO_COLOR", "COLUMNS"):
        check(word in text, "the page mentions " + word)
man = shutil.which("man")
skipped = []
if not man:
    skipped.append("man not installed: man -l not tried")
    print("SKIP " + skipped[-1])
else:
    r = subprocess.run([man, "--warnings", "-l", PAGE], capture_output=True, text=True,
                       env=dict(os.environ, MANWIDTH="80", MANPAGER="cat", PAGER="cat"))
    check(r.returncode == 0 and "warning" not in r.stderr, "man -l renders it: " + r.stderr[:300])

prefix = tempfile.mkdtemp(prefix="camdyn-install-")
r = subprocess.run(["cmake", "--install", BUILD, "--prefix", prefix], capture_output=True, text=True)
installed = os.path.join(prefix, "share", "man", "man1", "camdyn.1")
check(r.returncode == 0 and os.path.isfile(installed), "cmake --install puts share/man/man1/camdyn.1: " + r.stderr)
shutil.rmtree(prefix, ignore_errors=True)
print("%d failed%s" % (failed, "".join(", skipped: " + s for s in skipped)))
# a missing optional program is a skip for CTest (SKIP_RETURN_CODE 77), never a pass
sys.exit(1 if failed else 77 if skipped else 0)
