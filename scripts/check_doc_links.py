#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Check that every relative link of every Markdown file of the repository resolves.

    /usr/bin/python3 scripts/check_doc_links.py [ROOT]      (default: the repository of this script)
    /usr/bin/python3 scripts/check_doc_links.py --self-test

A link [text](target) or ![alt](target) outside code spans and fenced blocks is checked when its
target is relative (no scheme such as https: or mailto:): the file or directory must exist, and an
anchor (#part, in the same file or in another Markdown file) must name one of its headings, with
the heading-to-anchor rule of GitHub (lower case, punctuation dropped, spaces to hyphens, -1, -2
for repeats). Prints one line per broken link and exits 1 when there is one; standard library only.
"""
import os
import re
import sys
import urllib.parse

SKIP_DIRS = {".git", "out", "node_modules"}
LINK = re.compile(r"!?\[(?:[^\[\]]|\[[^\]]*\])*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
FENCE = re.compile(r"^\s*(```|~~~)")
HEADING = re.compile(r"^#{1,6}\s+(.*?)\s*#*\s*$")


def markdown_files(root):
    for directory, subdirs, files in os.walk(root):
        subdirs[:] = sorted(d for d in subdirs
                            if d not in SKIP_DIRS and not d.startswith(".") and not d.startswith("build")
                            and not os.path.exists(os.path.join(directory, d, "CMakeCache.txt")))
        for name in sorted(files):
            if name.endswith(".md"):
                yield os.path.join(directory, name)


def prose_lines(text, blank_code=True):
    """(line number, line) outside fenced code blocks, inline code spans blanked unless not blank_code."""
    in_fence = False
    for number, line in enumerate(text.split("\n"), 1):
        if FENCE.match(line):
            in_fence = not in_fence
            continue
        if not in_fence:
            yield number, re.sub(r"`[^`]*`", lambda m: " " * len(m.group(0)), line) if blank_code else line


def slug(heading):
    text = re.sub(r"<[^>]+>", "", heading).replace("`", "").strip().lower()
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", text)
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors_of(path, cache):
    if path not in cache:
        seen = {}
        names = set()
        with open(path, encoding="utf-8") as f:
            for _, line in prose_lines(f.read(), blank_code=False):
                m = HEADING.match(line)
                if not m:
                    continue
                base = slug(m.group(1))
                count = seen.get(base, 0)
                seen[base] = count + 1
                names.add(base if count == 0 else "%s-%d" % (base, count))
        cache[path] = names
    return cache[path]


def broken_links(root):
    cache = {}
    problems = []
    for md in markdown_files(root):
        with open(md, encoding="utf-8") as f:
            text = f.read()
        for number, line in prose_lines(text):
            for m in LINK.finditer(line):
                target = m.group(1)
                if re.match(r"^[a-zA-Z][a-zA-Z0-9+.-]*:", target):
                    continue  # https:, mailto:, ...
                path_part, _, anchor = target.partition("#")
                path_part = urllib.parse.unquote(path_part)
                if path_part:
                    resolved = os.path.normpath(os.path.join(os.path.dirname(md), path_part))
                else:
                    resolved = md
                where = "%s:%d: %s" % (os.path.relpath(md, root), number, target)
                if not os.path.exists(resolved):
                    problems.append(where + " (no such file)")
                elif anchor and resolved.endswith(".md") and os.path.isfile(resolved):
                    if urllib.parse.unquote(anchor).lower() not in anchors_of(resolved, cache):
                        problems.append(where + " (no such heading)")
    return problems


def self_test():
    import tempfile
    with tempfile.TemporaryDirectory() as root:
        os.makedirs(os.path.join(root, "docs"))
        with open(os.path.join(root, "docs", "A.md"), "w") as f:
            f.write("# Title\n\n## 2. The `codec` (Sec. 5)\n\n## Notes\n\n## Notes\n")
        with open(os.path.join(root, "README.md"), "w") as f:
            f.write("# Title\n\n[a](docs/A.md) [b](docs/A.md#2-the-codec-sec-5) [c](docs/A.md#notes-1) "
                    "[web](https://example.org/x) [d](docs/) ![i](docs/A.md)\n"
                    "`[not a link](missing.md)`\n```\n[in a fence](missing.md)\n```\n")
        assert broken_links(root) == [], broken_links(root)
        with open(os.path.join(root, "README.md"), "a") as f:
            f.write("[gone](docs/B.md) [bad anchor](docs/A.md#nowhere) [self](#title)\n")
        found = broken_links(root)
        assert len(found) == 2 and "docs/B.md" in found[0] and "#nowhere" in found[1], found
    print("self-test passed")
    return 0


def main(argv):
    if len(argv) > 1 and argv[1] == "--self-test":
        return self_test()
    root = os.path.abspath(argv[1] if len(argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
    if not os.path.isdir(root):
        print("check_doc_links: %s is not a directory" % root, file=sys.stderr)
        return 1
    problems = broken_links(root)
    for p in problems:
        print("broken link: " + p)
    files = sum(1 for _ in markdown_files(root))
    print("check_doc_links: %d Markdown files, %d broken links" % (files, len(problems)))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
