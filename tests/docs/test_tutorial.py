"""docs/tutorial.md, run as a class would see it, so it cannot drift from the
program. The convention of the tutorial's code blocks:

  ```sh      shell commands, run in a scratch folder with camdyn on PATH (and
             examples/ beside it); `camdyn -i ...` opens the REPL session
             that the lua blocks after it are typed into
  ```lua     typed at the REPL prompt, line by line, on a pseudo-terminal
             of 80 columns (UTF-8, no colour)
  ```        what the class sees: output, never run. Each of its lines must
             appear, in order, in what the block before it printed (spaces
             squeezed; a line that is only "…" stands for lines left out)

A lua block must not print an error unless its output block shows one.
With --dump, prints what each block printed instead of checking.

The numbers in the output blocks are regression values: what a build printed
when the tutorial was written. Matching them says camdyn still prints them,
not that they are right. The physics behind them is held to independent
truth elsewhere: the jump speeds (5193.5, 7347.2, 10392.3 rpm) to their closed
form in tests/lua/test_train.lua, N and M2 at an instant in test_explain.lua
and test_rigid_alpha.lua, the compliant train's modes, damping and surge in
test_compliant*.lua."""
import os, re, shutil, subprocess, sys, tempfile
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "repl"))
from ptydrive import Session

EXE, SRC = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
DUMP = "--dump" in sys.argv
TMP = tempfile.mkdtemp(prefix="camdyn-tutorial-")
BIN = os.path.join(TMP, "bin")
WORK = os.path.join(TMP, "work")
os.makedirs(BIN)
os.makedirs(WORK)
os.symlink(EXE, os.path.join(BIN, "camdyn"))
os.symlink(os.path.join(SRC, "examples"), os.path.join(WORK, "examples"))
ENV = {"PATH": BIN + os.pathsep + os.environ.get("PATH", ""), "HOME": TMP, "XDG_STATE_HOME": TMP,
       "NO_COLOR": "1", "LANG": "C.UTF-8", "LC_ALL": "C.UTF-8", "COLUMNS": "80"}
os.environ.pop("CAMDYN_SHARD", None)
os.chdir(WORK)   # the REPL session (a forked child) and the shell commands run here

TEXT = open(os.path.join(SRC, "docs", "tutorial.md"), encoding="utf-8").read()


def blocks(text):
    """[(kind, body, line number)] of the fenced blocks, in order."""
    out = []
    for m in re.finditer(r"^```(\w*)\n(.*?)^```\s*$", text, re.S | re.M):
        out.append((m.group(1) or "out", m.group(2), text.count("\n", 0, m.start()) + 1))
    return out


def squeeze(s):
    return re.sub(r"\s+", " ", s).strip()


def shown_in(expected, actual):
    """Every line of the output block appears in order in what was printed."""
    lines = [squeeze(l) for l in actual.split("\n")]
    pos = 0
    for want in expected.split("\n"):
        w = squeeze(want)
        if not w or w in ("…", "..."):
            continue
        while pos < len(lines) and w not in lines[pos]:
            pos += 1
        if pos == len(lines):
            return want
        pos += 1
    return None


failures = []
session = None
PROMPT = r"(^|\n)>>? $"


def fail(where, msg):
    failures.append("docs/tutorial.md:%d: %s" % (where, msg))
    print("FAIL docs/tutorial.md:%d: %s" % (where, msg))


def type_lua(body, where):
    if session is None:
        fail(where, "a lua block before any `camdyn -i` shell block")
        return ""
    printed = ""
    for line in body.rstrip("\n").split("\n"):
        session.send(line + "\n")
        try:
            printed += session.expect(PROMPT, timeout=60)
        except AssertionError as e:
            fail(where, "no prompt after %r: %s" % (line, e))
            return printed
    return printed


def run_sh(body, where):
    global session
    printed = ""
    for line in body.rstrip("\n").split("\n"):
        cmd = line.strip()
        if not cmd or cmd.startswith("#"):
            continue
        if re.match(r"camdyn\s+-i\b", cmd):
            if session:
                session.close()
            env = dict(ENV)
            session = Session(EXE, args=cmd.split()[1:], env=env, cols=80)
            printed += session.expect(r"> $", timeout=30)
            continue
        r = subprocess.run(cmd, shell=True, capture_output=True, text=True, env=dict(os.environ, **ENV), timeout=120)
        printed += r.stdout + r.stderr
        if r.returncode != 0:
            fail(where, "`%s` exited with %d:\n%s" % (cmd, r.returncode, r.stdout + r.stderr))
    return printed


items = blocks(TEXT)
assert items, "docs/tutorial.md has no code blocks"
last = None   # (kind, printed, line) of the block an output block refers to
checked = ran = 0
for kind, body, where in items:
    if kind == "out":
        if last is None:
            continue   # shown before anything ran: an illustration
        if DUMP:
            continue
        missing = shown_in(body, last[1])
        if missing is not None:
            fail(where, "not printed by the block at line %d: %r\nit printed:\n%s" % (last[2], missing, last[1]))
        checked += 1
        last = (last[0], last[1], last[2], True)
        continue
    if last is not None and len(last) == 3 and last[0] == "lua" and not DUMP:
        if re.search(r"(^|\n)error: ", last[1]):
            fail(last[2], "an error:\n" + last[1])
    if kind == "lua":
        printed = type_lua(body, where)
    elif kind == "sh":
        printed = run_sh(body, where)
    else:
        fail(where, "unknown block kind %r (use lua, sh, or none for output)" % kind)
        continue
    ran += 1
    if DUMP:
        print("=" * 20, kind, "line", where)
        print(printed)
    last = (kind, printed, where)
if last is not None and len(last) == 3 and last[0] == "lua" and re.search(r"(^|\n)error: ", last[1]):
    fail(last[2], "an error:\n" + last[1])

# the session ends cleanly (Ctrl-D)
if session:
    try:
        session.close()
    except AssertionError as e:
        fail(0, str(e))

# the chapters the issue asks for, and the section kept for the compliant model
for title in ("The paper's mechanism", "The derivation", "Kinematics", "A dynamic run", "quantities and figures",
              "The jump speed", "soft", "Motion laws", "parameter study", "Float, bounce and surge"):
    if not re.search(r"^## .*" + re.escape(title), TEXT, re.M | re.I):
        fail(0, "no chapter about " + title)
for n, line in enumerate(TEXT.split("\n"), 1):
    if len(line) > 80 and not line.startswith("|"):
        fail(n, "longer than 80 columns: " + line)

shutil.rmtree(TMP, ignore_errors=True)
print("%d blocks run, %d outputs checked, %d failures" % (ran, checked, len(failures)))
sys.exit(1 if failures or not checked else 0)
