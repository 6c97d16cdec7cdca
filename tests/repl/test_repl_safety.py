"""The REPL survives (issue 14.6-14.9): Ctrl-C outside a running chunk (while
results print, while an error is reported, in a __len of auto-print, in a
storm after an interrupted run), Ctrl-C typed ahead of more keys and inside a
bracketed paste, Ctrl-C in coroutines, history entries with "#<digits>"
lines, running out of memory. Each of these killed, hung or cut the session
before its fix. The "readline" group holds what only GNU readline has (vi
mode from an inputrc, bracketed paste, its Page Up/Down): on another line
editor it is skipped."""
import os, signal, sys, tempfile, time
sys.path.insert(0, os.path.dirname(__file__))
from ptydrive import Session, Tests, line_editor, readline_version, skip

EXE = sys.argv[1]
STATE = tempfile.mkdtemp(prefix="camdyn-replsafety-")
ENV = {"XDG_STATE_HOME": STATE, "HOME": STATE, "NO_COLOR": "1"}
P = r"\n> $"


def session():
    s = Session(EXE, env=ENV)
    s.expect(r"> $")
    return s


def still_alive(s, what, tries=1):
    pid, status = os.waitpid(s.pid, os.WNOHANG)
    assert pid == 0, "%s: the REPL ended (status %d)" % (what, status)
    s.drain(0.3)   # what came before, prompts included
    out = ""
    for i in range(tries):
        s.send("\x15print('ok' .. 6 * 7)\n")
        out = s.expect(r"(ok42|not enough memory)[^\n]*\n> $", timeout=20)
        if "ok42\n" in out:
            return
    raise AssertionError("%s: the REPL does not answer: %r" % (what, out))


def ctrl_c_while_results_print():
    # (pretty-printing catches the error: it prints {})
    s = session()
    for mt, what in (("{__tostring = function() while true do end end}", "__tostring"),
                     ("{__len = function() while true do end end, __index = function() end}", "__len")):
        s.send("t = setmetatable({}, %s)\n" % mt); s.expect(P)
        s.send("t\n")
        s.drain(0.5)
        s.send("\x03"); s.expect(P, timeout=20)
        still_alive(s, "Ctrl-C in %s while printing" % what)
    s.close()


def ctrl_c_while_an_error_is_reported():
    s = session()
    s.send("error(setmetatable({}, {__tostring = function() while true do end end}))\n")
    s.drain(0.5)
    s.send("\x03"); s.expect(P, timeout=20)
    still_alive(s, "Ctrl-C while the error is formatted")
    s.close()


def a_ctrl_c_storm_after_an_interrupted_run():
    s = session()
    s.send("while true do end\n")
    s.drain(0.3)
    for _ in range(40):   # as signals, so they land anywhere, not only at the prompt
        os.kill(s.pid, signal.SIGINT)
        time.sleep(0.005)
    s.drain(0.5)
    still_alive(s, "a storm of Ctrl-C")
    s.close()


def a_ctrl_c_storm_as_the_session_ends():
    # Ctrl-D, and signals as fast as they can be sent: one that lands after the
    # last line was read has nothing left to stop (it ended the program with
    # "camdyn: interrupted!", exit 1, found by the REPL fuzzer)
    for trial in range(20):
        s = session()
        s.send("1\n"); s.expect(P)
        s.send("\x04")
        # (a pause between signals, a little longer each trial: a storm with
        # none cancels every prompt before it can read the Ctrl-D)
        status, end, gap = None, time.time() + 0.05, 10e-6 * (trial % 12 + 1)
        while status is None and time.time() < end:
            try:
                os.kill(s.pid, signal.SIGINT)
            except ProcessLookupError:
                pass
            pid, st = os.waitpid(s.pid, os.WNOHANG)
            if pid:
                status = st
            t = time.perf_counter() + gap
            while time.perf_counter() < t:
                pass
            s._read(0)   # the prompts it redraws: a full terminal would stop it
        if status is None:   # the Ctrl-D was taken as cancelled by a Ctrl-C: again, calmly
            s.drain(0.2)
            s.send("\x04")
            for _ in range(100):
                s._read(0)
                pid, st = os.waitpid(s.pid, os.WNOHANG)
                if pid:
                    status = st
                    break
                time.sleep(0.05)
        if status is None:
            os.kill(s.pid, signal.SIGKILL)
            raise AssertionError("Ctrl-D under a Ctrl-C storm (trial %d): the REPL did not end: %r" % (trial, s.buf[-200:]))
        s.drain(0.1)
        assert os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0, \
            "Ctrl-D under a Ctrl-C storm: status %d, screen %r" % (status, s.buf[-300:])
        assert "interrupted" not in s.buf, "Ctrl-D under a Ctrl-C storm printed %r" % s.buf[-300:]
        os.close(s.fd)


