#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Find functions over the house's size limits.

Every C++ function defined in include/, src/, python/src/, samples/, bench/ and fuzz/ may have at
most 80 lines, but a `main` in samples/, bench/ or fuzz/ (a tool's, a benchmark's), which may have
120. A C++ function's lines are counted as clang-tidy's readability-function-size counts them: the
line of the closing brace of its body minus the line of the opening brace (blank lines and comments
included); scripts/cxx_functions.py finds them. Every Python function of a .py file outside tests
(bench/, scripts/, python/pcl_ppss/, ...: any directory but those named tests, build trees, hidden
and data directories) may have at most 80 lines, a module's `main` 120, counted alike: the last line
of its body minus the line of its `def` (decorators left out), found with Python's ast. Functions
defined inside a function (lambdas, local classes, nested defs) count as part of it.

    scripts/check_function_size.py [--root DIR]                      # list every function over its limit
    scripts/check_function_size.py [--root DIR] --allowlist FILE     # exit 1 unless the list matches
    scripts/check_function_size.py [--root DIR] --all                # every function, longest first

The allowlist holds one function per line, `file function reason` (file relative to the root,
function as this script names it, e.g. `MLSSmoothing::performProcessing`, `Report.render` for a
Python method), '#' starts a comment. With it, the check fails on a function over its limit that
the list does not hold, and on an entry that is no longer over its limit (so the list only shrinks).
"""

import argparse
import ast
import os
import sys

import allowlist
import cxx_functions

CXX_DIRS = ("include", "src", "python/src", "samples", "bench", "fuzz")
MAIN_DIRS = ("samples", "bench", "fuzz")  # where a C++ main is a program's: MAIN_LIMIT
LIMIT = 80
MAIN_LIMIT = 120
CXX_EXTENSIONS = (".cpp", ".hpp", ".h", ".cc", ".hh", ".cxx", ".hxx")
SKIPPED_DIRS = {"tests", "data", "out", "__pycache__"}


class PythonFunction:
    def __init__(self, path, name, line, lines):
        self.path, self.name, self.line, self.lines = path, name, line, lines


def python_functions(source, path):
    """Every function and method of a Python module, nested functions counted as part of theirs."""
    found = []

    def visit(node, prefix):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                found.append(PythonFunction(path, prefix + child.name, child.lineno, child.end_lineno - child.lineno))
            elif isinstance(child, ast.ClassDef):
                visit(child, prefix + child.name + ".")
            elif not isinstance(child, (ast.Lambda, ast.expr)):
                visit(child, prefix)  # a def under `if __name__ == ...:`, `try:`, ...

    visit(ast.parse(source, filename=path), "")
    return found


def walk(root, dirs, accept):
    """The files under root/dir for each dir (root itself for "") that accept(name) takes, sorted;
    directories named tests, data, out, build*, hidden ones skipped."""
    for d in dirs:
        for directory, subdirs, files in os.walk(os.path.join(root, d)):
            subdirs[:] = sorted(s for s in subdirs if not (s.startswith(".") or s.startswith("build")
                                                             or s in SKIPPED_DIRS))
            for f in sorted(files):
                if accept(f):
                    yield os.path.join(directory, f)


def cxx_limits(root):
    """(function, limit) of every C++ function the limits apply to."""
    namespaces = {"std", "pcl", "Eigen"}
    parsed = []
    for path in walk(root, CXX_DIRS, lambda name: name.endswith(CXX_EXTENSIONS)):
        with open(path, encoding="utf-8", errors="replace") as f:
            tokens = cxx_functions.tokenize(cxx_functions.blank_noncode(f.read()))
        parsed.append((path, tokens))
        # Namespaces first, so that qualifiers written before a name can be told from classes.
        for k, (t, _) in enumerate(tokens[:-1]):
            if t == "namespace" and cxx_functions.is_name_token(tokens[k + 1][0]):
                namespaces.add(tokens[k + 1][0])
    found = []
    for path, tokens in parsed:
        relative = os.path.relpath(path, root)
        is_program = relative.split(os.sep)[0] in MAIN_DIRS
        for fn in cxx_functions.scan(tokens, relative, namespaces):
            found.append((fn, MAIN_LIMIT if is_program and fn.name == "main" else LIMIT))
    return found


def python_limits(root):
    """(function, limit) of every Python function outside tests."""
    found = []
    for path in walk(root, ("",), lambda name: name.endswith(".py")):
        with open(path, encoding="utf-8", errors="replace") as f:
            source = f.read()
        for fn in python_functions(source, os.path.relpath(path, root)):
            found.append((fn, MAIN_LIMIT if fn.name == "main" else LIMIT))
    return found


def read_allowlist(path):
    """{(file, function): line number} and the malformed lines' messages."""
    return allowlist.read_allowlist(path, 2, "a file, a function and a reason")


PYTHON_SELF_TEST_SOURCE = '''
def short():
    return 1


class Report:
    @staticmethod
    def render(x):
        def inner():
            return x
        return inner()


if __name__ == "__main__":
    def main():
        pass
'''

PYTHON_SELF_TEST_EXPECTED = [("short", 2, 1), ("Report.render", 8, 3), ("main", 15, 1)]


def self_test():
    """The C++ scanner and the Python one on sources whose functions' names, lines and sizes are known."""
    found = cxx_functions.self_test()
    if found is not None:
        print(f"self-test: found {found}, expected {cxx_functions.SELF_TEST_EXPECTED}", file=sys.stderr)
        return 1
    found = [(fn.name, fn.line, fn.lines) for fn in python_functions(PYTHON_SELF_TEST_SOURCE, "t.py")]
    if found != PYTHON_SELF_TEST_EXPECTED:
        print(f"self-test: found {found}, expected {PYTHON_SELF_TEST_EXPECTED}", file=sys.stderr)
        return 1
    return 0


def check(over, allowlist):
    """The exit code of the functions over their limit against the allowlist, printing each."""
    entries, problems = read_allowlist(allowlist)
    allowed = set()
    for fn, limit in over:
        key = (fn.path, fn.name)
        if key in entries:
            allowed.add(key)
            print(f"{fn.path}:{fn.line}: {fn.name} has {fn.lines} lines (limit {limit}; allowlisted)")
        else:
            problems.append(f"{fn.path}:{fn.line}: {fn.name} has {fn.lines} lines (limit {limit}); split it "
                            "into named stages")
    for key, number in sorted(entries.items(), key=lambda x: x[1]):
        if key not in allowed:
            problems.append(f"{allowlist}:{number}: {key[0]} {key[1]} is no longer over its limit (or no "
                            "longer exists): remove the entry")
    for p in problems:
        print(p, file=sys.stderr)
    return 1 if problems else 0


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--root", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."),
                        help="the source tree (default: this script's)")
    parser.add_argument("--allowlist", help="functions still allowed over their limit")
    parser.add_argument("--all", action="store_true", help="list every function found, with its lines")
    args = parser.parse_args()
    if self_test() != 0:
        return 2
    root = os.path.abspath(args.root)
    found = cxx_limits(root) + python_limits(root)
    if args.all:
        for fn, limit in sorted(found, key=lambda x: -x[0].lines):
            print(f"{fn.path}:{fn.line}: {fn.name} {fn.lines} lines (limit {limit})")
        return 0
    over = [(fn, limit) for fn, limit in found if fn.lines > limit]
    over.sort(key=lambda x: (x[0].path, x[0].line))
    if args.allowlist:
        return check(over, args.allowlist)
    for fn, limit in over:
        print(f"{fn.path}:{fn.line}: {fn.name} has {fn.lines} lines (limit {limit})")
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
