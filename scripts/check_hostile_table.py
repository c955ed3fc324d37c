#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Every test that docs/HOSTILE_INPUT.md names exists: a GoogleTest `Suite.Name` (or `Suite.*`) in
tests/, a tool case `tools.GROUP.CASE` (or `tools.GROUP.*`) as a case of a tests/tools/*_cases.sh
script, and a Python test `file.py::function` (or a bare `test_*` function, or `file.py`) in
python/tests/. Exits 1 and lists the missing ones."""
import pathlib
import re
import sys


def names_in_table(text):
    """The backticked names in the last column of every table row."""
    names = []
    for line in text.splitlines():
        if not line.startswith("|") or line.startswith("|---") or line.startswith("| input"):
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        names += re.findall(r"`([^`]+)`", cells[-1])
    return names


def exists(name, root):
    tests, python = root / "tests", root / "python" / "tests"
    cpp = "\n".join(p.read_text(errors="replace") for p in tests.rglob("*.cpp"))
    if name.startswith("tools."):
        parts = name.split(".")
        if len(parts) != 3:
            return False
        cases = "\n".join(p.read_text(errors="replace") for p in (tests / "tools").glob("*_cases.sh"))
        return parts[2] == "*" or re.search(r"^\s*" + re.escape(parts[2]) + r"\)", cases, re.M) is not None
    if "::" in name:
        file, function = name.split("::", 1)
        path = python / file
        return path.is_file() and re.search(r"def " + re.escape(function) + r"\b", path.read_text()) is not None
    if name.endswith(".py") or name.startswith("test_"):
        base = name.split(" ")[0]
        if base.endswith(".py"):
            return (python / base).is_file()
        return any(re.search(r"def " + re.escape(base) + r"\b", p.read_text()) for p in python.glob("*.py"))
    match = re.fullmatch(r"(\w+)\.(\w+|\*)", name.split(" ")[0])
    if not match:
        return True  # not a test name (a test binary in parentheses, an option)
    suite, test = match.groups()
    pattern = r"TEST(_F|_P)?\s*\(\s*" + suite + r"\s*,\s*" + (r"\w+" if test == "*" else test) + r"\s*\)"
    return re.search(pattern, cpp) is not None


def self_test(root):
    """A row naming tests that do not exist is found; one naming tests that do is not."""
    text = ("| input | gets | test |\n|---|---|---|\n| a | b | `NoSuchSuite.NoSuchTest`, `tools.hostile.no_such_case`, "
            "`test_hostile_input.py::test_no_such_thing` |\n| c | d | `FarParts.*`, `tools.hostile.levels_budget` |\n")
    names = names_in_table(text)
    missing = [n for n in names if not exists(n, root)]
    ok = missing == names[:3]
    print("self-test " + ("passed" if ok else f"failed: missing {missing}"))
    return 0 if ok else 1


def main():
    root = pathlib.Path(sys.argv[2] if sys.argv[1:2] == ["--self-test"] and len(sys.argv) > 2 else
                        (sys.argv[1] if len(sys.argv) > 1 and sys.argv[1] != "--self-test" else "."))
    if "--self-test" in sys.argv:
        return self_test(root)
    names = names_in_table((root / "docs" / "HOSTILE_INPUT.md").read_text())
    missing = [n for n in names if not exists(n, root)]
    for n in missing:
        print(f"docs/HOSTILE_INPUT.md names {n}, which no test defines", file=sys.stderr)
    print(f"{len(names) - len(missing)} of {len(names)} named tests found")
    return 1 if missing or not names else 0


if __name__ == "__main__":
    sys.exit(main())