def a_script_that_replaces_require_and_camdyn():
    # the REPL's own code is found through the registry: a `require` that
    # never returns (it once hung the REPL beyond any Ctrl-C) and a global
    # `camdyn` gone do not reach it
    s = session()
    s.send("r0 = require; require = function() while true do end end\n"); s.expect(P, timeout=10)
    s.send("6 * 7\n"); s.expect(r"\n42\n> $", timeout=10)
    s.send("error('e' .. 1)\n"); s.expect(r"error: stdin:1: e1\n> $", timeout=10)
    s.send("c0 = camdyn; camdyn = nil\n"); s.expect(P, timeout=10)
    s.send("{1, 2}\n"); s.expect(r"\n\{1, 2\}\n> $", timeout=10)
    s.send("require = r0; camdyn = c0\n"); s.expect(P, timeout=10)
    still_alive(s, "after require and camdyn were replaced")
    s.close()


def browsing_history_while_editing():
    # readline 8.2 let a history entry, the line put aside while browsing and
    # the line being edited share undo lists (one list, or a tail), freed
    # twice: heap-use-after-free or double free in rl_do_undo <- rl_revert_line
    # at an Enter, found by the REPL fuzzer (src/app/repl.c gives each list
    # one owner). Each case is typed on two history lines; "\r" ends a line.
    # Page Up/Down are the history searches: readline 8.2 binds them itself,
    # from the terminal's kP/kN (terminal.c; TERM=xterm here).
    up, down, pgup, pgdn, top_, end_ = "\x1b[A", "\x1b[B", "\x1b[5~", "\x1b[6~", "\x1b<", "\x1b>"
    cu, cp, cr, bs = "\x15", "\x10", "\x12", "\x7f"
    cases = (
        [pgup, cu, pgup, bs, pgdn, end_, up],          # one list in two holders
        [up, bs, pgdn, down, cu, cp, pgup],            # a shared tail
        ["\r", end_, pgup, pgdn, "x", "\r",              # a shared tail, freed twice at the
         cu, cr, down, pgup, up, pgdn, down, cu, "\r",   # fourth Enter (double free)
         bs, cp, pgdn, pgdn, "a", end_, cu, "\r",
         pgdn, cp, down, up, "\r"],
    )
    for keys in cases:
        s = session()
        s.send("a1 = 1\n"); s.expect(P); s.send("b2 = 2\n"); s.expect(P)
        for key in keys:
            s.send(key); time.sleep(0.05 if key == "\r" else 0.01)
        s.drain(0.3)
        s.send("\x07\x07\x05\x15print('ok' .. 1)\n"); s.expect(r"ok1\n> $", timeout=10)
        still_alive(s, "after browsing the history while editing (%r)" % keys)
        s.close()


def vi_session(history=()):
    """A session in vi mode (an inputrc of its own), on a history of its own."""
    state = tempfile.mkdtemp(prefix="camdyn-vi-")
    os.makedirs(os.path.join(state, "camdyn"))
    with open(os.path.join(state, "camdyn", "history"), "wb") as f:
        f.write(b"#camdyn history 2\n" + b"".join((h if isinstance(h, bytes) else h.encode()) + b"\n" for h in history))
    with open(os.path.join(state, "inputrc"), "w") as f:
        f.write("set editing-mode vi\n")
    env = {"XDG_STATE_HOME": state, "HOME": state, "NO_COLOR": "1", "INPUTRC": os.path.join(state, "inputrc")}
    # (through a shell with the tty's XON/XOFF off, so that C-s reaches readline)
    s = Session("/bin/sh", ["-c", "stty -ixon; exec \"$0\"", EXE], env=env, program=EXE)
    s.expect(r"> $")
    return s


def an_incremental_search_that_runs_off_the_history():
    # readline 8.2 kept C-r/C-s's position in a line past that line's end
    # after a search ran off the history; the next C-r read past it
    # (heap-buffer-overflow under ASan). Reduced by review, vi mode, on this
    # history (src/app/repl.c: rl_message brings the position back).
    s = vi_session(["ab1 = 1", "ab2 = 2", "abc = 3", "b" + "x" * 400, "a" + "y" * 300 + " = 1", "ab1 = 1",
                    "xyz = 9", "ab = 7"])
    for keys in ("\x12a\x0e", "\x1b3\x1b[A", "\x1bp\r", "\x1b3\x1b[A", "\x13", "1G", "\x12\x12\x1b\x1b>"):
        s.send(keys); time.sleep(0.01)
    s.drain(0.5)
    s.send("\x07\x07\x1bSprint('ok' .. 1)\n")   # C-g twice, then vi's ESC S: a fresh line
    s.expect(r"ok1\n> $", timeout=10)
    still_alive(s, "after an incremental search ran off the history")
    s.close()


