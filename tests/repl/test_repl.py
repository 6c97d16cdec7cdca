"""The REPL through a real pseudo-terminal: printing, multi-line input, tab
completion, Ctrl-C in Lua code and in a simulation, history across sessions."""
import os, sys, tempfile
sys.path.insert(0, os.path.dirname(__file__))
from ptydrive import Session, Tests

EXE = sys.argv[1]
STATE = tempfile.mkdtemp(prefix="camdyn-repl-")
ENV = {"XDG_STATE_HOME": STATE, "HOME": STATE, "NO_COLOR": "1"}
P = r"\n> $"   # a fresh prompt


def session():
    s = Session(EXE, env=ENV)
    s.expect(r"help\(\) for a guide")
    s.expect(r"> $")
    return s


def expressions_print_their_values():
    s = session()
    s.send("x = 42\n"); s.expect(P)
    s.send("x\n"); out = s.expect(P)
    assert "\n42\n" in out, out
    s.send("1, 'a', nil\n"); out = s.expect(P)
    assert "1\ta\tnil" in out, out
    s.send("{1, 2, name = 'n', sub = {k = true}}\n"); out = s.expect(P)
    assert '{1, 2, name = "n", sub = {k = true}}' in out, out
    s.send("x;\n"); out = s.expect(P)
    assert "42" not in out.split("\n", 1)[1], out
    s.send("camdyn.cam.eccentric{radius = 20*mm, eccentricity = 5*mm}\n"); out = s.expect(P)
    assert "eccentric disc R 20.0 mm" in out, out
    s.close()


def multi_line_chunks_continue():
    s = session()
    s.send("function f(a)\n"); s.expect(r">> $")
    s.send("  return a * 2\n"); s.expect(r">> $")
    s.send("end\n"); s.expect(P)
    s.send("f(21)\n"); out = s.expect(P)
    assert "\n42\n" in out, out
    s.close()


def errors_print_and_the_session_goes_on():
    s = session()
    s.send("y = 7\n"); s.expect(P)
    s.send("camdyn.cam.eccentric{radius = 20*mm, eccentricity = 25*mm}\n"); out = s.expect(P)
    assert "error: camdyn.cam.eccentric: eccentricity must be smaller than radius (got 0.025 >= 0.02)" in out, out
    s.send("y + 1\n"); out = s.expect(P)
    assert "\n8\n" in out, out
    s.close()


def tab_completes_fields_and_methods():
    s = session()
    s.send("camdyn.un\t"); s.expect(r"camdyn\.units")
    s.send(".rp\t"); s.expect(r"rpm")
    s.send("\n"); out = s.expect(P)
    assert "0.10471975" in out, out
    s.send("c = camdyn.cam.eccentric{radius = 20*mm, eccentricity = 5*mm}\n"); s.expect(P)
    s.send("c:curv\t"); s.expect(r"c:curvature_radius")
    s.send("(0)\n"); out = s.expect(P)
    assert "0.02" in out, out
    # inside a string: channel names
    s.send("'contact.fo\t"); s.expect(r"rce")
    s.send("'\n"); out = s.expect(P)
    assert "contact.force" in out, out
    s.close()


def ctrl_c_stops_a_loop_and_keeps_state():
    s = session()
    s.send("kept = 'still here'\n"); s.expect(P)
    s.send("while true do end\n")
    s.drain(0.5)
    s.send("\x03"); out = s.expect(P)
    assert "interrupted" in out, out
    s.send("kept\n"); out = s.expect(P)
    assert "still here" in out, out
    s.close()


def ctrl_c_stops_a_simulation():
    s = session()
    s.send("cam = camdyn.cam.eccentric{radius = 20*mm, eccentricity = 5*mm}\n"); s.expect(P)
    s.send("train = camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, tappet_mass = 0.08, "
           "rocker = {l1 = 30*mm, l2 = 45*mm}, valve_mass = 0.1, spring = {stiffness = 3e4, preload = 8*mm}}\n")
    s.expect(P)
    s.send("h = train:run{torque = 0, omega0 = 300, t_end = 2000, step = 1e-3, rtol = 1e-12, atol = 1e-12, max_steps = 1e9}\n")
    s.drain(0.8)
    s.send("\x03"); out = s.expect(P, timeout=20)
    assert "interrupted" in out, out
    s.send("tostring(train):sub(1, 10)\n"); out = s.expect(P)
    assert "valvetrain" in out, out
    s.send("h\n"); out = s.expect(P)
    assert "nil" in out, out
    s.close()


def ctrl_c_at_the_prompt_clears_the_line():
    s = session()
    s.send("this is not lua")
    s.send("\x03"); s.expect(r"> $")
    s.send("function g()\n"); s.expect(r">> $")
    s.send("\x03"); s.expect(r"> $")
    s.send("1 + 2\n"); out = s.expect(P)
    assert "\n3\n" in out and "syntax" not in out, out
    s.close()


def history_persists_across_sessions():
    s = session()
    s.send("marker = 123\n"); s.expect(P)
    s.send("function twice(a)\n"); s.expect(r">> $")
    s.send("return 2 * a\n"); s.expect(r">> $")
    s.send("end\n"); s.expect(P)
    s.close()
    path = os.path.join(STATE, "camdyn", "history")
    text = open(path).read()
    assert "marker = 123" in text, text
    s = session()
    s.send("\x1b[A"); s.expect(r"end")   # the whole multi-line chunk comes back as one entry
    s.send("\n"); s.expect(P)
    s.send("twice(21)\n"); out = s.expect(P)
    assert "\n42\n" in out, out
    s.send("\x1b[A\x1b[A\x1b[A"); s.expect(r"marker = 123")
    s.send("\n"); s.expect(P)
    s.send("marker\n"); out = s.expect(P)
    assert "123" in out, out
    s.close()


def a_key_stops_an_animation():
    s = session()
    s.send("cam = camdyn.cam.eccentric{radius = 20*mm, eccentricity = 5*mm}\n"); s.expect(P)
    s.send("train = camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, rocker = {l1 = 30*mm, l2 = 45*mm}, "
           "valve_mass = 0.1, spring = {stiffness = 3e4, preload = 8*mm}}\n"); s.expect(P)
    s.send("train:animate{speed = 1*rpm, width = 40}\n")   # a minute a revolution
    frames = s.read_for(1.0)
    assert frames.count("\u03c6 = ") >= 5, frames[-300:]    # it is playing: a title a frame
    s.send("q")
    s.expect(r"> $", timeout=5)
    s.send("1 + 1\n"); out = s.expect(P)
    assert "\n2\n" in out, out
    s.close()


def help_shows_the_docs():
    s = session()
    s.send("help(camdyn.valvetrain)\n"); out = s.expect(P)
    assert "spring.stiffness" in out and "I20" in out, out
    s.send("help()\n"); out = s.expect(P)
    assert "Tab completes" in out, out
    s.close()


t = Tests()
for fn in (expressions_print_their_values, multi_line_chunks_continue, errors_print_and_the_session_goes_on,
           tab_completes_fields_and_methods, ctrl_c_stops_a_loop_and_keeps_state, ctrl_c_stops_a_simulation,
           ctrl_c_at_the_prompt_clears_the_line, history_persists_across_sessions, a_key_stops_an_animation,
           help_shows_the_docs):
    t.run(fn)
t.done()
