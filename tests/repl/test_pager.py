"""Long output at the REPL on a terminal of known size is paged (issue 19.10):
train:explain{steps = true} one step at a time (Enter for the next, q to
stop), help() a screen at a time with its lines broken between words; Ctrl-C
in the pager keeps the session; scripts, -e, pipes and a terminal without a
size are never paged."""
import fcntl, os, re, struct, subprocess, sys, tempfile, termios
sys.path.insert(0, os.path.dirname(__file__))
from ptydrive import Session, Tests

EXE = sys.argv[1]
ENV = {"NO_COLOR": "1", "LANG": "C.UTF-8", "HOME": tempfile.mkdtemp(prefix="camdyn-pager-")}
P = r"\n> $"
SETUP = ("cam = camdyn.cam.eccentric{radius = 20*mm, eccentricity = 5*mm}; "
         "train = camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, tappet_mass = 0.08, "
         "rocker = {inertia = 4e-5, l1 = 30*mm, l2 = 45*mm}, valve_mass = 0.1, "
         "spring = {stiffness = 30e3, preload = 8*mm}}; h = train:run{speed = 3000*rpm}\n")


def sized(rows=24, cols=80, args=()):
    s = Session(EXE, args=list(args), env=ENV, cols=cols)
    fcntl.ioctl(s.fd, termios.TIOCSWINSZ, struct.pack("HHHH", rows, cols, 0, 0))
    s.expect(r"> $")
    s.send(SETUP)
    s.expect(P)
    return s


def explain_pages_one_step_at_a_time():
    s = sized()
    s.send("train:explain{steps = true}\n")
    out = s.expect(r"-- step 2 of 6: The reduced masses A and B: Enter, q to stop --")
    assert "Step 1 of 6: Kinetic energy" in out and "Step 2 of 6" not in out, out
    s.send("\r")
    out = s.expect(r"-- step 3 of 6: Lagrange's equation of the second kind: Enter, q to stop --")
    assert "Step 2 of 6: The reduced masses A and B" in out and "B = m3 + I40/l1² + m5 (l2/l1)²" in out, out
    s.send("q")
    out = s.expect(r"> $")
    assert "Step 3 of 6" not in out, out
    s.send("1 + 1\n")
    out = s.expect(P)
    assert "\n2\n" in out, out


def help_pages_a_screen_at_a_time_and_never_breaks_a_word():
    s = sized(rows=24, cols=80)
    s.send("help(h)\n")
    out = s.expect(r"-- more \(line \d+ of \d+\): Enter, q to stop --")
    shown = out.split("help(h)\n", 1)[1].split("\n")[:-1]
    assert len(shown) <= 23, "%d lines before the prompt:\n%s" % (len(shown), out)
    s.send(" ")
    out = s.expect(P)
    text = "\n".join(shown) + "\n" + out
    assert "Methods: h:channels" in text and "h:ranges," in text, text
    for line in text.split("\n"):
        assert len(line) <= 80, "a line wider than the terminal: %r" % line
    # the same at 50 columns: lines broken between words, "h:ranges" whole
    s2 = sized(rows=60, cols=50)
    s2.send("help(h)\n")
    out = s2.expect(r"help\(\"h:channels\"\) shows one\.")
    for line in out.split("\n"):
        assert len(line) <= 50 or " " not in line.strip(), "wider than 50: %r" % line
    assert re.search(r"(^|\s)h:ranges,", out), out


def ctrl_c_in_the_pager_keeps_the_session():
    s = sized()
    s.send("train:explain{steps = true}\n")
    s.expect(r"-- step 2 of 6")
    s.send("\x03")
    out = s.expect(r"> $")
    assert "Step 2 of 6" not in out and "error" not in out, out
    s.send("print(21 * 2)\n")
    out = s.expect(P)
    assert "42" in out, out


def short_output_is_not_paged():
    s = sized(rows=40)
    s.send("train:explain()\n")
    out = s.expect(P)
    assert "Enter, q to stop" not in out and "contact force N" in out, out


def scripts_pipes_and_sizeless_terminals_are_not_paged():
    # -e and a script on a sized terminal
    d = tempfile.mkdtemp(prefix="camdyn-pager-")
    script = os.path.join(d, "s.lua")
    with open(script, "w") as f:
        f.write(SETUP.replace("; ", "\n") + "train:explain{steps = true}\nhelp(h)\nprint('END')\n")
    for args in (["-e", SETUP.replace("\n", "") + "; train:explain{steps = true}; print('END')"], [script]):
        s = Session(EXE, args=args, env=ENV, cols=80)
        fcntl.ioctl(s.fd, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 80, 0, 0))
        out = s.expect(r"END")
        assert "Enter, q to stop" not in out and "Step 6 of 6" in out, out
    # a pipe
    p = subprocess.run([EXE], input=SETUP + "train:explain{steps = true}\nhelp(h)\n", capture_output=True,
                       text=True, env=dict(os.environ, **ENV), timeout=60)
    assert "Enter, q to stop" not in p.stdout and "Step 6 of 6" in p.stdout and "Methods: h:channels" in p.stdout
    # a pseudo-terminal without a size (as the other REPL tests drive it)
    s = Session(EXE, env=ENV, cols=80)
    s.expect(r"> $")
    s.send(SETUP)
    s.expect(P)
    s.send("train:explain{steps = true}\n")
    out = s.expect(r"agrees: N = [\d.]+ N")
    assert "Enter, q to stop" not in out, out


t = Tests()
for fn in (explain_pages_one_step_at_a_time, help_pages_a_screen_at_a_time_and_never_breaks_a_word,
           ctrl_c_in_the_pager_keeps_the_session, short_output_is_not_paged,
           scripts_pipes_and_sizeless_terminals_are_not_paged):
    t.run(fn)
t.done()