def vi_motions_over_a_cut_multibyte_character():
    # readline 8.2's and 8.3's vi word motions loop for ever (SIGINT blocked:
    # the REPL hung for good) on a line ending in a cut UTF-8 sequence: a
    # forward move steps back to the last character's start. Found by make
    # fuzz-repl, seed 8088. camdyn hands readline whole characters only (a
    # cut sequence's bytes become '?'), typed or recalled from an old file.
    s = vi_session([b"++\xf0\xb3"])
    os.write(s.fd, b"\x1bk")   # the entry from the file (ESC alone: not a meta key)
    time.sleep(0.3)
    os.write(s.fd, b"0e")
    time.sleep(0.3)
    s.send("\x1bSprint('ok' .. 2)\n"); s.expect(r"ok2\n> $", timeout=10)
    for motion in (b"0e", b"0ee", b"0w", b"0dw", b"0E", b"0cwx"):
        os.write(s.fd, b"\x1b[200~++\xf0\xb3\x1b[201~\x1b" + motion)
        time.sleep(0.2)
        s.send("\x1bSprint('ok' .. 1)\n"); s.expect(r"ok1\n> $", timeout=10)
    os.write(s.fd, b"\x1b[200~xy = 12\x1b[201~\x1b0ex\n")   # e still ends the word: x deletes the y
    s.expect(P)
    s.send("print(x)\n"); out = s.expect(P)
    assert "\n12\n" in out.replace("\r", ""), out
    still_alive(s, "after vi motions over a cut multibyte character")
    s.close()


def recalled_lines_edit_undo_and_keep_history():
    # With one owner per undo list (src/app/repl.c): undo works within a
    # visit to a line, an edit survives browsing away and back, and the
    # history keeps what was run, not what was typed over a recalled line.
    up, down, bs, undo = "\x1b[A", "\x1b[B", "\x7f", "\x1f"
    s = session()
    s.send("a1 = 11\n"); s.expect(P); s.send("b2 = 22\n"); s.expect(P)
    s.send(up + bs + "7" + undo + undo + " + 1\n"); s.expect(P)   # C-_ twice: b2 = 22 again
    s.send("b2\n"); out = s.expect(P)
    assert "\n23\n" in out.replace("\r", ""), out
    s.send(up + up + bs + "4" + up + down + "\n"); s.expect(P)    # the edit to 22 + 4 survives Up, Down
    s.send("b2\n"); out = s.expect(P)
    assert "\n26\n" in out.replace("\r", ""), out
    s.send(up + bs + bs + "a1" + up + "\x1b>" + "print(1000)\n"); s.expect(P)   # b2 edited to a1, left unrun
    s.send(up + up + "\n"); out = s.expect(P)                      # the entry still says b2
    assert "\n26\n" in out.replace("\r", ""), out
    s.send("x9 = 5" + up + down + undo + "print('u' .. 1)\n")     # the typed line's undo survives Up, Down
    out = s.expect(P)
    assert "u1\n" in out.replace("\r", ""), out
    s.close()
    with open(os.path.join(STATE, "camdyn", "history")) as f:
        lines = f.read().split("\n")
    assert lines[-8:-1] == ["b2 = 22 + 1", "b2", "b2 = 22 + 4", "b2", "print(1000)", "b2", "print('u' .. 1)"], lines


def ctrl_c_typed_before_more_keys_is_taken_first():
    s = session()
    s.send("abc")
    time.sleep(0.2)
    s.send("\x03print(43)\n")   # one write: the Ctrl-C and the keys after it are all readable at once
    out = s.expect(r"43\n> $")
    assert "error" not in out, out
    s.close()


def ctrl_c_ends_a_bracketed_paste():
    s = session()
    s.send("\x1b[200~abc")      # a paste whose end never comes: readline reads on for it
    time.sleep(0.3)
    s.send("\x03")
    time.sleep(0.3)
    still_alive(s, "Ctrl-C inside a bracketed paste")   # hung before: the paste swallowed every key
    s.close()


