"""The REPL without a line-editing library (CAMDYN_LINE_EDITOR=none): a line
of any length is one line (it was cut into 8 KB chunks, each run alone),
multi-line chunks, Ctrl-C at the prompt and in a loop, the history file."""
import os, subprocess, sys, tempfile, time
sys.path.insert(0, os.path.dirname(__file__))
from ptydrive import Session, Tests, line_editor

EXE = sys.argv[1]
STATE = tempfile.mkdtemp(prefix="camdyn-plain-")
ENV = {"XDG_STATE_HOME": STATE, "HOME": STATE, "NO_COLOR": "1"}
P = r"\n> $"


def a_long_line_is_one_line():
    # on a pipe (a terminal's line discipline holds 4 KB a line): -i reads it as the REPL
    line = "x = '" + "y" * 100000 + "'"
    kept = "z = '" + "w" * 20000 + "'"    # (entries over 64 KB are not kept in the history file)
    p = subprocess.run([EXE, "-i", "-e", ""], input=line + "\nprint(#x)\n" + kept + "\nfunction f()\nreturn 7 end\nprint(f())\n",
                       capture_output=True, text=True, env=dict(os.environ, **ENV), timeout=60)
    assert p.returncode == 0, p.stderr
    assert "\n100000\n" in p.stdout.replace("> ", "\n") and "\n7\n" in p.stdout.replace("> ", "\n").replace(">> ", "\n"), p.stdout[-300:]
    assert "error" not in p.stderr, p.stderr[:300]
    with open(os.path.join(STATE, "camdyn", "history")) as f:
        entries = f.read().split("\n")
    assert kept in entries and "function f()\\nreturn 7 end" in entries, [e[:40] for e in entries]


def ctrl_c_cancels_the_line_and_stops_a_loop():
    s = Session(EXE, env=ENV)
    s.expect(r"> $")
    s.send("this is not lua")
    time.sleep(0.2)
    s.send("\x03"); s.expect(r"> $")
    s.send("1 + 2\n"); out = s.expect(P)
    assert "\n3" in out.replace("\r", "") and "syntax" not in out, out
    s.send("while true do end\n")
    s.drain(0.5)
    s.send("\x03"); out = s.expect(P, timeout=10)
    assert "interrupted" in out, out
    s.send("6 * 7\n"); out = s.expect(P)
    assert "42" in out, out
    s.close()


if line_editor(EXE) != "plain line input":
    print("FAIL: %s is built with %s, not plain line input" % (EXE, line_editor(EXE)))
    sys.exit(1)
t = Tests()
for fn in (a_long_line_is_one_line, ctrl_c_cancels_the_line_and_stops_a_loop):
    t.run(fn)
t.done()
