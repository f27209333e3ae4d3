#!/usr/bin/env python3
"""Lists the JSON keys spelled more than once in the non-test C++ code.

Usage: scripts/json-keys.py [--self-test] [PATH ...]

A file's keys are declared once, in its struct's Serialize (FASSMC_FIELD
takes the member's own name, so the key is not a string at all); a key
written as a string literal in code that reads or builds JSON by hand
(`j["cost"]`, `j.at("cost")`, `j.value("cost", ..)`, `{"cost", x}` in a
JSON initializer, `Has("cost")`, `Fail("cost", ..)`, `MakeField("cost", ..)`)
is counted, and one spelled in two places is listed: `key: file:line,
file:line`. The vocabulary of JSON Schema itself (io/schema.cc and the
archive), which describes the declarations rather than a file, is not
counted, nor are benchmark counters (`state.counters["samples"]`) and
the names of task coordinates and log columns (NOT_KEYS). PATHs default
to the libraries and the application. Exit status 1 when any key is listed.
"""
import os
import re
import sys
import tempfile

DEFAULT_ROOTS = ["src", "tuning", "identification", "io", "app", "bench"]
KEY = r'"([A-Za-z_$][\w$]*)"'
PATTERNS = [re.compile(p) for p in (
    r'(?<!counters)\[\s*' + KEY + r'\s*\]',
    r'\.(?:at|contains|value|erase|count|find)\(\s*' + KEY,
    r'\b(?:Has|Child|Fail|Accept|Where|Checked|MakeField)\(\s*' + KEY,
    r'\{\s*' + KEY + r'\s*,',
)]
# JSON Schema's own words (the archive and io/schema.cc describe declarations with them).
SCHEMA_WORDS = {"$schema", "$defs", "type", "properties", "additionalProperties", "required", "description",
                "default", "items", "oneOf", "anyOf", "allOf", "const", "enum", "minimum", "maximum",
                "exclusiveMinimum", "exclusiveMaximum", "minItems", "maxItems", "minProperties", "title",
                "prefixItems", "pattern", "propertyNames"}
SCHEMA_FILES = ("io/schema.cc", "io/json_archive.h", "io/json_archive.cc")
# Names that are not JSON keys but which `{"x", ...}` also matches: the task
# coordinates and the CSV columns of the logs (theta1, dtheta1, tau1, ...).
NOT_KEYS = {"x", "y", "z", "phi", "theta", "dtheta", "ddtheta", "tau"}


def strip_comments(text):
    text = re.sub(r"/\*.*?\*/", lambda m: "\n" * m.group(0).count("\n"), text, flags=re.S)
    return re.sub(r"//[^\n]*", "", text)


def keys_in(path, rel):
    with open(path, encoding="utf-8", errors="replace") as f:
        lines = strip_comments(f.read()).split("\n")
    for number, line in enumerate(lines, 1):
        seen = set()
        for pattern in PATTERNS:
            for m in pattern.finditer(line):
                key = m.group(1)
                if key in seen:
                    continue
                seen.add(key)
                if rel.endswith(SCHEMA_FILES) and key in SCHEMA_WORDS:
                    continue
                if key in NOT_KEYS:
                    continue
                yield key, f"{rel}:{number}"


def scan(root, paths):
    places = {}
    for p in paths:
        files = [p] if os.path.isfile(p) else [os.path.join(d, f) for d, _, fs in os.walk(p) for f in fs]
        for path in sorted(files):
            if not path.endswith((".h", ".cc")):
                continue
            rel = os.path.relpath(path, root)
            for key, where in keys_in(path, rel):
                places.setdefault(key, []).append(where)
    return {k: v for k, v in places.items() if len(v) > 1}


def self_test():
    with tempfile.TemporaryDirectory() as d:
        with open(os.path.join(d, "a.cc"), "w") as f:
            f.write('j["cost"] = 1;\nx = j.at("cost");\n// j["comment"]\nnlohmann::json o = {{"once", 1}};\n'
                    'y = {{"twice", 2}};\nz = r.value("twice", 0);\n'
                    's.counters["rate"] = 1;\ns.counters["rate"] = 2;\nn = {"theta", "tau"};\nm = {"theta", "tau"};\n')
        got = scan(d, [d])
        ok = set(got) == {"cost", "twice"}
        print("self-test:", "ok" if ok else f"FAILED, got {got}")
        return 0 if ok else 1


def main(argv):
    if "--self-test" in argv:
        return self_test()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    paths = [a for a in argv if not a.startswith("--")] or [os.path.join(root, r) for r in DEFAULT_ROOTS]
    twice = scan(root, paths)
    for key in sorted(twice):
        print(f"{key}: {', '.join(twice[key])}")
    return 1 if twice else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
