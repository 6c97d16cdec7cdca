"""ptydrive: runs camdyn on a real pseudo-terminal and talks to it, for the
REPL tests. send() types, expect() waits for a pattern (ANSI escapes removed)."""
import os, pty, re, select, signal, subprocess, sys, termios, time

ANSI = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]|\x1b[()][A-Z0-9]|\x1b[=>]|\r|\x07")


SUPP = os.path.join(os.path.dirname(os.path.abspath(__file__)), "supp")


def sanitizer_env(program, env=None):
    """ASAN_OPTIONS and LSAN_OPTIONS (from env or os.environ) with the
    suppressions of the program's line editor, tests/repl/supp/<name>.asan
    and .lsan: the bugs of that library and version, each with its reason
    (a build without sanitizers ignores them)."""
    env = dict(os.environ if env is None else env)
    name = line_editor(program)
    m = re.match(r"GNU readline (\d+\.\d+)", name)
    base = "readline-" + m.group(1) if m else "libedit" if name.startswith("libedit") else None
    out = {}
    for var, ext in (("ASAN_OPTIONS", "asan"), ("LSAN_OPTIONS", "lsan")):
        path = os.path.join(SUPP, "%s.%s" % (base, ext)) if base else None
        if path and os.path.exists(path):
            out[var] = env.get(var, "") + ":suppressions=" + path
    return out


_supp_cache = {}


class Session:
    def __init__(self, exe, args=(), env=None, cols=100, program=None):
        """Runs exe on a new pseudo-terminal; program (default exe) is the
        camdyn it runs, whose line editor's suppressions apply."""
        program = program or exe
        if program not in _supp_cache:
            _supp_cache[program] = sanitizer_env(program)
        supp = _supp_cache[program]
        self.pid, self.fd = pty.fork()
        if self.pid == 0:
            e = dict(os.environ)
            e.update(supp)
            e.update(env or {})
            e["TERM"] = "xterm"
            e["COLUMNS"] = str(cols)
            os.execve(exe, [exe] + list(args), e)
        self.buf = ""
        self.seen = 0

    def send(self, text):
        os.write(self.fd, text.encode())

    def _read(self, timeout):
        r, _, _ = select.select([self.fd], [], [], timeout)
        if not r:
            return False
        try:
            data = os.read(self.fd, 65536)
        except OSError:
            return None
        if not data:
            return None
        self.buf += ANSI.sub("", data.decode("utf-8", "replace"))
        return True

    def expect(self, pattern, timeout=10.0):
        """Waits until pattern (a regex) appears after the last match; returns
        the text up to and including the match."""
        rx = re.compile(pattern)
        end = time.time() + timeout
        while True:
            m = rx.search(self.buf, self.seen)
            if m:
                text = self.buf[self.seen:m.end()]
                self.seen = m.end()
                if text.endswith("> "):
                    self._editing()
                return text
            left = end - time.time()
            if left <= 0 or self._read(min(left, 0.2)) is None:
                m = rx.search(self.buf, self.seen)
                if m:
                    continue
                raise AssertionError("timed out waiting for %r; got:\n%s" % (pattern, self.buf[self.seen:]))

    def _editing(self, wait=0.2):
        """At a prompt: waits (a little) until the line editor has taken the
        terminal out of canonical mode, as a person never types in the
        moment between (libedit shows its prompt just before: keys typed
        then are echoed twice and a Ctrl-D becomes a NUL). The plain line
        editor never does: it waits the whole 0.2 s."""
        end = time.time() + wait
        while time.time() < end:
            try:
                if not termios.tcgetattr(self.fd)[3] & termios.ICANON:
                    return
            except termios.error:
                return
            time.sleep(0.002)

    def drain(self, quiet=0.3):
        """Reads until nothing arrives for `quiet` seconds; returns the new text."""
        while self._read(quiet):
            pass
        text = self.buf[self.seen:]
        self.seen = len(self.buf)
        return text

    def read_for(self, seconds):
        """Reads whatever arrives for `seconds`; returns the new text."""
        end = time.time() + seconds
        while time.time() < end:
            self._read(max(0.0, min(0.1, end - time.time())))
        text = self.buf[self.seen:]
        self.seen = len(self.buf)
        return text

    def close(self):
        try:
            self.send("\x04")
            end = time.time() + 5
            while time.time() < end:
                pid, status = os.waitpid(self.pid, os.WNOHANG)
                if pid:
                    return status
                self._read(0.1)
            os.kill(self.pid, signal.SIGKILL)
            os.waitpid(self.pid, 0)
            raise AssertionError("camdyn did not exit on Ctrl-D; the screen ends %r" % self.buf[-160:])
        finally:
            os.close(self.fd)


def line_editor(exe):
    """The program's line editor, as `camdyn -v` names it ("GNU readline 8.2",
    "libedit (readline compatibility)", "plain line input")."""
    out = subprocess.run([exe, "-v"], capture_output=True, text=True, timeout=30).stdout
    m = re.search(r"^line editor: (.*)$", out, re.M)
    return m.group(1) if m else "?"


def readline_version(exe):
    """(major, minor) of GNU readline, or None for another line editor."""
    m = re.match(r"GNU readline (\d+)\.(\d+)", line_editor(exe))
    return (int(m.group(1)), int(m.group(2))) if m else None


def skip(reason):
    """Ends the test program as skipped (CTest's SKIP_RETURN_CODE 77)."""
    print("SKIP: " + reason)
    sys.exit(77)


class Tests:
    def __init__(self):
        self.passed = 0
        self.failed = 0

    def run(self, fn):
        try:
            fn()
            print("ok   " + fn.__name__)
            self.passed += 1
        except Exception as e:  # a failed expectation or a crash of the driver
            print("FAIL %s: %s" % (fn.__name__, e))
            self.failed += 1

    def done(self):
        print("%d passed, %d failed" % (self.passed, self.failed))
        sys.exit(1 if self.failed or not self.passed else 0)
