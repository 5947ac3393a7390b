#!/usr/bin/env python3
"""Lists function bodies longer than a threshold in C++ sources (docs/DESIGN.md: functions that fit on a screen).

A brace-matching reader, not a parser: a body is a `{ … }` at namespace or class depth whose
opening line looks like a function head (a `)` before the `{`, not a control statement).
Lambdas count toward the function that holds them.

  scripts/function_lengths.py [--max N] [--top K] FILE…
exits 1 when a body is longer than --max (default: no limit).
"""
import argparse
import re
import sys

HEAD = re.compile(r"\)\s*(const\s*)?(noexcept\s*)?(override\s*)?(->\s*[\w:<>,\s*&]+)?\s*(:.*)?$")
NOT_FUNCTION = re.compile(r"^\s*(if|for|while|switch|catch|return|else)\b|=\s*\[|\bnamespace\b|\bstruct\b|\bclass\b|\benum\b")


def strip(text):
    text = re.sub(r"/\*.*?\*/", lambda m: "\n" * m.group(0).count("\n"), text, flags=re.S)
    text = re.sub(r"//[^\n]*", "", text)
    text = re.sub(r'R"(\w*)\((.*?)\)\1"', lambda m: '""' + "\n" * m.group(0).count("\n"), text, flags=re.S)
    text = re.sub(r'"(\\.|[^"\\\n])*"', '""', text)
    return re.sub(r"'(\\.|[^'\\\n])*'", "''", text)


def bodies(path):
    lines = strip(open(path, encoding="utf-8").read()).split("\n")
    scopes, found, head = [], [], ""
    for number, line in enumerate(lines, 1):
        for char in line + " ":
            in_function = any(kind == "function" for kind, _, _ in scopes)
            if char == "{":
                before = head.strip()
                is_function = bool(HEAD.search(before)) and not NOT_FUNCTION.search(before)
                scopes.append(("function" if is_function and not in_function else "block", number, before))
                head = ""
            elif char == "}":
                if scopes:
                    kind, start, text = scopes.pop()
                    if kind == "function":
                        name = re.findall(r"([~\w:]+)\s*\(", text)
                        found.append((number - start + 1, path, start, name[0] if name else "?"))
                head = ""
            elif char == ";":
                head = ""
            elif not in_function:
                head = (head + char)[-400:]
    return found


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--max", type=int, default=0)
    parser.add_argument("--top", type=int, default=10)
    parser.add_argument("files", nargs="+")
    args = parser.parse_args()
    found = sorted((b for f in args.files for b in bodies(f)), reverse=True)
    for length, path, start, name in found[: args.top]:
        print(f"{length:5d}  {path}:{start}  {name}")
    too_long = [b for b in found if args.max and b[0] > args.max]
    if too_long:
        print(f"{len(too_long)} function(s) longer than {args.max} lines", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
