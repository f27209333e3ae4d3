#!/usr/bin/env python3
"""Lists every function of the non-test C++ code longer than a screen.

Usage: scripts/long-functions.py [--max N] [--self-test] [PATH ...]

A function's length is counted from the line where its declarator starts
to the line of its closing brace; lambdas and local classes count as part
of the function they are written in. PATHs (files or folders) default to
the project's libraries and application: src tuning identification io app
bench. Prints `file:line: Name: N lines (at most M)` for each one over the
limit (default 60) and exits 1 when there is any, 0 when there is none.
"""
import os
import re
import sys
import tempfile

DEFAULT_ROOTS = ["src", "tuning", "identification", "io", "app", "bench"]
EXTENSIONS = (".h", ".cc", ".cpp", ".hpp")


def code_of(text):
    """The text with comments, string and character literals blanked out
    (newlines kept, so that line numbers stay)."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif text.startswith('R"', i) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            m = re.match(r'R"([^(]*)\(', text[i:])
            end = text.find(")" + m.group(1) + '"', i) if m else -1
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append('""' + re.sub(r"[^\n]", " ", text[i + 2:j]))
            i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            out.append(c + " " * (j - i - 1) + (c if j < n else ""))
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


SCOPE_RE = re.compile(r"\b(namespace|class|struct|union|enum)\b[^(){};=]*$|extern\s*\"\s*\"\s*$")


def functions(text):
    """(name, first line, last line) of every function body at namespace or
    class scope in C++ source `text`."""
    code = code_of(text)
    found = []
    stack = []          # per open brace: "scope", ("function", name, line) or "block"
    head_start = 0      # where the text before the next brace begins
    for i, c in enumerate(code):
        if c in ";":
            if not stack or stack[-1] == "scope":
                head_start = i + 1
        elif c == "{":
            head = code[head_start:i]
            at_scope = not stack or stack[-1] == "scope"
            if not at_scope:
                stack.append("block")
            elif SCOPE_RE.search(head.strip()) or head.strip().startswith("extern"):
                stack.append("scope")
            elif ")" in head and not re.search(r"=\s*$", head.strip()):
                # The declarator: the name before the first '(' of the head.
                stripped = head.lstrip()
                start = head_start + (len(head) - len(stripped))
                m = re.search(r"([~\w:<>,\s*&]*?)(operator\s*\S+?|~?\w+)\s*\(", stripped)
                name = m.group(2) if m else "?"
                first = code.count("\n", 0, start) + 1
                stack.append(("function", name, first))
            else:
                stack.append("block")
            head_start = i + 1
        elif c == "}":
            if not stack:
                continue
            top = stack.pop()
            if isinstance(top, tuple):
                found.append((top[1], top[2], code.count("\n", 0, i) + 1))
            if not stack or stack[-1] == "scope":
                head_start = i + 1
    return found


def source_files(paths):
    for p in paths:
        if os.path.isfile(p):
            yield p
            continue
        for root, _, files in os.walk(p):
            for f in sorted(files):
                if f.endswith(EXTENSIONS):
                    yield os.path.join(root, f)


def long_functions(paths, limit):
    hits = []
    for path in source_files(paths):
        with open(path, encoding="utf-8") as f:
            text = f.read()
        for name, first, last in functions(text):
            if last - first + 1 > limit:
                hits.append(f"{path}:{first}: {name}: {last - first + 1} lines (at most {limit})")
    return hits


def self_test():
    """A short and a long function, a class with a long method, a namespace,
    braces in strings and comments: only the two long ones are reported."""
    body = "\n".join(f"  x += {k};" for k in range(61))
    text = (
        "namespace a {\n"
        "int Short(int x) {\n  return x;  // }\n}\n"
        f"int Long(int x) {{\n{body}\n  return x;\n}}\n"
        "struct S {\n"
        f"  int Method(int x) const {{\n    const char* s = \"{{\";\n{body}\n    return x;\n  }}\n"
        "  int Fine() const { return 1; }\n"
        "};\n"
        "const int kTable[] = {1, 2, 3};\n"
        "}  // namespace a\n"
    )
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "sample.cc")
        with open(path, "w") as f:
            f.write(text)
        hits = long_functions([d], 60)
    names = [h.split(": ")[1] for h in hits]
    ok = names == ["Long", "Method"]
    print("self-test:", "ok" if ok else f"FAILED, reported {hits}")
    return 0 if ok else 1


def main(argv):
    limit = 60
    paths = []
    args = iter(argv)
    for a in args:
        if a == "--max":
            limit = int(next(args))
        elif a == "--self-test":
            return self_test()
        elif a in ("-h", "--help"):
            print(__doc__.strip())
            return 0
        else:
            paths.append(a)
    if not paths:
        root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
        paths = [os.path.join(root, r) for r in DEFAULT_ROOTS]
    hits = long_functions(paths, limit)
    for h in hits:
        print(h)
    return 1 if hits else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
