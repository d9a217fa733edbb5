#!/bin/sh
# Fails, naming them, on the C++ files of the tree that clang-format would
# change (.clang-format at the root; `make format` rewrites them).
# Usage: format_check.sh SOURCE_DIR [CLANG_FORMAT]
set -u
src=$1
cf=${2:-clang-format}
cd "$src" || exit 1
if ! command -v "$cf" > /dev/null 2>&1; then
  echo "format_check: $cf not found (Debian package clang-format)" >&2
  exit 1
fi
files=$(git ls-files '*.cc' '*.h' 2> /dev/null || find . \( -name '*.cc' -o -name '*.h' \) ! -path './build*')
bad=0
for f in $files; do
  [ -f "$f" ] || continue
  if ! "$cf" --style=file --dry-run --Werror "$f" > /dev/null 2>&1; then
    echo "not formatted: $f (clang-format -i $f)"
    bad=$((bad + 1))
  fi
done
if [ "$bad" -gt 0 ]; then
  echo "$bad file(s) not formatted; make format rewrites them" >&2
  exit 1
fi
echo "format_check: every C++ file formatted"
