"""untested_names.py CAMDYN [SRC]: the names docs/reference.md and
docs/studies.md document that no test uses: functions and methods (the ###
headings), their options (`name = ...` in the heading or its text, a table's
`option` column), the quoted choices ("rkf45", "latex"), channels and the unit
factors.

It runs every tests/lua/test_*.lua with CAMDYN_NAMES_LOG set, so that
tests/lint/names_log.lua records each call the tests make (the function, the
keys of its option tables, its string arguments, the unit factors read), and
prints what the pages document that no call used. Channels, which runs return
rather than take, are looked for as strings in the test scripts. The fuzzer
does not count: it calls without checking values. A name used is not proved
checked: this finds the gaps, a reader judges the rest.

  python3 tests/lint/untested_names.py build/camdyn        (a minute or two)"""
import os, re, subprocess, sys, tempfile

EXE = os.path.abspath(sys.argv[1])
SRC = os.path.abspath(sys.argv[2] if len(sys.argv) > 2 else os.path.join(os.path.dirname(__file__), "..", ".."))
DOCS = [os.path.join(SRC, "docs", d) for d in ("reference.md", "studies.md")]

# `x = ...` in the pages that are no options: formulas, the user's variables.
NOT_OPTIONS = {"phi", "omega", "y", "z", "x", "t", "w", "h", "ct", "cam", "train", "res", "r", "s", "n", "k", "p",
               "e", "c", "b", "M", "M2", "N", "F", "J", "L", "u", "v", "a", "j", "hc", "soft", "stiff", "study",
               "lift", "i", "f", "theta", "g", "m", "d", "psi", "B", "A", "T", "alpha", "w0", "w1", "lo", "hi", "ok",
               "err", "q", "lambda", "beta", "rho", "sigma", "path", "name", "names", "self", "m1", "x2", "design",
               "best", "row", "changes", "series", "law", "tr", "opt", "pt"}
# one function under two names
ALIASES = {"camdyn.compliant": ["train:compliant"], "train:compliant": ["camdyn.compliant"],
           "ct:run": ["train:run"], "camdyn.plot": ["h:plot"]}


def sections():
    """[(page, function, text)] of every ### entry."""
    out = []
    for path in DOCS:
        page = os.path.basename(path)
        text = open(path, encoding="utf-8").read()
        parts = re.split(r"^### ", text, flags=re.M)
        for part in parts[1:]:
            part = re.split(r"^## ", part, flags=re.M)[0]   # the entry ends where the next chapter starts
            m = re.match(r"`([\w.:]+)", part)
            if m:
                out.append((page, m.group(1), part))
    return out


def units_documented():
    text = open(DOCS[0], encoding="utf-8").read()
    m = re.search(r"### `camdyn.units`\n\n(.*?)\n\n", text, re.S)
    names = []
    for code in re.findall(r"`([^`]+)`", m.group(1) if m else ""):
        names += [n for n in code.split() if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", n)]
    return [n for n in names if n != "w"]


def survey():
    log = tempfile.mktemp(prefix="camdyn-names-")
    tests = sorted(f for f in os.listdir(os.path.join(SRC, "tests", "lua")) if f.startswith("test_") and f.endswith(".lua"))
    work = tempfile.mkdtemp(prefix="camdyn-names-work-")
    env = dict(os.environ, CAMDYN_NAMES_LOG=log, XDG_STATE_HOME=work, HOME=work)
    for t in tests:
        subprocess.run([EXE, os.path.join(SRC, "tests", "lua", t)], cwd=work, env=env,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=600)
    used = set(open(log).read().splitlines()) if os.path.exists(log) else set()
    if os.path.exists(log):
        os.remove(log)
    return used


def main():
    used = survey()
    calls = {l[5:] for l in used if l.startswith("call ")}
    opts, vals, args, units = {}, set(), set(), set()
    for l in used:
        kind, _, rest = l.partition(" ")
        if kind == "opt":
            fn, _, key = rest.partition(" ")
            opts.setdefault(fn, set()).add(key)
        elif kind == "val":
            vals.add(rest.partition(" ")[2].partition("=")[2])
        elif kind == "arg":
            args.add(rest.partition(" ")[2])
        elif kind == "unit":
            units.add(rest)
    all_opts = set().union(*opts.values()) if opts else set()
    tests_text = "\n".join(open(os.path.join(SRC, "tests", d, f), encoding="utf-8", errors="replace").read()
                           for d in ("lua", "c", "docs") for f in os.listdir(os.path.join(SRC, "tests", d))
                           if f.endswith((".lua", ".c", ".py")))
    missing = []
    for page, fn, text in sections():
        names = [fn] + ALIASES.get(fn, [])
        if not any(n in calls for n in names):
            missing.append("function %-24s never called (%s)" % (fn, page))
        given = set().union(*(opts.get(n, set()) for n in names))
        seen_opt = set()
        for code in re.findall(r"`([^`]+)`", text.split("\n", 1)[0] + "\n" + text):
            for o in re.finditer(r"(?:^|[{,(\s])([a-z_][a-z0-9_]*(?:\.[a-z_][a-z0-9_]*)?)\s*=(?!=)", code):
                seen_opt.add(o.group(1))
        seen_opt |= set(re.findall(r"^\| `([\w.]+)`", text, re.M))
        for o in sorted(seen_opt - NOT_OPTIONS):
            if o.startswith("camdyn"):
                continue
            leaf = o.rpartition(".")[2]
            if o in given or leaf in given or any(g.rpartition(".")[2] == leaf for g in given):
                continue
            elsewhere = o in all_opts or any(g.rpartition(".")[2] == leaf for g in all_opts)
            where = "passed to other calls only" if elsewhere else "never passed"
            missing.append("option   %-24s of %s: %s" % (o, fn, where))
        for s in sorted(set(re.findall(r'`"([a-z][a-z0-9_]*)"`', text))):
            if s not in vals and s not in args and not re.search(r"[\"']" + re.escape(s) + r"[\"']", tests_text):
                missing.append("choice   %-24s of %s: never given" % ('"' + s + '"', fn))
        for ch in sorted(set(re.findall(r"`([a-z_]+\.[a-z_]+)`", text))):
            if ch.startswith("camdyn.") or ch in seen_opt:
                continue
            if ch not in args and not re.search(r"[\"'](?:\w+:)?" + re.escape(ch) + r"[\"']", tests_text):
                missing.append("channel  %-24s of %s: no test names it" % (ch, fn))
    for u in units_documented():
        if u not in units:
            missing.append("unit     %-24s never read" % u)
    for m in missing:
        print(m)
    print("%d gaps" % len(missing))
    return 0


if __name__ == "__main__":
    sys.exit(main())
