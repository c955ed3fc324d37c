#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Find blocks of 10 or more lines written twice (in one file or in two).

The files: C++ (*.cpp, *.h, *.hpp), Python (*.py), shell (*.sh) and CMake (CMakeLists.txt, *.cmake,
*.cmake.in) of the tree, but those under a tests/ directory (the project's tests/, python/tests/),
build trees (build*/), hidden directories (.git, ...), data/, out/ and the fuzzers' inputs
(fuzz/corpus, fuzz/container_corpus, fuzz/crashes).

Lines are compared with their leading and trailing whitespace stripped. A line does not count
towards a block (it is skipped, on both sides) when it is blank, holds no letter or digit (`}`,
`});`, `{`, a bare comment marker `//`, `#`, `*`, a docstring's quotes), is a block keyword alone
(`else`, `fi`, `done`, `endif()`, ...), names the licence (SPDX-License-Identifier), or is an
#include or a Python import: so a block is 10 lines of real content. Every window of 10 such lines
is hashed; two equal windows start a match, which is grown to its longest run and reported once,
with both places (first and last line of each copy).

    scripts/check_repeated_blocks.py [--root DIR]                    # list every repeated block
    scripts/check_repeated_blocks.py [--root DIR] --allowlist FILE   # exit 1 unless the list matches
    scripts/check_repeated_blocks.py --self-test

The allowlist holds one repeat a line, `fileA fileB key reason` (files relative to the root, in the
order the report names them, key the 12 hex digits the report prints: a hash of the block's
lines), '#' starts a comment. With it, the check fails on a repeat the list does not hold and on an
entry that matches no repeat any more (so the list only shrinks). Exit 0: no repeat (or only
allowlisted ones), 1: repeats or stale entries, 2: the self-test failed.
"""

import argparse
import hashlib
import os
import re
import shutil
import sys
import tempfile

import allowlist

WINDOW = 10
SUFFIXES = (".cpp", ".h", ".hpp", ".py", ".sh", ".cmake", ".cmake.in")
NAMES = ("CMakeLists.txt",)
SKIPPED_DIRS = {"tests", "data", "out", "__pycache__"}
SKIPPED_PATHS = {"fuzz/corpus", "fuzz/container_corpus", "fuzz/crashes"}
BLOCK_WORDS = {"else", "try", "do", "then", "fi", "done", "esac", "else:", "try:", "finally:", "endif()", "else()",
               "endforeach()", "endfunction()", "endmacro()", "endwhile()", "public:", "private:", "protected:"}
IMPORT = re.compile(r"^(#\s*include\b|import\s+\w|from\s+[\w.]+\s+import\b)")
ALNUM = re.compile(r"[A-Za-z0-9]")


def counts(text):
    """True when a stripped line counts towards a block."""
    if not ALNUM.search(text) or text in BLOCK_WORDS:
        return False
    return "SPDX-License-Identifier" not in text and not IMPORT.match(text)


def source_files(root):
    """The checked files under root, relative to it, sorted."""
    found = []
    for directory, subdirs, files in os.walk(root):
        relative = os.path.relpath(directory, root)
        relative = "" if relative == "." else relative + "/"
        subdirs[:] = sorted(d for d in subdirs if not (d.startswith(".") or d.startswith("build")
                                                         or d in SKIPPED_DIRS or relative + d in SKIPPED_PATHS))
        for name in sorted(files):
            if name in NAMES or name.endswith(SUFFIXES):
                found.append(relative + name)
    return found


def read_lines(root, relative):
    """(line number, stripped text) of every line of a file that counts towards a block."""
    with open(os.path.join(root, relative), encoding="utf-8", errors="replace") as f:
        stripped = [(number, raw.strip()) for number, raw in enumerate(f, 1)]
    return [(number, text) for number, text in stripped if counts(text)]


def block_key(texts):
    """The allowlist's key of a block: 12 hex digits of a hash of its lines."""
    return hashlib.sha1("\n".join(texts).encode("utf-8")).hexdigest()[:12]


class Repeat:
    """A block of `length` counted lines in file a from index i and in file b from index j."""

    def __init__(self, a, i, b, j, length, lines):
        self.a, self.i, self.b, self.j, self.length = a, i, b, j, length
        self.key = block_key([t for _, t in lines[a][i:i + length]])
        self.a_lines = (lines[a][i][0], lines[a][i + length - 1][0])
        self.b_lines = (lines[b][j][0], lines[b][j + length - 1][0])

    def describe(self):
        return (f"{self.a}:{self.a_lines[0]}-{self.a_lines[1]} and {self.b}:{self.b_lines[0]}-{self.b_lines[1]}: "
                f"{self.length} lines repeated (key {self.key})")


def windows(lines):
    """hash of WINDOW lines -> [(file, index)] for every window of every file."""
    table = {}
    for path, entries in lines.items():
        texts = [t for _, t in entries]
        for i in range(len(texts) - WINDOW + 1):
            table.setdefault(hash(tuple(texts[i:i + WINDOW])), []).append((path, i))
    return table


def same(lines, a, i, b, j):
    """True when line i of a and line j of b exist and are equal."""
    return 0 <= i < len(lines[a]) and 0 <= j < len(lines[b]) and lines[a][i][1] == lines[b][j][1]


def find_repeats(lines):
    """Every maximal repeated run of at least WINDOW counted lines, each once (a before b)."""
    repeats = []
    for places in windows(lines).values():
        if len(places) < 2:
            continue
        places.sort()
        for x in range(len(places)):
            for y in range(x + 1, len(places)):
                (a, i), (b, j) = places[x], places[y]
                if same(lines, a, i - 1, b, j - 1):
                    continue  # inside a run that starts earlier
                if not all(same(lines, a, i + k, b, j + k) for k in range(WINDOW)):
                    continue  # a hash collision
                length = WINDOW
                while same(lines, a, i + length, b, j + length) and (a != b or i + length < j):
                    length += 1
                repeats.append(Repeat(a, i, b, j, length, lines))
    repeats.sort(key=lambda r: (r.a, r.a_lines, r.b, r.b_lines))
    return repeats


def scan(root):
    lines = {path: read_lines(root, path) for path in source_files(root)}
    return find_repeats(lines), len(lines)


def read_allowlist(path):
    """{(fileA, fileB, key): line number} and the malformed lines' messages."""
    return allowlist.read_allowlist(path, 3, "fileA fileB key (12 hex digits) and a reason",
                                    lambda f: re.fullmatch(r"[0-9a-f]{12}", f[2]) is not None)


def check(repeats, allowlist, out=sys.stdout, err=sys.stderr):
    """Prints the repeats; the exit code against the allowlist (None: every repeat fails)."""
    entries, problems = read_allowlist(allowlist) if allowlist else ({}, [])
    allowed = set()
    for r in repeats:
        key = (r.a, r.b, r.key)
        if key in entries:
            allowed.add(key)
            print(r.describe() + " (allowlisted)", file=out)
        else:
            problems.append(r.describe() + ": move the block into one shared helper")
    for key, number in sorted(entries.items(), key=lambda x: x[1]):
        if key not in allowed:
            problems.append(f"{allowlist}:{number}: {' '.join(key)} no longer repeats: remove the entry")
    for p in problems:
        print(p, file=err)
    return 1 if problems else 0


SELF_TEST_BLOCK = ["int total = 0;"] + [f"total += step ({k});" for k in range(1, 11)] + ["return total;"]


def write_fixture(root, files):
    for relative, text in files.items():
        os.makedirs(os.path.dirname(os.path.join(root, relative)), exist_ok=True)
        with open(os.path.join(root, relative), "w", encoding="utf-8") as f:
            f.write(text)


def self_test():
    """A block found twice is one repeat (not within tests/ or build/), an allowlist entry hides
    it, an entry for a block no longer repeated fails, and a tree without a repeat passes."""
    body = "\n".join(["// SPDX-License-Identifier: BSD-3-Clause", "#include <x>", "{"] +
                     SELF_TEST_BLOCK + ["}", ""])
    short = "\n".join(SELF_TEST_BLOCK[:WINDOW - 1]) + "\n"
    tmp = tempfile.mkdtemp(prefix="repeated_blocks_")
    quiet = open(os.devnull, "w")
    try:
        write_fixture(tmp, {"src/a.cpp": "int f ()\n" + body, "bench/b.h": "\n\nint g ()\n" + body,
                            "tests/t.cpp": body, "build/x.cpp": body, "src/c.py": short, "src/d.sh": short})
        repeats, files = scan(tmp)
        found = [(r.a, r.a_lines, r.b, r.b_lines, r.length) for r in repeats]
        expected = [("bench/b.h", (7, 18), "src/a.cpp", (5, 16), 12)]
        assert files == 4 and found == expected, (files, found)
        allowlist = os.path.join(tmp, "allow.txt")
        write_fixture(tmp, {"allow.txt": f"bench/b.h src/a.cpp {repeats[0].key} a reason\n"})
        assert check(repeats, allowlist, quiet, quiet) == 0
        assert check(repeats, None, quiet, quiet) == 1
        os.remove(os.path.join(tmp, "bench/b.h"))
        repeats, _ = scan(tmp)
        assert repeats == [] and check(repeats, None, quiet, quiet) == 0
        assert check(repeats, allowlist, quiet, quiet) == 1  # a stale entry
    except AssertionError as e:
        print(f"check_repeated_blocks: self-test failed: {e}", file=sys.stderr)
        return 2
    finally:
        quiet.close()
        shutil.rmtree(tmp)
    print("check_repeated_blocks: self-test passed")
    return 0


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--root", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."),
                        help="the source tree (default: this script's)")
    parser.add_argument("--allowlist", help="repeats still allowed: fileA fileB key reason")
    parser.add_argument("--self-test", action="store_true", help="check the checker on a made-up tree")
    args = parser.parse_args()
    if args.self_test:
        return self_test()
    repeats, files = scan(os.path.abspath(args.root))
    status = check(repeats, args.allowlist)
    print(f"check_repeated_blocks: {files} files, {len(repeats)} repeated block(s) of {WINDOW} or more lines",
          file=sys.stderr if status else sys.stdout)
    return status


if __name__ == "__main__":
    sys.exit(main())
