"""Every format given to lua_pushfstring, lua_pushvfstring, luaL_error and
cdL_error uses only what lua_pushfstring understands: %%, %s, %d, %I, %f, %p,
%c and %U, with no flags, width or precision (issue 13: "%.4f" raised
"invalid option '%.' to 'lua_pushfstring'" at run time)."""
import re, sys, pathlib

CALLS = {"lua_pushfstring": 1, "lua_pushvfstring": 1, "luaL_error": 1, "cdL_error": 2}
ALLOWED = set("%sdIfpcU")
LITERAL = re.compile(r'"((?:[^"\\]|\\.)*)"')


def split_args(text, start):
    """The argument texts of the call whose '(' is at text[start]."""
    depth, args, cur, i, in_str = 0, [], "", start, None
    while i < len(text):
        ch = text[i]
        if in_str:
            cur += ch
            if ch == "\\":
                cur += text[i + 1]
                i += 1
            elif ch == in_str:
                in_str = None
        elif ch in "\"'":
            in_str = ch
            cur += ch
        elif ch == "(":
            depth += 1
            if depth > 1:
                cur += ch
        elif ch == ")":
            depth -= 1
            if depth == 0:
                args.append(cur.strip())
                return args
            cur += ch
        elif ch == "," and depth == 1:
            args.append(cur.strip())
            cur = ""
        else:
            cur += ch
        i += 1
    return args


def main(root):
    bad, checked = [], 0
    for path in sorted(pathlib.Path(root).rglob("*.c")):
        text = path.read_text()
        for name, fmt_index in CALLS.items():
            for m in re.finditer(r"\b%s\s*\(" % name, text):
                line = text.count("\n", 0, m.start()) + 1
                args = split_args(text, m.end() - 1)
                if len(args) <= fmt_index:
                    continue
                parts = LITERAL.findall(args[fmt_index])
                if not parts:
                    continue   # a variable format: the definition, or a va_list pass-through
                fmt = "".join(parts)
                checked += 1
                i = 0
                while i < len(fmt):
                    if fmt[i] == "%":
                        nxt = fmt[i + 1] if i + 1 < len(fmt) else ""
                        if nxt not in ALLOWED:
                            bad.append("%s:%d: %s(\"%s\"): '%%%s' is not a lua_pushfstring option"
                                       % (path, line, name, fmt, nxt))
                        i += 2
                    else:
                        i += 1
    for b in bad:
        print(b)
    print("%d formats checked, %d bad" % (checked, len(bad)))
    return 1 if bad or checked == 0 else 0


sys.exit(main(sys.argv[1]))
