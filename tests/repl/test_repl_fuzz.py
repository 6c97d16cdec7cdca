"""REPL input fuzzing through a pseudo-terminal (issue 13): seeded random
keyboard bytes (editing keys, history and completion keys, escape sequences,
invalid UTF-8, Ctrl-C storms, Ctrl-D mid-chunk), 1 MB lines, Ctrl-C during
runs and sweeps. The REPL must survive or exit cleanly, stay usable, never
print a sanitizer report, and leave a history file the next session reads.

  test_repl_fuzz.py EXE [--seconds N] [--seed S]

Ctrl-\\ (SIGQUIT) and Ctrl-Z (SIGTSTP) are left out: the terminal turns them
into signals that stop any program, by design. A finding prints the seed and
the last bytes sent, so `--seed S` replays it."""
import argparse, os, random, re, signal, sys, tempfile, time
sys.path.insert(0, os.path.dirname(__file__))
from ptydrive import Session

ap = argparse.ArgumentParser()
ap.add_argument("exe")
ap.add_argument("--seconds", type=float, default=8.0)
ap.add_argument("--seed", type=int, default=None)
args = ap.parse_args()
SEED = args.seed if args.seed is not None else random.SystemRandom().randrange(1 << 31)
rng = random.Random(SEED)
STATE = tempfile.mkdtemp(prefix="camdyn-replfuzz-")
ENV = {"XDG_STATE_HOME": STATE, "HOME": STATE, "NO_COLOR": "1"}
BAD = re.compile(r"AddressSanitizer|LeakSanitizer|runtime error:|Segmentation fault|double free|"
                 r"Default GSL error handler|Aborted|core dumped|panic:")

KEYS = [b"\x01", b"\x02", b"\x05", b"\x06", b"\x08", b"\x0b", b"\x0c", b"\x0e", b"\x10", b"\x12",
        b"\x13", b"\x14", b"\x15", b"\x17", b"\x19", b"\x1f", b"\x7f", b"\t", b"\t\t", b"\r", b"\n",
        b"\x1b[A", b"\x1b[B", b"\x1b[C", b"\x1b[D", b"\x1b[H", b"\x1b[F", b"\x1b[3~", b"\x1b[5~",
        b"\x1br", b"\x1b<", b"\x1b>", b"\x1b.", b"\x1b_", b"\x1bu", b"\x1bl", b"\x1bc", b"\x1bt",
        b"\x1by", b"\x1bb", b"\x1bf", b"\x1bd", b"\x1b\x7f", b"\x18\x15", b"\x18\x18", b"\x1b[200~",
        b"\x1b[201~", b"\x1b[1;5C", b"\x1bO", b"\x1b[", b"\x1b"]
WORDS = [b"camdyn.", b"cam", b"h:", b"tr:run{speed = 100}", b"(", b")", b"{", b"}", b"\"", b"'",
         b"[[", b"]]", b"--", b"#", b"#123", b"function", b"end", b"do", b"return", b"local x = ",
         b"print(", b"mm", b"=", b",", b";", b" ", b"\xc3\x28", b"\xff\xfe", b"\xe2\x82", b"\xf0\x9f\x98\x80",
         b"\x00"]
SETUP = (b"cam = camdyn.cam.eccentric{radius = 20*mm, eccentricity = 5*mm}\n"
         b"tr = camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, tappet_mass = 0.1, "
         b"rocker = {l1 = 0.04, l2 = 0.05}, spring = {stiffness = 2e4}}\n")
LONG_RUN = [b"while true do end\n", b"for i = 1, 1e9 do local t = {} end\n",
            b"tr:run{speed = 100, revolutions = 300}\n",
            b"camdyn.sweep{model = tr, vary = {speed = camdyn.range(100, 300, 400)}, "
            b"run = {revolutions = 20}, measure = {'max:valve.z'}}\n",
            b"coroutine.wrap(function() while true do end end)()\n"]


def chunk():
    r = rng.random()
    if r < 0.45:
        return rng.choice(KEYS)
    if r < 0.75:
        return rng.choice(WORDS)
    if r < 0.80:
        return b"\x03" * rng.randint(1, 6)          # a Ctrl-C storm
    if r < 0.82:
        return b"\x04"                              # Ctrl-D: mid-chunk it drops the chunk
    if r < 0.84:
        return rng.choice(LONG_RUN) + b"\x03" * rng.randint(0, 3)
    if r < 0.845:
        return b"x = '" + b"y" * (1 << 20) + b"'\n"  # a 1 MB line
    return bytes(rng.choice([i for i in range(32, 127)] + [0x80 + i for i in range(128)])
                 for _ in range(rng.randint(1, 8)))


class Finding(Exception):
    pass


def start():
    s = Session(args.exe, env=ENV, cols=rng.choice([40, 80, 120]))
    s.expect(r"> $", timeout=30)
    os.write(s.fd, SETUP)
    s.drain(0.3)
    return s


def alive(s):
    pid, status = os.waitpid(s.pid, os.WNOHANG)
    return pid == 0, status


def check_output(s, log):
    m = BAD.search(s.buf)
    if m:
        raise Finding("the REPL printed %r:\n%s\nlast input: %r" % (m.group(0), s.buf[max(0, m.start() - 2000):m.start() + 3000], log[-40:]))


def main():
    end = time.time() + args.seconds
    sent, sessions, log = 0, 1, []
    s = start()
    try:
        while time.time() < end:
            data = chunk()
            log.append(data[:80])
            try:
                os.write(s.fd, data)
            except OSError:
                pass
            sent += len(data)
            if rng.random() < 0.3:
                s._read(0.01)
            if len(s.buf) > 200000:
                check_output(s, log)
                s.buf, s.seen = s.buf[-20000:], 0
            ok, status = alive(s)
            if not ok:
                s.drain(0.2)
                check_output(s, log)
                if os.WIFSIGNALED(status):
                    raise Finding("the REPL died of signal %d\nlast input: %r\n%s" % (os.WTERMSIG(status), log[-40:], s.buf[-3000:]))
                if os.WEXITSTATUS(status) != 0:
                    raise Finding("the REPL exited with %d\nlast input: %r\n%s" % (os.WEXITSTATUS(status), log[-40:], s.buf[-3000:]))
                os.close(s.fd)
                s = start()          # Ctrl-D on an empty line: a clean exit; go on in a new session
                sessions += 1
        # still usable: stop whatever runs, drop any pending chunk, evaluate
        os.write(s.fd, b"\x03")
        time.sleep(0.3)
        os.write(s.fd, b"\x03")
        s.drain(0.5)
        check_output(s, log)
        os.write(s.fd, b"\x15print('ALIVE' .. 6 * 7)\n")
        s.expect(r"ALIVE42", timeout=20)
        check_output(s, log)
        s.close()
        # the history file loads into the next session
        s = start()
        os.write(s.fd, b"print('NEXT' .. 1 + 1)\n")
        s.expect(r"NEXT2", timeout=20)
        check_output(s, log)
        s.close()
    except AssertionError as e:
        raise Finding("%s\nlast input: %r" % (e, log[-40:]))
    print("repl fuzz: seed %d, %.0f s, %d bytes typed, %d sessions, no finding" % (SEED, args.seconds, sent, sessions))


try:
    main()
except Finding as f:
    print("FINDING (replay with --seed %d):\n%s" % (SEED, f))
    sys.exit(1)