def ctrl_c_stops_a_loop_in_a_coroutine():
    s = session()
    for code in ("coroutine.wrap(function() while true do end end)()",
                 "coroutine.resume(coroutine.create(function() while true do end end))"):
        s.send(code + "\n")
        s.drain(0.5)
        s.send("\x03"); out = s.expect(P, timeout=10)
        assert "interrupted" in out, out
    s.send("co = coroutine.wrap(function() coroutine.yield(1) return 2 end)\n"); s.expect(P)
    s.send("co(), co()\n"); out = s.expect(P)
    assert "1\t2" in out, out
    s.close()


def history_keeps_lines_that_look_like_timestamps():
    s = session()
    s.send("s = [[\n"); s.expect(r">> $")
    s.send("#123\n"); s.expect(r">> $")
    s.send("#45]]\n"); s.expect(P)
    s.close()
    s = session()
    s.send("\x1b[A"); s.expect(r"#45\]\]")
    s.send("\n"); s.expect(P)
    s.send("s\n"); out = s.expect(P)
    assert "#123\n#45" in out, out
    s.close()
    with open(os.path.join(STATE, "camdyn", "history")) as f:
        lines = f.read().split("\n")
    assert lines[0].startswith("#camdyn history"), lines[:3]
    assert any(l.startswith("s = [[\\n#123\\n#45]]") for l in lines), lines


def the_repl_survives_running_out_of_memory():
    # fail_allocations(skip, n), the program's test hook in camdyn's private
    # table: `skip` allocations go through, the n after them fail: in the
    # chunk, its printing, the history, the next line's compilation ...
    s = session()
    s.send('fail_allocations = debug.getregistry()["camdyn.internal"].fail_allocations\n'); s.expect(P)
    failed = 0
    for skip in list(range(0, 60, 4)) + [120, 400, 1600]:
        s.send("fail_allocations(%d, 2); local t = {} for i = 1, 30 do t[i] = {i, tostring(i)} end; "
               "return t\n" % skip)
        out = s.expect(P, timeout=20)
        failed += "not enough memory" in out
        still_alive(s, "after an allocation failing %d allocations on" % skip, tries=3)
    assert failed > 0, "no allocation failed"
    s.send("fail_allocations(0, 3)\n"); s.expect(P)
    s.send("camdyn.un\t"); time.sleep(0.3)         # completion while allocations fail
    still_alive(s, "completion out of memory", tries=3)
    s.close()

def browsing_edits_keep_the_history_right():
    # issue 22: readline 8.3.1 with camdyn's old wrappers of readline's
    # internals overwrote b2 = 22 in memory (Up, Up showed a1 = 11) and the
    # file lacked the b2 = 2 that was run. Whatever an editor does with edits
    # over recalled lines, Up walks back through what was run and the file
    # says what was run. The line Up, Up recalls is made a comment ("--"
    # before it) so that it runs nothing and the file shows which it was;
    # print(b2) then shows what the Enter ran.
    up, down, bs = "\x1b[A", "\x1b[B", "\x7f"
    state = tempfile.mkdtemp(prefix="camdyn-browse-")
    env = {"XDG_STATE_HOME": state, "HOME": state, "NO_COLOR": "1"}
    s = Session(EXE, env=env); s.expect(r"> $")
    s.send("a1 = 11\n"); s.expect(P); s.send("b2 = 22\n"); s.expect(P)
    for k in (up, bs, up, down):
        s.send(k); time.sleep(0.1)
    s.send("\r"); s.expect(P)
    for k in (up, up):
        s.send(k); time.sleep(0.1)
    s.send("\x01--\r"); s.expect(P)
    s.send("print(b2)\n"); out = s.expect(P).replace("\r", "")
    s.close()
    ran_b2_2 = "\n2\n" in out
    assert ran_b2_2 or "\n22\n" in out, out
    with open(os.path.join(state, "camdyn", "history")) as f:
        got = [l for l in f.read().split("\n")[1:] if l]
    ran = ["a1 = 11", "b2 = 22"] + (["b2 = 2"] if ran_b2_2 else [])
    assert got == ran + ["--" + ran[-2], "print(b2)"], \
        "ran %r; the file says %r (Up, Up must recall %r)" % (ran, got, ran[-2])
    if readline_version(EXE):   # readline keeps the edit through Up, Down: the case exactly
        assert ran_b2_2, "readline ran b2 = 22, not the edited b2 = 2: %r" % got


