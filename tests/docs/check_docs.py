#!/usr/bin/env python3
"""Checks the documentation against the tree and the binary.

    check_docs.py FASSMC_BINARY SOURCE_DIR
    check_docs.py --self-test

(a) Every relative link [text](path) or [text](path#anchor) in README.md,
    CHANGELOG.md and docs/**/*.md names a file or folder of the tree, and an
    anchor names a heading of that file (GitHub's slugs).
(b) Every citation of a docs page (docs/NAME.md or docs/NAME.md#anchor) in a
    comment of the sources resolves the same way.
(c) Every flag shown for a command (in code blocks and inline code: a command
    line `fassmc SUBCOMMAND --flag ...` or `build/fassmc ...`, continuation
    lines ending in a backslash included) is in `FASSMC_BINARY SUBCOMMAND --help`.
(d) --self-test runs the checks on a small tree with one fault of each kind
    and a fake binary, and exits 0 only if each fault is reported.
Exit status 0 when all is well, 1 with one line per problem.
"""
import os
import re
import subprocess
import sys
import tempfile

SOURCE_DIRS = ["src", "tuning", "identification", "io", "app", "bench", "experiments", "scripts",
               "tests", "cmake", "examples"]
SOURCE_SUFFIXES = (".h", ".cc", ".sh", ".py", ".cmake", ".in")
FENCE = re.compile(r"^\s*(```|~~~)")
LINK = re.compile(r"!?\[[^\]]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
INLINE_CODE = re.compile(r"(`+)(.+?)\1")
CITATION = re.compile(r"(?<![\w./-])docs/[\w./-]*?\.md(?:#[\w-]+)?")
COMMAND = re.compile(r"(?:^|(?<=[\s/\"'(=]))fassmc\s+(\S+)(.*)")
FLAG = re.compile(r"(?<![\w-])--[A-Za-z][\w-]*")
# A command line ends at ';', '&&', '||', a '#' comment, or a pipe into another
# program ('| head'); a '|' between alternatives ('[--a X | --b Y]') does not end it.
LINE_END = re.compile(r";|&&|\|\||\s#|\s\|\s+(?=[\w./$\"'])")


def slug(heading):
    """GitHub's anchor of a heading: lower case, spaces to '-', no punctuation but '-' and '_'."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", heading)  # a link's text
    return re.sub(r"[^\w\- ]", "", text.strip().lower()).replace(" ", "-")


def split_markdown(text):
    """(prose lines, code-block lines), each as (line number, text)."""
    prose, code, fence = [], [], None
    for number, line in enumerate(text.splitlines(), 1):
        match = FENCE.match(line)
        if match and (fence is None or match.group(1) == fence):
            fence = match.group(1) if fence is None else None
        elif fence is None:
            prose.append((number, line))
        else:
            code.append((number, line))
    return prose, code


anchor_cache = {}


def anchors(path):
    if path not in anchor_cache:
        with open(path, encoding="utf-8") as f:
            prose, _ = split_markdown(f.read())
        seen, result = {}, set()
        for _, line in prose:
            match = re.match(r"^#{1,6}\s+(.*?)\s*#*\s*$", line)
            if match:
                base = slug(match.group(1))
                count = seen.get(base, 0)
                seen[base] = count + 1
                result.add(base if count == 0 else f"{base}-{count}")
        anchor_cache[path] = result
    return anchor_cache[path]


def resolve(target, from_file, root):
    """None if target (path, path#anchor or #anchor) resolves, else what is wrong."""
    path, _, anchor = target.partition("#")
    full = os.path.normpath(os.path.join(os.path.dirname(from_file), path)) if path else from_file
    if os.path.commonpath([os.path.abspath(full), os.path.abspath(root)]) != os.path.abspath(root):
        return f"'{target}' leaves the tree"
    if not os.path.exists(full):
        return f"'{target}': no file {os.path.relpath(full, root)}"
    if anchor:
        if not full.endswith(".md") or os.path.isdir(full):
            return f"'{target}': an anchor into a file that is not Markdown"
        if anchor not in anchors(full):
            return f"'{target}': no heading '#{anchor}' in {os.path.relpath(full, root)}"
    return None


def doc_files(root):
    files = [os.path.join(root, name) for name in ("README.md", "CHANGELOG.md")]
    for folder, _, names in os.walk(os.path.join(root, "docs")):
        files += [os.path.join(folder, n) for n in sorted(names) if n.endswith(".md")]
    return [f for f in files if os.path.isfile(f)]


def check_links(root, problems):
    for doc in doc_files(root):
        with open(doc, encoding="utf-8") as f:
            prose, _ = split_markdown(f.read())
        lines = {number: INLINE_CODE.sub(lambda m: " " * len(m.group(0)), line) for number, line in prose}
        text = "\n".join(lines.get(n, "") for n in range(1, max(lines, default=0) + 1))  # a link may span lines
        for match in LINK.finditer(text):
            target = match.group(1)
            if re.match(r"^[a-z][a-z0-9+.-]*:", target, re.I):  # https:, mailto:, ...
                continue
            wrong = resolve(target, doc, root)
            if wrong:
                number = text.count("\n", 0, match.start()) + 1
                problems.append(f"{os.path.relpath(doc, root)}:{number}: broken link {wrong}")


def comments(path, text):
    """The comment text of each line (C++: // and /* */; the others: #)."""
    c_like = path.endswith((".h", ".cc"))
    in_block = False
    for number, line in enumerate(text.splitlines(), 1):
        if c_like:
            if in_block or "//" in line or "/*" in line:
                start = 0 if in_block else min(i for i in (line.find("//"), line.find("/*")) if i >= 0)
                in_block = ("/*" in line[start:] or in_block) and "*/" not in line[start:]
                yield number, line[start:]
        elif "#" in line:
            yield number, line[line.find("#"):]


def check_citations(root, problems):
    me = os.path.join("tests", "docs", "check_docs.py")  # its self-test's faults are on purpose
    for top in SOURCE_DIRS:
        for folder, _, names in os.walk(os.path.join(root, top)):
            for name in sorted(names):
                path = os.path.join(folder, name)
                if not (name.endswith(SOURCE_SUFFIXES) or name == "CMakeLists.txt") or os.path.relpath(path, root) == me:
                    continue
                with open(path, encoding="utf-8", errors="replace") as f:
                    text = f.read()
                for number, comment in comments(path, text):
                    for target in CITATION.findall(comment):
                        wrong = resolve(target, os.path.join(root, "README.md"), root)
                        if wrong:
                            problems.append(f"{os.path.relpath(path, root)}:{number}: citation {wrong}")


def command_lines(root):
    """(file, line number, command line) for each code line and inline code span of the docs."""
    for doc in doc_files(root):
        with open(doc, encoding="utf-8") as f:
            prose, code = split_markdown(f.read())
        joined, start = "", None
        for number, line in code:
            start = number if not joined else start
            if line.rstrip().endswith("\\"):
                joined += line.rstrip()[:-1] + " "
                continue
            yield doc, start, joined + line
            joined = ""
        if joined:
            yield doc, start, joined
        for number, line in prose:
            for _, span in INLINE_CODE.findall(line):
                yield doc, number, span


class Help:
    """The subcommands and the flags of each, from the binary's --help."""

    def __init__(self, binary):
        self.binary, self.texts, self.error = binary, {}, ""
        top = self.run([])
        self.subcommands = set()
        if top is not None:
            section = re.split(r"^subcommands:", top, maxsplit=1, flags=re.I | re.M)[1:]
            self.subcommands = set(re.findall(r"^\s+([a-z][\w-]*)\s", "".join(section), re.M))

    def options(self, args):
        """The flags the help lists, one option a line ('  -h,--help  ...', '  --out TEXT ...')."""
        return set(re.findall(r"^\s+(?:-\w,)?(--[\w-]+)", self.run(args) or "", re.M))

    def run(self, args):
        key = tuple(args)
        if key not in self.texts:
            try:
                out = subprocess.run([self.binary, *args, "--help"], capture_output=True, text=True, timeout=60)
                self.texts[key] = out.stdout + out.stderr
            except (OSError, subprocess.SubprocessError) as error:
                self.texts[key] = None
                self.error = str(error)
        return self.texts[key]


def check_flags(root, binary, problems):
    help_ = Help(binary)
    if help_.run([]) is None:
        problems.append(f"{binary}: cannot run it ({help_.error})")
        return
    for doc, number, line in command_lines(root):
        for segment in LINE_END.split(line):
            match = COMMAND.search(segment)
            if not match:
                continue
            word, rest = match.group(1), match.group(2)
            if word.startswith("--"):
                sub, rest = [], word + rest
            elif word in help_.subcommands:
                sub = [word]
            else:
                if re.fullmatch(r"[a-z][a-z0-9-]*", word) and FLAG.search(rest):
                    problems.append(f"{os.path.relpath(doc, root)}:{number}: unknown subcommand 'fassmc {word}'")
                continue
            known = help_.options(sub) | {"--help", "--version"}
            for flag in FLAG.findall(rest):
                if flag not in known:
                    name = " ".join(["fassmc", *sub])
                    problems.append(f"{os.path.relpath(doc, root)}:{number}: '{name}' has no flag {flag}")


def check(binary, root):
    problems = []
    check_links(root, problems)
    check_citations(root, problems)
    check_flags(root, binary, problems)
    return problems


def self_test():
    """A small tree with one of each fault: each must be reported, and nothing else."""
    files = {
        "README.md": "# Top\n\n[fine](docs/page.md#a-heading-with-code) [gone](docs/missing.md)\n",
        "docs/page.md": ("# Page\n\n## A heading, with `code`!\n\n[no such heading](#nowhere)\n\n"
                         "```\nbuild/fassmc simulate --config S.json \\\n    --out DIR --bogus\n"
                         "# a shell comment, not a heading\n```\n\nInline: `fassmc simulate --quiet`.\n"),
        "src/a.h": "// See " + "docs/page.md#page and " + "docs/page.md#absent.\nint a;\n",
        "fake_fassmc": ("#!/bin/sh\nif [ \"$1\" = simulate ]; then printf 'Options:\\n  --config TEXT\\n  --out TEXT\\n"
                        "  --quiet   not --bogus\\n';\nelse printf 'Usage: fassmc\\nSubcommands:\\n  simulate   one run\\n'; fi\n"),
    }
    expected = ["README.md:3: broken link 'docs/missing.md'",
                "docs/page.md:5: broken link '#nowhere'",
                "src/a.h:1: citation 'docs/page.md#absent'",
                "docs/page.md:8: 'fassmc simulate' has no flag --bogus"]
    with tempfile.TemporaryDirectory() as root:
        for name, text in files.items():
            os.makedirs(os.path.dirname(os.path.join(root, name)), exist_ok=True)
            with open(os.path.join(root, name), "w", encoding="utf-8") as f:
                f.write(text)
        os.chmod(os.path.join(root, "fake_fassmc"), 0o755)
        problems = check(os.path.join(root, "fake_fassmc"), root)
    missed = [e for e in expected if not any(p.startswith(e) for p in problems)]
    extra = [p for p in problems if not any(p.startswith(e) for e in expected)]
    for line in missed:
        print(f"self-test: not reported: {line}")
    for line in extra:
        print(f"self-test: reported wrongly: {line}")
    return 1 if missed or extra else 0


def main(argv):
    if argv[1:] == ["--self-test"]:
        return self_test()
    if len(argv) != 3:
        print("usage: check_docs.py FASSMC_BINARY SOURCE_DIR | --self-test", file=sys.stderr)
        return 2
    problems = check(argv[1], os.path.abspath(argv[2]))
    for line in problems:
        print(line)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
