"""The shard commands of docs/studies.md, run exactly as written: the study
script, the GNU parallel line, the Slurm job array (its script run by sh once
per task id), the CAMDYN_SHARD line, and the merge. Each merged CSV must equal
the unsharded CSV byte for byte."""
import os, re, shutil, subprocess, sys, tempfile

EXE, SRC = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
TMP = tempfile.mkdtemp(prefix="camdyn-shards-")
BIN = os.path.join(TMP, "bin")
os.makedirs(BIN)
os.symlink(EXE, os.path.join(BIN, "camdyn"))   # the docs call `camdyn` from PATH
ENV = dict(os.environ, PATH=BIN + os.pathsep + os.environ.get("PATH", ""), HOME=TMP, XDG_STATE_HOME=TMP)
ENV.pop("CAMDYN_SHARD", None)

DOC = open(os.path.join(SRC, "docs", "studies.md")).read()
BLOCKS = re.findall(r"```\n(.*?)```", DOC, re.S)


def block(first_line_pattern):
    """The code block whose text matches the pattern."""
    hits = [b for b in BLOCKS if re.search(first_line_pattern, b, re.M)]
    assert len(hits) == 1, "docs/studies.md: %d blocks match %r" % (len(hits), first_line_pattern)
    return hits[0]


STUDY = block(r"^-- study\.lua")
PARALLEL = block(r"^parallel ")
SLURM = block(r"^#SBATCH --array")
ENVLINE = block(r"^CAMDYN_SHARD=")
MERGE = block(r"^head -n 1 ")


def workdir(name):
    d = os.path.join(TMP, name)
    os.makedirs(d)
    os.symlink(os.path.join(SRC, "examples"), os.path.join(d, "examples"))
    with open(os.path.join(d, "study.lua"), "w") as f:
        f.write(STUDY)
    return d


def sh(cmd, cwd, env=ENV):
    p = subprocess.run(["sh", "-c", cmd], cwd=cwd, env=env, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, "%s\nfailed (%d): %s" % (cmd, p.returncode, p.stderr[-2000:])
    return p


def csv(d):
    with open(os.path.join(d, "float_map.csv"), "rb") as f:
        return f.read()


failures = 0


def check(name, fn):
    global failures
    try:
        fn()
        print("ok   " + name)
    except Exception as e:
        failures += 1
        print("FAIL %s: %s" % (name, e))


ref_dir = workdir("whole")
sh("camdyn study.lua", ref_dir)
REF = csv(ref_dir)
ROWS = REF.count(b"\n") - 1


def reference_is_a_real_study():
    assert ROWS >= 32, "the documented study has %d rows; the shard tests need at least 32" % ROWS


def merged_equals(d):
    sh(MERGE, d)
    got = csv(d)
    assert got == REF, "merged parts differ from the unsharded CSV (%d vs %d bytes)" % (len(got), len(REF))


def gnu_parallel_line():
    d = workdir("parallel")
    sh(PARALLEL, d)
    parts = sorted(f for f in os.listdir(d) if re.match(r"float_map-\d+-of-16\.csv$", f))
    assert len(parts) == 16, "16 parts, got %s" % parts
    assert not os.path.exists(os.path.join(d, "float_map.csv")), "no job wrote the whole study"
    merged_equals(d)


def slurm_array():
    d = workdir("slurm")
    path = os.path.join(d, "job.sh")
    with open(path, "w") as f:
        f.write(SLURM)
    for k in range(1, 17):
        sh("sh job.sh", d, dict(ENV, SLURM_ARRAY_TASK_ID=str(k)))
    merged_equals(d)


def camdyn_shard_from_the_environment():
    d = workdir("env")
    lines = [l for l in ENVLINE.splitlines() if l.strip() and not l.startswith("#")]
    assert len(lines) == 1, lines
    for k in range(1, 17):
        # the documented line with its task number, as a job array would set it
        sh(lines[0].replace("${SLURM_ARRAY_TASK_ID}", str(k)), d)
    merged_equals(d)


def a_bad_shard_fails_before_running():
    d = workdir("bad")
    p = subprocess.run(["camdyn", "study.lua", "--shard", "17/16"], cwd=d, env=ENV, capture_output=True, text=True)
    assert p.returncode == 1 and "shard must be" in p.stderr, p.stderr
    p = subprocess.run(["camdyn", "study.lua"], cwd=d, env=dict(ENV, CAMDYN_SHARD="x/16"), capture_output=True, text=True)
    assert p.returncode == 1 and "CAMDYN_SHARD" in p.stderr and "shard must be" in p.stderr, p.stderr
    assert not [f for f in os.listdir(d) if f.endswith(".csv")], "nothing written"


for name, fn in [("reference_is_a_real_study", reference_is_a_real_study), ("gnu_parallel_line", gnu_parallel_line),
                 ("slurm_array", slurm_array), ("camdyn_shard_from_the_environment", camdyn_shard_from_the_environment),
                 ("a_bad_shard_fails_before_running", a_bad_shard_fails_before_running)]:
    check(name, fn)
shutil.rmtree(TMP, ignore_errors=True)
print("%d failed" % failures)
sys.exit(1 if failures else 0)
