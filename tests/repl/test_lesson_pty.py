"""A lesson on a real pseudo-terminal at 80 columns: the lesson REPL survives
Ctrl-C (in Lua code, in a simulation, at the prompt) and errors, as the
normal REPL does, and the lesson goes on at the same step."""
import os, sys, tempfile
sys.path.insert(0, os.path.dirname(__file__))
from ptydrive import Session, Tests

EXE = sys.argv[1]
STATE = tempfile.mkdtemp(prefix="camdyn-lesson-")
ENV = {"XDG_STATE_HOME": STATE, "HOME": STATE, "NO_COLOR": "1", "LANG": "C.UTF-8"}
P = r"\n> $"


def lesson(name="basics"):
    s = Session(EXE, args=["--lesson", name], env=ENV, cols=80)
    s.expect(r"step 1 of \d+")
    s.expect(r"> $")
    return s


def ctrl_c_in_a_lesson_keeps_the_lesson():
    s = lesson()
    s.send("\n"); out = s.expect(P)
    assert "step 2 of 16" in out, out
    # a runaway loop, stopped: reported, counted as not yet, same step
    s.send("while true do end\n")
    s.drain(0.5)
    s.send("\x03"); out = s.expect(P, timeout=20)
    assert "interrupted" in out and "Not yet: that gave an error" in out, out
    # a long simulation, stopped the same way
    s.send("hh = train:run{torque = 0, omega0 = 300, t_end = 2000, step = 1e-3, rtol = 1e-12, atol = 1e-12, max_steps = 1e9}\n")
    s.drain(0.8)
    s.send("\x03"); out = s.expect(P, timeout=20)
    assert "interrupted" in out, out
    # Ctrl-C at the prompt clears the line, and is no answer
    s.send("train:nothing_here"); s.send("\x03"); out = s.expect(r"> $")
    assert "Not yet" not in out, out
    # an error, then the right answer: the lesson goes on
    s.send("camdyn.cam.eccentric{radius = 20*mm, eccentricity = 25*mm}\n"); out = s.expect(P)
    assert "eccentricity must be smaller than radius" in out and "Not yet" in out, out
    s.send("train\n"); out = s.expect(P)
    assert "✓" in out and "step 3 of 16" in out, out
    s.close()


def every_line_fits_80_columns():
    s = lesson("laws")
    out = s.drain(0.3)
    for step in range(4):
        s.send("lesson.skip()\n"); out += s.expect(P)
    for line in out.split("\n"):
        assert len(line) <= 80, "longer than 80 columns: %r" % line
    s.close()


def progress_survives_a_killed_session():
    s = lesson("derivation")
    s.send("train:explain{steps = true}\n"); out = s.expect(P)
    assert "step 2 of" in out, out
    os.kill(s.pid, 9)
    os.waitpid(s.pid, 0)
    os.close(s.fd)
    s = Session(EXE, args=["--lesson", "derivation"], env=ENV, cols=80)
    out = s.expect(r"> $")
    assert "Welcome back: step 2 of" in out, out
    s.close()


t = Tests()
for fn in (ctrl_c_in_a_lesson_keeps_the_lesson, every_line_fits_80_columns, progress_survives_a_killed_session):
    t.run(fn)
t.done()
