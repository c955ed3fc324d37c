#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""The allowlists of the guardrail checks (check_function_size, check_layers, check_repeated_blocks).

One entry per line: the entry's key fields, then its reason (free text); '#' starts a comment.
"""


def read_allowlist(path, keys, needs, valid=None):
    """({key fields tuple: line number}, the malformed lines' messages).

    keys: how many leading fields make the key; a line needs them and a reason. needs: what the
    message says a line needs. valid: an optional test of the key fields (a malformed line otherwise).
    """
    entries, problems = {}, []
    with open(path, encoding="utf-8") as f:
        for number, raw in enumerate(f, 1):
            line = raw.split("#", 1)[0].strip()
            if not line:
                continue
            fields = line.split(None, keys)
            if len(fields) <= keys or (valid is not None and not valid(fields[:keys])):
                problems.append(f"{path}:{number}: an entry needs {needs}")
                continue
            entries[tuple(fields[:keys])] = number
    return entries, problems
