"""The REPL as a new user meets it (issue 9): labelled values with units while
scripts get plain numbers, laws that print as laws, help on laws, units and
topics, a hint for help(h:max), completion that hides internals and completes
inside a string only what that call accepts. Run at 80 columns."""
import os, re, sys, tempfile
sys.path.insert(0, os.path.dirname(__file__))
from ptydrive import Session, Tests

EXE = sys.argv[1]
STATE = tempfile.mkdtemp(prefix="camdyn-trust-")
ENV = {"XDG_STATE_HOME": STATE, "HOME": STATE, "NO_COLOR": "1", "LANG": "C.UTF-8"}
P = r"\n> $"
SETUP = ("cam = camdyn.cam.eccentric{radius = 20*mm, eccentricity = 5*mm}\n"
         "train = camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, tappet_mass = 0.08, "
         "rocker = {inertia = 4e-5, l1 = 30*mm, l2 = 45*mm}, valve_mass = 0.1, "
         "spring = {stiffness = 30e3, preload = 8*mm}}\n"
         "h = train:run{speed = 3000*rpm, revolutions = 2}\n")


def session():
    s = Session(EXE, env=ENV, cols=80)
    s.expect(r"> $")
    for line in SETUP.splitlines():
        s.send(line + "\n"); s.expect(P)
    return s


def values_print_labelled_with_units():
    s = session()
    s.send('h:max("valve.z")\n'); out = s.expect(P)
    assert "max valve.z = 15.00 mm at t = 10.00 ms" in out, out
    s.send('h:min("contact.force")\n'); out = s.expect(P)
    assert "min contact.force = 531.8 N" in out, out
    s.send("train:jump_speed()\n"); out = s.expect(P)
    assert "jump speed 7347" in out and "rpm" in out, out
    s.send("cam:check()\n"); out = s.expect(P)
    assert "cam check" in out and "min convex radius   20.0 mm" in out and "max lift            10.0 mm" in out, out
    s.send("h:at_angle(90*deg)\n"); out = s.expect(P)
    assert re.search(r"valve\.z +7\.500 mm", out) and re.search(r"spring\.force +465\.0 N", out), out
    for line in out.splitlines():
        assert len(line) <= 80, "wider than 80: %r" % line
    # scripts (and Lua code) still get plain numbers
    s.send('local v, t = h:max("valve.z"); return math.type(v), v / mm\n'); out = s.expect(P)
    assert "float\t15" in out, out
    s.send('h:max("valve.z") / mm\n'); out = s.expect(P)
    assert "\n15\n" in out, out
    s.close()


def laws_help_and_hints():
    s = session()
    s.send('camdyn.law("cycloidal")\n'); out = s.expect(P)
    assert "law cycloidal" in out and "userdata" not in out, out
    s.send('help(camdyn.law("cycloidal"))\n'); out = s.expect(P)
    assert "normalized motion law" in out and "law:peaks" in out, out
    s.send("help(camdyn.units)\n"); out = s.expect(P)
    assert "rpm" in out and "Multiply to convert in" in out, out
    for topic, word in (("shard", "--shard 3/16"), ("contact_lost", "h.contact_lost"),
                        ("measure", "max:<channel>"), ("energy", "energy.total")):
        s.send('help("%s")\n' % topic); out = s.expect(P)
        assert word in out, (topic, out)
    s.send("help(h:max)\n"); out = s.expect(P)
    assert "help(h.max)" in out, out
    s.send("help(h.max)\n"); out = s.expect(P)
    assert "true maximum" in out, out
    s.close()


def close(s):
    """Ends the completed string and the call: readline closes a quote it
    completed in some cases, not in others."""
    if s.drain(0.3).endswith('"'):
        s.send(")\n")
    else:
        s.send('")\n')


def completion_hides_internals_and_knows_the_call():
    s = session()
    s.send("camdyn.\t\t"); out = s.read_for(1.0)
    assert "valvetrain" in out and "_raise" not in out and "_types" not in out, out
    s.send("\x15")   # clear the line
    s.send("h:\t\t"); out = s.read_for(1.0)
    assert "max" in out and "__" not in out, out
    s.send("\x15")
    s.send('res = camdyn.sweep{model = train, vary = {speed = {100, 200}}, run = function(p) return {speed = p.speed} end, '
           'measure = {"min:contact.force"}}\n'); s.expect(P)
    s.send('res:get("sp\t'); s.expect(r'res:get\("speed')
    close(s)
    out = s.expect(P)
    assert "104.7" in out or "100" in out, out
    s.send('res:best("\t'); s.expect(r'res:best\("min:contact\.force')
    close(s)
    s.expect(P)
    s.send('h:get("valve.\t\t'); out = s.read_for(1.0)
    assert "valve.z" in out and "min:" not in out, out
    s.send("\x15")
    s.send('print("valve.\t\t'); out = s.read_for(1.0)
    assert "valve.z" not in out.replace('print("valve.', ''), out   # a print takes no channel
    s.send("\x15\n"); s.expect(P)
    s.close()


def animation_fits_a_lecture_terminal():
    """80x24: one fixed scale, every line cleared, the frame fits the rows, and
    Ctrl-C stops it quietly."""
    import fcntl, struct, termios, select, time, re
    s = session()
    fcntl.ioctl(s.fd, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 80, 0, 0))
    s.drain(0.2)
    s.send("train:animate{speed = 1*rpm}\n")
    raw, end = b"", time.time() + 1.5
    while time.time() < end:
        r, _, _ = select.select([s.fd], [], [], 0.1)
        if r:
            raw += os.read(s.fd, 65536)
    text = raw.decode("utf-8", "replace")
    frames = text.split("\x1b[H")[2:-1]     # whole frames (the first clears the screen)
    assert len(frames) >= 5, text[-500:]
    heights = set()
    for f in frames:
        lines = f.split("\n")
        body = [l for l in lines if l.strip("\x1b[KJ\r ")]
        assert len(lines) <= 24, "a frame of %d lines scrolls an 80x24 terminal" % len(lines)
        for l in lines[:-1]:
            assert l.endswith("\x1b[K") or l.endswith("\x1b[K\r"), "every line is cleared: %r" % l
            assert len(re.sub(r"\x1b\[[0-9;?]*[A-Za-z]|\r", "", l)) <= 80, "wider than 80: %r" % l
        heights.add(len(body))
    assert len(heights) == 1, "one fixed scale: every frame as tall (%s)" % heights
    s.send("\x03")
    out = s.expect(r"> $", timeout=5)   # (the frames before were read raw, above)
    assert "error" not in out and "interrupted" not in out, out
    s.send("1 + 1\n"); out = s.expect(P)
    assert "\n2\n" in out, out
    s.close()


t = Tests()
for fn in (values_print_labelled_with_units, laws_help_and_hints, completion_hides_internals_and_knows_the_call,
           animation_fits_a_lecture_terminal):
    t.run(fn)
t.done()
