#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
#
# The layout of every C++ file is the one .clang-format gives (Debian 12's clang-format 14).
#
#   bash scripts/check_format.sh [ROOT]          exit 1 and list the files clang-format would change
#   bash scripts/check_format.sh --fix [ROOT]    rewrite them in place
#
# The files: *.h, *.hpp, *.cpp under include/, src/, samples/, tests/, fuzz/ and bench/ (build
# trees and the tests' fixtures, whose line numbers and layout tests name, excluded).
# Environment: CLANG_FORMAT (default clang-format-14, then clang-format).
set -euo pipefail

fix=0
if [[ "${1:-}" == "--fix" ]]; then
  fix=1
  shift
fi
root="$(cd "${1:-$(dirname "${BASH_SOURCE[0]}")/..}" && pwd)"

tool="${CLANG_FORMAT:-}"
if [[ -z "$tool" ]]; then
  for candidate in clang-format-14 clang-format; do
    if command -v "$candidate" >/dev/null 2>&1; then
      tool="$candidate"
      break
    fi
  done
fi
if [[ -z "$tool" ]] || ! command -v "$tool" >/dev/null 2>&1; then
  echo "check_format: clang-format not found (bash scripts/install_deps.sh installs clang-format)" >&2
  exit 2
fi
if [[ ! -f "$root/.clang-format" ]]; then
  echo "check_format: $root has no .clang-format" >&2
  exit 2
fi

dirs=()
for d in include src samples tests fuzz bench python; do
  [[ -d "$root/$d" ]] && dirs+=("$d")
done
mapfile -d '' files < <(cd "$root" && find "${dirs[@]}" \
  \( -path '*/build*' -o -path 'tests/*_fixture' \) -prune -o \
  -type f \( -name '*.h' -o -name '*.hpp' -o -name '*.cpp' \) -print0 | sort -z)
if [[ ${#dirs[@]} -eq 0 || ${#files[@]} -eq 0 ]]; then
  echo "check_format: no C++ file under $root" >&2
  exit 2
fi

cd "$root"
if [[ $fix -eq 1 ]]; then
  "$tool" -i --style=file "${files[@]}"
  echo "check_format: formatted ${#files[@]} files with $("$tool" --version | head -n 1)"
  exit 0
fi

unformatted=()
for f in "${files[@]}"; do
  if ! "$tool" --style=file "$f" | cmp -s - "$f"; then
    unformatted+=("$f")
  fi
done
if [[ ${#unformatted[@]} -ne 0 ]]; then
  printf '%s\n' "${unformatted[@]}"
  echo "check_format: ${#unformatted[@]} of ${#files[@]} files differ from .clang-format's layout;" \
    "run: bash scripts/check_format.sh --fix" >&2
  exit 1
fi
echo "check_format: ${#files[@]} files, all in .clang-format's layout"
