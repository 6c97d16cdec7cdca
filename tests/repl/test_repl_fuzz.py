"""REPL input fuzzing through a pseudo-terminal (issue 13): seeded random
keyboard bytes (editing keys, history and completion keys, escape sequences,
invalid UTF-8, Ctrl-C storms, Ctrl-D mid-chunk), pasted 1 MB lines, Ctrl-C
during runs and sweeps. The REPL must survive or exit cleanly, stay usable, never
print a sanitizer report, and leave a history file the next session reads.

  test_repl_fuzz.py EXE [--seconds N] [--seed S]

Ctrl-\\ (SIGQUIT) and Ctrl-Z (SIGTSTP) are left out: the terminal turns them
into signals that stop any program, by design; so is Ctrl-S, which stops the
terminal's output until a Ctrl-Q that a full input queue would hold back. A megabyte is pasted (as
terminals send a paste, bracketed) at a fresh prompt and run (paste_megabyte). A finding prints the seed and
the last bytes sent, so `--seed S` replays it."""
import argparse, os, random, re, signal, sys, tempfile, time
sys.path.insert(0, os.path.dirname(__file__))
from ptydrive import Session, line_editor, sanitizer_env

ap = argparse.ArgumentParser()
ap.add_argument("exe")
ap.add_argument("--seconds", type=float, default=8.0)
ap.add_argument("--seed", type=int, default=None)
ap.add_argument("--no-ctrl-c", action="store_true", help="type no Ctrl-C (and start nothing that needs one)")
args = ap.parse_args()
SEED = args.seed if args.seed is not None else random.SystemRandom().randrange(1 << 31)
rng = random.Random(SEED)
STATE = tempfile.mkdtemp(prefix="camdyn-replfuzz-")
# the line editor's own bugs, per library and version (tests/repl/supp/, each with its reason)
SUPP_ENV = sanitizer_env(args.exe)
ENV = {"XDG_STATE_HOME": STATE, "HOME": STATE, "NO_COLOR": "1",
       # a sanitizer's report goes to a file too: the terminal's copy may scroll away
       # (whole allocation stacks, so that a suppression sees readline's frames)
       "ASAN_OPTIONS": SUPP_ENV.get("ASAN_OPTIONS", os.environ.get("ASAN_OPTIONS", "")) +
                       ":fast_unwind_on_malloc=0:log_path=" + os.path.join(STATE, "asan"),
       "UBSAN_OPTIONS": os.environ.get("UBSAN_OPTIONS", "") + ":log_path=" + os.path.join(STATE, "ubsan"),
       "LSAN_OPTIONS": SUPP_ENV.get("LSAN_OPTIONS", os.environ.get("LSAN_OPTIONS", ""))}


def sanitizer_reports():
    out = []
    for name in sorted(os.listdir(STATE)):
        if name.startswith(("asan.", "ubsan.")):
            with open(os.path.join(STATE, name), errors="replace") as f:
                text = f.read()
            # LeakSanitizer lists the suppressions it used (readline's own
            # leaks, tests/repl/supp/*.lsan) in the log even when nothing
            # else is wrong: that alone is no report
            if "ERROR:" in text or "runtime error" in text or "WARNING:" in text:
                out.append(text)
    return "\n".join(out)
BAD = re.compile(r"AddressSanitizer|LeakSanitizer|runtime error:|Segmentation fault|double free|"
                 r"Default GSL error handler|Aborted|core dumped|panic:")

KEYS = [b"\x01", b"\x02", b"\x05", b"\x06", b"\x08", b"\x0b", b"\x0c", b"\x0e", b"\x10", b"\x12",
        b"\x14", b"\x15", b"\x17", b"\x19", b"\x1f", b"\x7f", b"\t", b"\t\t", b"\r", b"\n",
        b"\x1b[A", b"\x1b[B", b"\x1b[C", b"\x1b[D", b"\x1b[H", b"\x1b[F", b"\x1b[3~", b"\x1b[5~",
        b"\x1br", b"\x1b<", b"\x1b>", b"\x1b.", b"\x1b_", b"\x1bu", b"\x1bl", b"\x1bc", b"\x1bt",
        b"\x1by", b"\x1bb", b"\x1bf", b"\x1bd", b"\x1b\x7f", b"\x18\x15", b"\x18\x18", b"\x1b[200~",
        b"\x1b[201~", b"\x1b[1;5C", b"\x1bO", b"\x1b[", b"\x1b",
        # history moves and searches (review: the undo-list owners), revert-line, operate-and-get-next
        b"\x1b[6~", b"\x1bp", b"\x1bn", b"\x1b\x12", b"\x0f", b"\x18\x12", b"\x1b\n"]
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
    c = raw_chunk()
    if args.no_ctrl_c:
        c = c.replace(b"\x03", b"")
        if any(c.startswith(l[:10]) for l in LONG_RUN):
            c = b""
    return c


