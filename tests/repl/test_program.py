"""The camdyn program's command line, as lua5.4's: -e, -l, -i, -v, -h, -, --,
the global arg, errors with a traceback and exit status, stdin as a script;
and the Lua C module in a stock lua5.4."""
import os, subprocess, sys, tempfile
sys.path.insert(0, os.path.dirname(__file__))
from ptydrive import Session, Tests

EXE, MODDIR = sys.argv[1], sys.argv[2]
TMP = tempfile.mkdtemp(prefix="camdyn-prog-")
ENV = dict(os.environ, XDG_STATE_HOME=TMP, HOME=TMP)


def run(args, stdin=""):
    p = subprocess.run([EXE] + args, input=stdin, capture_output=True, text=True, env=ENV, timeout=30)
    return p.returncode, p.stdout, p.stderr


def script(text):
    path = os.path.join(TMP, "s%d.lua" % len(os.listdir(TMP)))
    with open(path, "w") as f:
        f.write(text)
    return path


def version_and_help():
    rc, out, _ = run(["-v"])
    assert rc == 0 and out.startswith("camdyn 0.") and "Lua 5.4" in out, out
    rc, out, _ = run(["-h"])
    assert rc == 0 and "usage: camdyn [options] [script [args]]" in out, out
    rc, _, err = run(["-x"])
    assert rc == 1 and "unrecognized option '-x'" in err, err
    rc, _, err = run(["-e"])
    assert rc == 1 and "'-e' needs an argument" in err, err


def e_and_l_run_in_order():
    rc, out, _ = run(["-e", "a = 20", "-e", "print(a + 22)"])
    assert rc == 0 and out == "42\n", out
    rc, out, _ = run(["-l", "string", "-e", "print(type(string.format))"])
    assert rc == 0 and out == "function\n", out
    rc, out, _ = run(["-e", "print(camdyn == require 'camdyn', type(camdyn.version))"])
    assert out == "true\tstring\n", out


def scripts_get_arg_like_lua():
    p = script("print(arg[0]:match('[^/]+$'), arg[1], arg[2], #arg, ...)\n")
    rc, out, _ = run([p, "one", "two"])
    assert rc == 0 and out.split("\t") == [os.path.basename(p), "one", "two", "2", "one", "two\n"], out
    rc, out, _ = run(["-e", "x=1", p, "a"])
    assert out.startswith(os.path.basename(p)), out


def script_errors_exit_nonzero_with_a_traceback():
    p = script("local function f() error('boom') end\nf()\n")
    rc, out, err = run([p])
    assert rc == 1, rc
    assert "boom" in err and "stack traceback" in err and "in local 'f'" in err, err
    rc, _, err = run([os.path.join(TMP, "missing.lua")])
    assert rc == 1 and "cannot open" in err, err
    p = script("x = = 1\n")
    rc, _, err = run([p])
    assert rc == 1 and "unexpected symbol" in err, err


def stdin_runs_as_a_script_when_not_a_terminal():
    rc, out, _ = run([], stdin="print(6 * 7)\n")
    assert rc == 0 and out == "42\n", out
    rc, out, _ = run(["-"], stdin="print(arg[0], ...)\n")
    assert rc == 0 and out.startswith("-"), out
    # as in lua5.4, after "--" a "-" names a file called "-"
    rc, out, err = run(["--", "-"], stdin="print('dash')\n")
    assert rc == 1 and "cannot open -" in err, err


def dash_i_enters_the_repl_after_the_script():
    p = script("answer = 42\n")
    s = Session(EXE, args=["-i", p], env={"XDG_STATE_HOME": TMP, "HOME": TMP})
    s.expect(r"> $")
    s.send("answer\n")
    out = s.expect(r"\n> $")
    assert "42" in out, out
    s.close()


def a_production_build_has_no_test_hooks():
    # the suite's allocation-failure hook lives only in test programs
    # (CAMDYN_TEST_HOOKS: camdyn_hooks, camdyn_libedit), never in camdyn's tables
    rc, out, _ = run(["-e", "print(camdyn._fail_allocations, debug.getregistry()['camdyn.internal'].fail_allocations)"])
    hooks = os.environ.get("CAMDYN_TEST_HOOKS") == "1"
    assert rc == 0 and out.startswith("nil\t") and (out.strip().endswith("nil") != hooks), out


def module_loads_in_a_stock_lua():
    code = ("package.cpath = '%s/?.so;' .. package.cpath\n"
            "local c = require 'camdyn'\n"
            "local cam = c.cam.eccentric{radius = 20 * c.units.mm, eccentricity = 5 * c.units.mm}\n"
            "print(c.version, cam:eval(math.pi), mm)\n") % MODDIR
    env = dict(os.environ)
    if os.environ.get("CAMDYN_MODULE_PRELOAD"):
        env["LD_PRELOAD"] = os.environ["CAMDYN_MODULE_PRELOAD"]
    p = subprocess.run(["lua5.4", "-e", code], capture_output=True, text=True, timeout=30, env=env)
    assert p.returncode == 0, p.stderr
    v, y, g = p.stdout.strip().split("\t")
    assert v.startswith("0.") and abs(float(y) - 0.01) < 1e-15 and g == "nil", p.stdout


t = Tests()
for fn in (version_and_help, e_and_l_run_in_order, scripts_get_arg_like_lua,
           script_errors_exit_nonzero_with_a_traceback, stdin_runs_as_a_script_when_not_a_terminal,
           dash_i_enters_the_repl_after_the_script, a_production_build_has_no_test_hooks,
           module_loads_in_a_stock_lua):
    t.run(fn)
t.done()
