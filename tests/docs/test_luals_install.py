"""cmake --install puts the Lua language server's definitions where
docs/guide.md says: <prefix>/share/camdyn/luals/camdyn/ (config.json and
library/, the ---@meta files), the same files as in the source's luals/."""
import filecmp, json, os, shutil, subprocess, sys, tempfile

SRC, BUILD = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
prefix = tempfile.mkdtemp(prefix="camdyn-luals-")
r = subprocess.run(["cmake", "--install", BUILD, "--prefix", prefix], capture_output=True, text=True)
assert r.returncode == 0, r.stdout + r.stderr
addon = os.path.join(prefix, "share", "camdyn", "luals", "camdyn")
for name in ("config.json", "library/camdyn.lua", "library/camdyn_program.lua"):
    installed = os.path.join(addon, name)
    assert os.path.isfile(installed), "not installed: " + installed
    assert filecmp.cmp(installed, os.path.join(SRC, "luals", "camdyn", name), shallow=False), name + " differs"
with open(os.path.join(addon, "config.json")) as f:
    cfg = json.load(f)
assert cfg["name"] == "camdyn" and cfg["settings"]["Lua.runtime.version"] == "Lua 5.4", cfg
with open(os.path.join(SRC, "docs", "guide.md")) as f:
    guide = f.read()
assert "share/camdyn/luals/camdyn/library" in guide, "docs/guide.md names the installed folder"
shutil.rmtree(prefix, ignore_errors=True)
print("ok   cmake --install puts share/camdyn/luals/camdyn (config.json, library/)")
