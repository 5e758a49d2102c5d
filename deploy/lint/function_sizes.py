#!/usr/bin/env python3
"""Lists the functions of C/C++ files that are longer than a bound.

    function_sizes.py [--max N] FILE...

A function is a brace block whose head ends with a parameter list (lambdas
count as part of the function around them). Comments, strings and raw
strings are blanked first, so braces in them do not count. Exits 1 when a
function is over the bound, unless its definition line carries the marker
`// lint: table` (a data table such as the scenario's field list).
"""
import argparse
import re
import sys

NOT_A_FUNCTION = re.compile(r".*\b(namespace|class|struct|enum|union)\b[^()]*$")
CONTROL = re.compile(r"\b(if|for|while|switch|catch)\s*\([^;{}]*$")
PARAMS_END = re.compile(r"\)\s*(const|noexcept|override|final|mutable|->\s*[\w:<>,\s*&]+|\s)*$")
CTOR_INIT = re.compile(r"\)\s*:\s*[\w:]+[({]")


def blank(src):
    """src with comments and string literals replaced by spaces (newlines kept)."""
    out, i, n = [], 0, len(src)
    while i < n:
        if src.startswith("//", i):
            j = src.find("\n", i)
            j = n if j < 0 else j
        elif src.startswith("/*", i):
            j = src.find("*/", i + 2)
            j = n if j < 0 else j + 2
        elif src.startswith('R"', i) and (i == 0 or not (src[i - 1].isalnum() or src[i - 1] == "_")):
            m = re.match(r'R"([^(\s]*)\(', src[i:])
            if not m:
                out.append(src[i])
                i += 1
                continue
            end = ")" + m.group(1) + '"'
            j = src.find(end, i)
            j = n if j < 0 else j + len(end)
        elif src[i] in "\"'":
            j = i + 1
            while j < n and src[j] != src[i] and src[j] != "\n":
                j += 2 if src[j] == "\\" else 1
            j += 1
        else:
            out.append(src[i])
            i += 1
            continue
        out.append(re.sub(r"[^\n]", " ", src[i:j]))
        i = j
    return "".join(out)


def functions(text):
    """(first line, line count, name) of every top-level function body in text."""
    s = blank(text)
    stack, found, head_start = [], [], 0
    for i, c in enumerate(s):
        if c == "{":
            head = " ".join(s[head_start:i].split())
            in_function = any(kind == "fn" for kind, _, _ in stack)
            is_fn = (not in_function and (PARAMS_END.search(head) or CTOR_INIT.search(head))
                     and not CONTROL.search(head[-300:]) and not NOT_A_FUNCTION.match(head))
            names = re.findall(r"([~\w:]+)\s*\(", head)
            stack.append(("fn" if is_fn else "block", s.count("\n", 0, i) + 1, names[0] if names else "?"))
            head_start = i + 1
        elif c == "}":
            if stack:
                kind, line, name = stack.pop()
                if kind == "fn":
                    found.append((line, s.count("\n", 0, i) + 1 - line + 1, name))
            head_start = i + 1
        elif c == ";":
            head_start = i + 1
    return found


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max", type=int, default=100, help="longest function allowed, in lines (default 100)")
    ap.add_argument("files", nargs="+")
    args = ap.parse_args()
    over = 0
    for path in args.files:
        text = open(path, encoding="utf-8").read()
        lines = text.splitlines()
        for line, count, name in functions(text):
            if count <= args.max:
                continue
            marked = any("lint: table" in lines[k] for k in range(max(0, line - 3), min(len(lines), line + 1)))
            if not marked:
                print(f"{path}:{line}: {name} is {count} lines (at most {args.max}): cut it into named steps")
                over += 1
    if over:
        print(f"function_sizes: {over} function(s) over {args.max} lines")
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
