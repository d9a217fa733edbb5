#!/bin/bash
# Issue 14's acceptance over assimp's test models: every mesh that
# `occbench mvee` reads generates as the target of the tiny config, or is
# refused (exit 2) with its file named. Long (minutes): not run by ctest.
#
#   tests/generator/all_testmodels.sh [OCCBENCH] [MODELS_DIR] [JOBS]
#
# Per file: mvee, then generate, each at most $TIMEOUT s (default 60) and
# $MEM_KB of address space (default 4 GB). Prints one line per file that is
# not fine (timeout, crash, exit 1, exit 2 not naming the file) and counts.
set -u
OCCBENCH=${1:-$(dirname "$0")/../../build/apps/occbench/occbench}
MODELS=${2:-/usr/share/assimp/models}
JOBS=${3:-2}
TIMEOUT=${TIMEOUT:-60}
MEM_KB=${MEM_KB:-4000000}
OCCBENCH=$(realpath "$OCCBENCH")
WORK=$(mktemp -d "${TMPDIR:-/tmp}/occ_all_testmodels_XXXXXX")
trap 'rm -rf "$WORK"' EXIT
export OCCBENCH TIMEOUT MEM_KB WORK

# occbench ARGS under the time and memory limits; retried while the
# executable is being relinked (126, 127: another build replaced it).
run_occ() {
  local s i
  for i in 1 2 3 4 5; do
    ( ulimit -v "$MEM_KB"; timeout "$TIMEOUT" "$OCCBENCH" "$@" )
    s=$?
    [ $s -ne 126 ] && [ $s -ne 127 ] && return $s
    sleep 5
  done
  return $s
}
export -f run_occ

one() {
  local f=$1 id
  id=$(printf '%s' "$f" | sha1sum | cut -c1-12)
  local d=$WORK/$id
  mkdir -p "$d"
  run_occ mvee "$f" > "$d/mvee.log" 2>&1
  local m=$?
  if [ $m -ne 0 ]; then
    case $m in
      2)
        if grep -qF -- "$f" "$d/mvee.log"; then
          echo "unread	$f	$(grep -m1 -F -- "$f" "$d/mvee.log" | sed "s|.*$f: ||" | cut -c1-200)"
        else
          echo "unread-unnamed	$f	$(head -1 "$d/mvee.log" | cut -c1-200)"
        fi ;;
      124) echo "mvee-timeout	$f" ;;
      *) echo "mvee-exit-$m	$f" ;;
    esac
    rm -rf "$d"; return
  fi
  python3 - "$f" > "$d/config.json" <<'PY'
import json, sys
print(json.dumps({"preset": "tiny", "objects": [
  {"model": sys.argv[1], "size_mm": 110, "count": 1, "role": "target"},
  {"model": ["cup", "fruit", "teapot"], "size_mm": 100, "count": 3, "role": "distractor"}]}))
PY
  run_occ generate --threads 1 --config "$d/config.json" --out "$d/out" \
    > "$d/gen.log" 2>&1
  local g=$?
  if [ $g -ne 0 ] && [ -n "$(ls -A "$d" | grep -E '^out(\.tmp-|$)')" ]; then
    echo "left-behind-exit-$g	$f	$(ls "$d" | tr '\n' ' ')"
  elif [ $g -eq 0 ]; then
    echo "generated	$f"
  elif [ $g -eq 2 ] && grep -qF -- "$f" "$d/gen.log"; then
    echo "refused-named	$f	$(grep -m1 -F -- "$f" "$d/gen.log" | sed "s|.*$f: ||" | cut -c1-200)"
  elif [ $g -eq 2 ]; then
    echo "refused-unnamed	$f	$(tail -1 "$d/gen.log" | cut -c1-300)"
  elif [ $g -eq 124 ]; then
    echo "timeout	$f"
  else
    echo "exit-$g	$f	$(tail -1 "$d/gen.log" | cut -c1-300)"
  fi
  rm -rf "$d"
}
export -f one

find "$MODELS" -type f -print0 | sort -z | xargs -0 -n1 -P "$JOBS" bash -c 'one "$0"' \
  > "$WORK/results.tsv"
sort "$WORK/results.tsv" > "${RESULTS:-$WORK/sorted.tsv}"
echo "files: $(wc -l < "$WORK/results.tsv")"
cut -f1 "$WORK/results.tsv" | sort | uniq -c | sort -rn
echo "--- reasons given (mvee's for unread files, generate's for refused ones):"
grep -E '^(unread|refused-named)	' "$WORK/results.tsv" | cut -f1,3 |
  sed -E 's/[0-9]+/N/g' | sort | uniq -c | sort -rn
echo "--- not fine (should be none):"
grep -Ev '^(unread|generated|refused-named)	' "$WORK/results.tsv" || echo "(none)"
bad=$(grep -cEv '^(unread|generated|refused-named)	' "$WORK/results.tsv")
exit $(( bad > 0 ))
