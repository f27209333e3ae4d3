#!/usr/bin/env python3
"""Writes the pages of docs/ that come from the binary, or checks them.

    generate-docs.py FASSMC_BINARY SOURCE_DIR [--check]

(a) docs/formats/NAME.md for every file kind of `fassmc schema --list`: the
    fields of its declaration (path, type, default, constraint, description),
    rendered from `fassmc schema NAME`, which the code derives from the same
    declaration the readers and writers walk; and docs/formats/README.md,
    their index.
(b) In every docs/commands/COMMAND.md, the code block that starts with
    `$ build/fassmc COMMAND --help`: the command's --help as it is.
With --check nothing is written: every page that differs from what would be
written is listed, and the exit status is 1 (the test suite runs this).
"""
import json
import os
import re
import subprocess
import sys

HELP_BLOCK = re.compile(r"(```\n\$ build/fassmc ([\w-]+) --help\n)(.*?)(```)", re.S)


def run(binary, *args):
    out = subprocess.run([binary, *args], capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"generate-docs: {binary} {' '.join(args)} failed ({out.returncode}): {out.stderr.strip()}")
    return out.stdout


def type_of(s):
    if "enum" in s:
        return " \\| ".join(f"`{json.dumps(v)}`" for v in s["enum"])
    if "const" in s:
        return f"`{json.dumps(s['const'])}`"
    t = s.get("type")
    if isinstance(t, list):
        return " or ".join(t)
    if t == "array":
        items = s.get("items", {})
        inner = type_of(items) if items else "any"
        return f"array of {inner}"
    if t is None and ("oneOf" in s or "anyOf" in s):
        kinds = []
        for b in s.get("oneOf", s.get("anyOf")):
            k = "object" if "properties" in b else type_of(b)
            if k not in kinds:
                kinds.append(k)
        return " or ".join(kinds)
    return t or "any"


def constraint_of(s):
    parts = []
    for key, sign in (("minimum", ">="), ("exclusiveMinimum", ">"), ("maximum", "<="), ("exclusiveMaximum", "<")):
        if key in s:
            parts.append(f"{sign} {s[key]:g}" if isinstance(s[key], (int, float)) else f"{sign} {s[key]}")
    for key, word in (("minItems", "at least"), ("maxItems", "at most")):
        if key in s:
            parts.append(f"{word} {s[key]} items")
    items = s.get("items")
    if isinstance(items, dict) and items.get("type") in ("number", "integer"):
        inner = constraint_of(items)
        if inner:
            parts.append(f"each {inner}")
    return ", ".join(parts)


def cell(text):
    return str(text).replace("|", "\\|").replace("\n", " ")


def default_of(s):
    if "default" not in s:
        return ""
    d = json.dumps(s["default"], separators=(", ", ": "))
    return f"`{d}`" if len(d) <= 60 else "(see the schema)"


def object_branches(s):
    """The object schemas a schema stands for: itself, or its oneOf branches."""
    if "properties" in s:
        return [("", s)]
    out = []
    for b in s.get("oneOf", []) + s.get("anyOf", []):
        if "properties" not in b:
            continue
        disc = [k for k, v in b["properties"].items() if "const" in v or ("enum" in v and len(v["enum"]) == 1)]
        label = ""
        if disc:
            k = disc[0]
            v = b["properties"][k].get("const", b["properties"][k].get("enum", [None])[0])
            label = f"{k} = {json.dumps(v)}"
        out.append((label, b))
    return out


def rows(s, prefix, out):
    """One table row per field, nested objects and arrays of objects flattened."""
    for label, obj in object_branches(s):
        required = set(obj.get("required", []))
        where = f" (when {label})" if label else ""
        for key, field in obj.get("properties", {}).items():
            path = f"{prefix}{key}"
            req = " (required)" if key in required else ""
            out.append((f"`{path}`{where}", type_of(field), default_of(field), constraint_of(field),
                        field.get("description", "") + req))
            if object_branches(field) and "properties" in json.dumps(field):
                rows(field, path + ".", out)
            items = field.get("items")
            if isinstance(items, dict) and object_branches(items):
                rows(items, path + "[].", out)
            extra = field.get("additionalProperties")
            if isinstance(extra, dict) and object_branches(extra):
                rows(extra, path + ".NAME.", out)


def format_page(name, schema):
    title = schema.get("title", name)
    lines = [f"# `{name}`", "", f"{title}.", "",
             "Written by `scripts/generate-docs.py` from `fassmc schema " + name + "`, which the code derives",
             "from the declaration the reader and the writer of this file walk; the test suite fails",
             "when this page differs from what it writes. How fields are read, and what an error says:",
             "[File formats](../formats.md).", ""]
    if schema.get("description"):
        lines += [schema["description"], ""]
    table = []
    rows(schema, "", table)
    if table:
        lines += ["| Field | Type | Default | Constraint | Description |", "|---|---|---|---|---|"]
        lines += ["| " + " | ".join(cell(c) for c in r) + " |" for r in table]
    else:
        lines += ["(a value without fields: " + type_of(schema) + ")"]
    return "\n".join(lines) + "\n"


def index_page(names, titles):
    lines = ["# File kinds", "",
             "One page per kind of file fassmc reads or writes, each generated from its declaration",
             "(`scripts/generate-docs.py`; `fassmc schema NAME` prints the same as a JSON Schema).", ""]
    lines += [f"- [`{n}`]({n}.md): {titles[n]}" for n in names]
    return "\n".join(lines) + "\n"


def expected_pages(binary, source):
    names = run(binary, "schema", "--list").split()
    pages, titles = {}, {}
    for name in names:
        schema = json.loads(run(binary, "schema", name))
        titles[name] = schema.get("title", name)
        pages[os.path.join(source, "docs", "formats", name + ".md")] = format_page(name, schema)
    pages[os.path.join(source, "docs", "formats", "README.md")] = index_page(names, titles)
    commands = os.path.join(source, "docs", "commands")
    for page in sorted(os.listdir(commands)):
        path = os.path.join(commands, page)
        with open(path) as f:
            text = f.read()

        def help_of(m):
            usage = run(binary, m.group(2), "--help").replace(binary, "build/fassmc")
            usage = usage[usage.find("Usage:"):].rstrip("\n") + "\n"  # the summary line is the page's own
            return m.group(1) + usage + m.group(4)

        new = HELP_BLOCK.sub(help_of, text)
        if new != text:
            pages[path] = new
    return pages


def main(argv):
    args = [a for a in argv if not a.startswith("--")]
    if len(args) != 2:
        sys.exit(__doc__)
    binary, source = os.path.abspath(args[0]), os.path.abspath(args[1])
    check = "--check" in argv
    pages = expected_pages(binary, source)
    stale = []
    for path, text in pages.items():
        old = open(path).read() if os.path.exists(path) else None
        if old == text:
            continue
        stale.append(os.path.relpath(path, source))
        if not check:
            with open(path, "w") as f:
                f.write(text)
    known = {os.path.basename(p) for p in pages if os.sep + "formats" + os.sep in p}
    for page in sorted(os.listdir(os.path.join(source, "docs", "formats"))):
        if page.endswith(".md") and page not in known:
            stale.append(f"docs/formats/{page} (no such file kind)")
    for s in stale:
        print(("stale: " if check else "wrote: ") + s)
    return 1 if check and stale else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
