#!/usr/bin/env python3
"""The host's size figures (issue 28): functions over 150 lines and files over 600 lines in
host/src and the Linux device simulator (firmware/port/linux), each offender listed, then

  BENCH host_functions_over_150_lines <n>
  BENCH host_files_over_600_lines <n>

  code_size.py ROOT [--list]

A function is a brace block whose head ends in a parameter list (after the comments, strings and
preprocessor lines are blanked), opened at namespace, extern "C" or class level; lambdas and
local classes count as part of the function around them. Its length runs from the first line of
its head to its closing brace. A file's length is its line count.
"""
import os
import re
import sys

FUNCTION_LINES = 150
FILE_LINES = 600
CONTAINER = re.compile(r'\b(namespace|class|struct|union|enum)\b|extern\s*"C"')
TRAILER = re.compile(r'\)\s*(const|noexcept|override|final|mutable|volatile|&|&&|\s)*'
                     r'(->\s*[\w:<>,\s*&]+)?\s*(:\s*[^{};]*)?$')


def blank(text):
    """The text with comments, string and character literals and preprocessor lines replaced
    by spaces (newlines kept, so line numbers stay)."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            k = text.find("\n", i)
            k = n if k < 0 else k
            out.append(" " * (k - i))
            i = k
        elif text.startswith("/*", i):
            k = text.find("*/", i + 2)
            k = n if k < 0 else k + 2
            out.append(re.sub(r"[^\n]", " ", text[i:k]))
            i = k
        elif text.startswith('R"', i) and re.match(r'R"([^(\s]*)\(', text[i:]):
            tag = re.match(r'R"([^(\s]*)\(', text[i:]).group(1)
            k = text.find(")" + tag + '"', i)
            k = n if k < 0 else k + len(tag) + 2
            out.append(re.sub(r"[^\n]", " ", text[i:k]))
            i = k
        elif c in "\"'" and not (c == "'" and i > 0 and text[i - 1].isalnum()):
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            out.append(" " * (j - i))
            i = j
        else:
            out.append(c)
            i += 1
    lines = "".join(out).split("\n")
    cont = False
    for k, line in enumerate(lines):
        if cont or line.lstrip().startswith("#"):
            cont = line.endswith("\\")
            lines[k] = " " * len(line)
    return "\n".join(lines)


def functions(text):
    """(name-ish head, first line, last line) of every function of a C/C++ source."""
    src = blank(text)
    found = []
    stack = []  # per open brace: "container", "function" or "block"
    head_start = 0  # offset where the current statement's head begins
    i = 0
    fn_start = None
    for i, c in enumerate(src):
        if c in ";}":
            if c == "}" and stack:
                kind = stack.pop()
                if kind == "function" and all(k == "container" for k in stack):
                    found.append((fn_start[0], fn_start[1], src.count("\n", 0, i) + 1))
            head_start = i + 1
        elif c == "{":
            at_container_level = all(k == "container" for k in stack)
            head = src[head_start:i].strip()
            if not at_container_level:
                stack.append("block")
            elif CONTAINER.search(head.split("(")[0]) and not head.rstrip().endswith(")"):
                stack.append("container")
            elif TRAILER.search(head) or re.search(r"\)\s*$", head):
                stack.append("function")
                first = head_start + (len(src[head_start:i]) - len(src[head_start:i].lstrip()))
                fn_start = (" ".join(head.split())[:80], src.count("\n", 0, first) + 1)
            else:
                stack.append("block")  # an initialiser list, an array, ...
            head_start = i + 1
    return found


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    root = sys.argv[1]
    listing = "--list" in sys.argv[2:]
    long_functions, long_files = [], []
    walked = [w for base in ("host/src", "firmware/port/linux")
              for w in os.walk(os.path.join(root, base))]
    for dirpath, _, names in walked:
        for name in sorted(names):
            if not name.endswith((".cpp", ".hpp", ".h", ".c")):
                continue
            path = os.path.join(dirpath, name)
            rel = os.path.relpath(path, root)
            with open(path, encoding="utf-8") as f:
                text = f.read()
            lines = text.count("\n") + (0 if text.endswith("\n") else 1)
            if lines > FILE_LINES:
                long_files.append((lines, rel))
            for head, first, last in functions(text):
                if last - first + 1 > FUNCTION_LINES:
                    long_functions.append((last - first + 1, f"{rel}:{first}", head))
    if listing:
        for n, where, head in sorted(long_functions, reverse=True):
            print(f"function {n:4d} lines  {where}  {head}")
        for n, rel in sorted(long_files, reverse=True):
            print(f"file     {n:4d} lines  {rel}")
    print(f"BENCH host_functions_over_{FUNCTION_LINES}_lines {len(long_functions)}")
    print(f"BENCH host_files_over_{FILE_LINES}_lines {len(long_files)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