def ctrl_c_stops_code_in_coroutines_of_every_kind():
    # the standard library's coroutine.resume and coroutine.wrap, not
    # camdyn's replacements (issue 22): every coroutine inherits the main
    # thread's hook, whether it loops at once, after a yield, inside another
    # coroutine, or runs a simulation
    s = session()
    s.send("print(debug.getupvalue(coroutine.resume, 1), debug.getupvalue(coroutine.wrap, 1))\n")
    out = s.expect(P)
    assert "\nnil\n" in out.replace("\r", "").replace("\t", ""), out
    s.send("co = coroutine.create(function() coroutine.yield(1) while true do end end)\n"); s.expect(P)
    s.send("coroutine.resume(co)\n"); s.expect(P)
    for code in ("coroutine.resume(co)",                                              # loops after a yield
                 "coroutine.wrap(function() coroutine.wrap(function() while true do end end)() end)()",
                 "coroutine.wrap(function() local t = {} for i = 1, 1e12 do t[i % 7] = i end end)()"):
        s.send(code + "\n")
        s.drain(0.5)
        s.send("\x03"); out = s.expect(P, timeout=10)
        assert "interrupted" in out, (code, out)
    s.send("cam = camdyn.cam.eccentric{radius = 20*mm, eccentricity = 5*mm}\n"); s.expect(P)
    s.send("train = camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, tappet_mass = 0.08, "
           "rocker = {l1 = 30*mm, l2 = 45*mm}, valve_mass = 0.1, spring = {stiffness = 3e4, preload = 8*mm}}\n")
    s.expect(P)
    s.send("coroutine.wrap(function() return train:run{torque = 0, omega0 = 300, t_end = 2000, step = 1e-3, "
           "rtol = 1e-12, atol = 1e-12, max_steps = 1e9} end)()\n")
    s.drain(0.8)
    s.send("\x03"); out = s.expect(P, timeout=20)
    assert "interrupted" in out, out
    s.send("coroutine.wrap(function() return camdyn.sweep{model = train, vary = {speed = camdyn.range(100, 300, 4000)}, "
           "run = {revolutions = 200}, measure = {'max:valve.z'}} end)()\n")
    s.drain(1.0)
    s.send("\x03"); out = s.expect(P, timeout=20)
    still_alive(s, "after Ctrl-C in coroutines")
    s.close()


def a_users_inputrc_binding_of_ctrl_caret_wins():
    # camdyn once bound C-^ in every keymap at every line (its Ctrl-C key);
    # now its cancel key lives in a keymap of its own, set for that one key
    state = tempfile.mkdtemp(prefix="camdyn-inputrc-")
    with open(os.path.join(state, "inputrc"), "w") as f:
        f.write('"\\C-^": " -- hat"\n')
    env = {"XDG_STATE_HOME": state, "HOME": state, "NO_COLOR": "1", "INPUTRC": os.path.join(state, "inputrc")}
    s = Session(EXE, env=env); s.expect(r"> $")
    s.send("print(1)\x1e\n"); s.expect(P)
    s.send("junk junk"); time.sleep(0.2); s.send("\x03"); s.expect(r"> $")   # Ctrl-C still cancels
    s.send("print(2)\x1e\n"); out = s.expect(P)
    assert "\n2\n" in out.replace("\r", "") and "syntax" not in out, out
    s.close()
    with open(os.path.join(state, "camdyn", "history")) as f:
        got = [l for l in f.read().split("\n")[1:] if l]
    assert got == ["print(1) -- hat", "print(2) -- hat"], got


# Groups, each its own CTest entry so that none runs long (test_repl_safety.py
# EXE [group ...]; no group: all of them).
GROUPS = {
    "ctrl_c": (ctrl_c_while_results_print, ctrl_c_while_an_error_is_reported,
               a_ctrl_c_storm_after_an_interrupted_run, ctrl_c_typed_before_more_keys_is_taken_first,
               ctrl_c_stops_a_loop_in_a_coroutine, ctrl_c_stops_code_in_coroutines_of_every_kind),
    "exit": (a_ctrl_c_storm_as_the_session_ends,),
    "history": (a_script_that_replaces_require_and_camdyn, browsing_edits_keep_the_history_right,
                history_keeps_lines_that_look_like_timestamps),
    "readline": (browsing_history_while_editing, recalled_lines_edit_undo_and_keep_history,
                 an_incremental_search_that_runs_off_the_history, vi_motions_over_a_cut_multibyte_character,
                 ctrl_c_ends_a_bracketed_paste, a_users_inputrc_binding_of_ctrl_caret_wins),
    "oom": (the_repl_survives_running_out_of_memory,),
}
groups = sys.argv[2:] or list(GROUPS)
if groups == ["readline"] and not readline_version(EXE):
    skip("GNU readline's keys, vi mode and bracketed paste: this camdyn has %s" % line_editor(EXE))
t = Tests()
for group in groups:
    if group == "readline" and not readline_version(EXE):
        continue
    for fn in GROUPS[group]:
        t.run(fn)
t.done()