def raw_chunk():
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
        # a pasted megabyte (terminals bracket a paste), or a long typed line
        if rng.random() < 0.5:
            return MEGABYTE
        return b"\x07\x07x = '" + b"y" * 8192 + b"'\n"
    return bytes(rng.choice([i for i in range(32, 127)] + [0x80 + i for i in range(128)])
                 for _ in range(rng.randint(1, 8)))


PASTE_LEN = 1 << 20
MEGABYTE = b"\x1b[200~x = '" + b"y" * PASTE_LEN + b"'\x1b[201~\n#x\n"
if line_editor(args.exe).startswith("libedit"):
    # libedit never turns bracketed paste on (a terminal sends a paste as
    # keys) and redraws the whole line at each character: 16 KB take half a
    # second, 64 KB over a minute (docs/manual.md, "Known line-editor bugs")
    PASTE_LEN = 12000
    MEGABYTE = b"x = '" + b"y" * PASTE_LEN + b"'\n#x\n"


def paste_megabyte(s, log):
    """A megabyte pasted at a fresh prompt, then Enter: readline redraws a
    line at many keys (and a history search's prompt at every key), so a
    megabyte left in the line while random keys edit it takes hours; pasted
    and run, it must take seconds."""
    def ended():   # a Ctrl-D earlier in the stream: the main loop goes on in a new session
        time.sleep(0.5)
        ok, _ = alive(s)
        return not ok
    send(s, b"\x03", log)
    time.sleep(0.2)
    def ready(timeout):
        try:
            s.expect(r"READY1\n> $", timeout=timeout)
            return True
        except AssertionError:
            return False
    send(s, b"\x03\x15print('READY' .. 1)\n", log)   # typed ahead if something still runs
    if not ready(20):
        if ended():
            return
        # A typed Ctrl-C queued behind input the terminal's line discipline has
        # not taken in (a megabyte typed while an endless loop ran: the line
        # buffer is full) never becomes a signal, for any program: the kernel's
        # tty, not camdyn (a SIGINT sent as a signal stops the loop at once).
        # Then the typed-ahead line may have gone into what the random keys
        # left open (a search, a paste that swallowed a megabyte): typed
        # again, as a user would, at a prompt that answers.
        os.kill(s.pid, signal.SIGINT)
        if not ready(20):
            send(s, b"\x07\x07\x03\x15print('READY' .. 1)\n", log)
            if not ready(30):
                if ended():
                    return
                debug_hang(s)
                raise AssertionError("after Ctrl-C the REPL did not come back; the screen ends %r" % s.buf[-600:])
    send(s, MEGABYTE, log)
    try:
        s.expect(r"\n%d\n" % PASTE_LEN, timeout=120)
    except AssertionError:
        if ended():
            return
        raise AssertionError("a pasted megabyte did not run: the screen ends %r" % s.buf[-600:])


class Finding(Exception):
    pass


SCREEN = open(os.path.join(STATE, "screen.log"), "w", errors="replace")   # everything the REPL printed


class LoggedSession(Session):
    def _read(self, timeout):
        before = len(self.buf)
        r = Session._read(self, timeout)
        if len(self.buf) > before:
            SCREEN.write(re.sub("y{100,}", "y...y", self.buf[before:]))
        return r


def start():
    s = LoggedSession(args.exe, env=ENV, cols=rng.choice([40, 80, 120]))
    s.expect(r"> $", timeout=60)
    os.set_blocking(s.fd, False)
    send(s, SETUP)
    s.drain(0.3)
    return s


def debug_hang(s):
    """Where a stalled REPL is, for a developer (CAMDYN_FUZZ_GDB=1)."""
    if not os.environ.get("CAMDYN_FUZZ_GDB"):
        return
    t0, got = time.time(), 0
    while time.time() - t0 < 5:
        try:
            got += len(os.read(s.fd, 1 << 20))
        except (BlockingIOError, OSError):
            time.sleep(0.01)
    print("output while stalled: %.0f bytes/s" % (got / 5.0))
    os.system("gdb -batch -p %d -ex 'bt 12' -ex 'print (int)rl_end' -ex 'print (int)rl_point' -ex 'print/x (unsigned long)rl_readline_state' -ex 'print (int)history_length' -ex 'print (int)strlen(rl_display_prompt)' -ex 'print (int)_rl_horizontal_scroll_mode' -ex 'print (int)_rl_screenwidth' -ex 'print (int)_rl_screenheight' -ex 'x/s rl_line_buffer+rl_end-40' -ex 'x/s rl_line_buffer' 2>&1 | grep -v '^\[' | tail -20" % s.pid)


