"""`luarocks make` builds and installs the camdyn module from a copy of the
source, as docs/manual.md says, and a stock lua5.4 then requires it; the
Lua language server's definitions are in the rock's folder (docs/guide.md)."""
import os, shutil, subprocess, sys, tempfile

SRC = os.path.abspath(sys.argv[1])
TMP = tempfile.mkdtemp(prefix="camdyn-rock-")
tree = os.path.join(TMP, "tree")
src = os.path.join(TMP, "src")
shutil.copytree(SRC, src, ignore=shutil.ignore_patterns("build*", ".git", "*.tmp"))
rockspecs = [f for f in os.listdir(src) if f.endswith(".rockspec")]
assert len(rockspecs) == 1, rockspecs
env = dict(os.environ)
env.pop("LD_PRELOAD", None)
p = subprocess.run(["luarocks", "--lua-version", "5.4", "make", "--tree", tree, rockspecs[0]], cwd=src,
                   capture_output=True, text=True, timeout=600, env=env)
assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
code = ("package.cpath = '%s/lib/lua/5.4/?.so;' .. package.cpath\n"
        "local c = require 'camdyn'\n"
        "local cam = c.cam.eccentric{radius = 20 * c.units.mm, eccentricity = 5 * c.units.mm}\n"
        "print(c.version, cam:eval(math.pi))\n") % tree
p = subprocess.run(["lua5.4", "-e", code], capture_output=True, text=True, timeout=60, env=env)
assert p.returncode == 0, p.stderr
version, y = p.stdout.split("\t")[:2]
assert version.startswith("0.") and abs(float(y) - 0.01) < 1e-15, p.stdout
assert os.path.exists(os.path.join(tree, "bin", "camdyn")), "the program is installed too"
# the language server's definitions, in the rock's folder (docs/guide.md)
p = subprocess.run(["luarocks", "--lua-version", "5.4", "--tree", tree, "show", "--rock-dir", "camdyn"],
                   capture_output=True, text=True, timeout=60, env=env)
assert p.returncode == 0, p.stdout + p.stderr
meta = os.path.join(p.stdout.strip(), "share", "camdyn", "luals", "camdyn", "library", "camdyn.lua")
assert os.path.isfile(meta), "the LuaLS definitions are installed with the rock: " + meta
shutil.rmtree(TMP, ignore_errors=True)
print("ok   luarocks make builds, installs and loads the module, with its LuaLS definitions")