def send(s, data, log=None):
    """Types data while reading what the REPL prints (a full pty in both
    directions would deadlock). A REPL that takes nothing for 20 s gets a
    Ctrl-C as a signal (a typed one waits behind the full queue); one that
    still takes nothing for 60 s hangs: a finding."""
    i, stalled = 0, time.time()
    kicked = False
    while i < len(data):
        try:
            n = os.write(s.fd, data[i:i + 4096])
            i += n
            stalled, kicked = time.time(), False
        except (BlockingIOError, InterruptedError):
            pass
        except OSError:
            return          # the REPL has gone: the caller finds out how
        s._read(0.002)
        if len(s.buf) > 400000:
            check_output(s, log or [])
            s.buf, s.seen = s.buf[-20000:], 0
        if time.time() - stalled > 1 and not alive(s)[0]:
            return          # it has ended (a Ctrl-D): the caller finds out how
        if not kicked and time.time() - stalled > 20:
            os.kill(s.pid, signal.SIGINT)
            kicked = True
        if time.time() - stalled > 60:
            debug_hang(s)
            raise Finding("the REPL took no input for 60 s (a hang)\nlast input: %r\n%s" % ((log or [])[-40:], s.buf[-3000:]))


def alive(s):
    """(running, wait status); a child already reaped keeps its status."""
    if getattr(s, "exit_status", None) is not None:
        return False, s.exit_status
    pid, status = os.waitpid(s.pid, os.WNOHANG)
    if pid:
        s.exit_status = status
    return pid == 0, status


def check_output(s, log):
    rep = sanitizer_reports()
    if rep:
        raise Finding("a sanitizer report:\n%s\nlast input: %r" % (rep[:12000], log[-40:]))
    m = BAD.search(s.buf)
    if m:
        raise Finding("the REPL printed %r:\n%s\nlast input: %r" % (m.group(0), s.buf[max(0, m.start() - 2000):m.start() + 3000], log[-40:]))


def finish(s, log):
    """Ctrl-D at a fresh prompt ends the session cleanly."""
    s.expect(r"> $", timeout=20)
    send(s, b"\x04", log)
    end = time.time() + 20
    while time.time() < end:
        ok, status = alive(s)
        if not ok:
            os.close(s.fd)
            if os.WIFSIGNALED(status) or os.WEXITSTATUS(status) != 0:
                raise Finding("the REPL ended with status %d on Ctrl-D" % status)
            return
        s._read(0.1)
    debug_hang(s)
    raise Finding("the REPL did not exit on Ctrl-D; the screen ends %r" % s.buf[-600:])


def main():
    end = time.time() + args.seconds
    sent, sessions, log = 0, 1, []
    s = start()
    try:
        while time.time() < end:
            data = chunk()
            log.append(data[:80])
            if data is MEGABYTE:
                paste_megabyte(s, log)
            else:
                send(s, data, log)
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
                    raise Finding("the REPL exited with %d\nlast input: %r\n%s" % (os.WEXITSTATUS(status), log[-40:],
                                                                              re.sub("y{100,}", "y...y", s.buf)[-3000:]))
                os.close(s.fd)
                s = start()          # Ctrl-D on an empty line: a clean exit; go on in a new session
                sessions += 1
        # still usable: stop whatever runs, drop any pending chunk, evaluate
        send(s, b"\x03")
        time.sleep(0.3)
        send(s, b"\x03")
        s.drain(0.5)
        check_output(s, log)
        send(s, b"\x15print('ALIVE' .. 6 * 7)\n")
        s.expect(r"ALIVE42", timeout=20)
        check_output(s, log)
        finish(s, log)
        # the history file loads into the next session
        s = start()
        send(s, b"print('NEXT' .. 1 + 1)\n")
        s.expect(r"NEXT2", timeout=20)
        check_output(s, log)
        finish(s, log)
    except AssertionError as e:
        time.sleep(1)
        ok, status = alive(s)
        if not ok:
            s.drain(0.2)
            how = ("died of signal %d" % os.WTERMSIG(status)) if os.WIFSIGNALED(status) else \
                  ("exited with %d" % os.WEXITSTATUS(status))
            raise Finding("the REPL %s\nlast input: %r\n%s" % (how, log[-40:], re.sub("y{100,}", "y...y", s.buf)[-3000:]))
        raise Finding("%s\nlast input: %r" % (e, log[-40:]))
    check_output(s, log)
    print("repl fuzz: seed %d, %.0f s, %d bytes typed, %d sessions, no finding" % (SEED, args.seconds, sent, sessions))


try:
    main()
except Finding as f:
    rep = sanitizer_reports()
    if rep and "sanitizer report" not in str(f):
        f = Finding("%s\n%s" % (f, rep[:12000]))
    SCREEN.flush()
    print("FINDING (replay with --seed %d):\n%s\n(the whole screen: %s)" % (SEED, f, SCREEN.name))
    sys.exit(1)
