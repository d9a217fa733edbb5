#!/bin/bash
# Replays the hostile cases of cases.sh (issue 14) against occbench: each
# case is a command, the exit status it must give and, for bad input, the
# strings its message must contain (the file and the field that is wrong).
# Per case the runner checks: no crash (no signal), no hang (a timeout), the
# status, the message (named strings, at most 4 KB: no echoed 50 MB value),
# and nothing left behind: no $OUT after a failed run and no staging folder
# or temporary file (*.tmp-*, *.tmp.*) anywhere in the case's folder.
#
#   tests/hostile/replay.sh OCCBENCH [MODELS_DIR]
#
# Environment: JOBS (parallel cases, default 2), ONLY (an extended regex:
# run the cases whose kind/id matches), KEEP=1 (keep the work folder),
# TIMEOUT (seconds per case, default 60; fault cases 180), SETUP_OCCBENCH
# (the executable that builds the shared inputs, default OCCBENCH).
# Exit 0 when every case passed (a case that cannot run here, such as a
# tmpfs mount without the right to mount, is reported as skipped).
set -u
OCC=$(realpath "${1:?usage: replay.sh OCCBENCH [MODELS_DIR]}")
M=${2:-/usr/share/assimp/models}
HERE=$(cd "$(dirname "$0")" && pwd)
JOBS=${JOBS:-2}
ONLY=${ONLY:-}
TIMEOUT=${TIMEOUT:-60}
W=$(mktemp -d "${TMPDIR:-/tmp}/occ_hostile_XXXXXX")
export OCC M W DATA=$W/tiny HERE S0=test/000000

cleanup_case() {  # unmount and unfreeze what a case mounted or froze
  local t=$1 m
  for m in $(awk -v t="$t/" 'index($2, t) == 1 { print $2 }' /proc/mounts | sort -r); do
    umount -l "$m" 2> /dev/null
  done
  command -v chattr > /dev/null && chattr -R -i "$t" 2> /dev/null
  rm -rf --one-file-system "$t"
}
finish() {
  local t
  for t in "$W"/case/*; do [ -d "$t" ] && cleanup_case "$t"; done
  [ "${KEEP:-0}" = 1 ] && echo "kept $W" || rm -rf --one-file-system "$W"
}
trap finish EXIT

# A copy of the executable, so that a build relinking it during the replay
# (other work in the same tree) cannot mix two versions in one comparison;
# its modules are still found at their build paths.
for i in $(seq 30); do
  cp "$OCC" "$W/occbench" 2> /dev/null && "$W/occbench" --version > /dev/null 2>&1 && break
  sleep 2
done
"$W/occbench" --version > /dev/null 2>&1 || { echo "cannot run a copy of $OCC"; exit 1; }
[ -n "${SETUP_OCCBENCH:-}" ] || SETUP_OCCBENCH=$W/occbench
OCC=$W/occbench
# Cases run with 6 GB of address space (a mesh that would take 16 GB must be
# refused, not tried), except under AddressSanitizer (make test-sanitize),
# whose shadow memory alone reserves terabytes of address space.
MEM_LIMIT="ulimit -v 6000000;"
grep -qa __asan_init "$OCC" && MEM_LIMIT=""
export MEM_LIMIT

# --- the table -----------------------------------------------------------
KINDS=() IDS=() STATUS=() EXPECT=() CMDS=()
hcase() {  # hcase KIND ID STATUS 'EXPECTED|STRINGS' 'COMMAND'
  [ $# -eq 5 ] || { echo "cases.sh: hcase $2: 5 arguments expected, got $#" >&2; exit 2; }
  local i
  for i in "${!IDS[@]}"; do
    [ "${KINDS[$i]}/${IDS[$i]}" = "$1/$2" ] && { echo "cases.sh: $1/$2 twice" >&2; exit 2; }
  done
  KINDS+=("$1") IDS+=("$2") STATUS+=("$3") EXPECT+=("$4") CMDS+=("$5")
}
. "$HERE/cases.sh"
SEL=()
for i in "${!IDS[@]}"; do
  [ -z "$ONLY" ] || [[ "${KINDS[$i]}/${IDS[$i]}" =~ $ONLY ]] && SEL+=("$i")
done
[ ${#SEL[@]} -gt 0 ] || { echo "no case matches ONLY=$ONLY"; exit 2; }
needs() {  # whether a selected case's command mentions $1
  local i
  for i in "${SEL[@]}"; do [[ "${CMDS[$i]}" == *"$1"* ]] && return 0; done
  return 1
}

# --- inputs built once ---------------------------------------------------
t0=$(date +%s.%N)
setup_log=$W/setup.log
(
  . "$HERE/helpers.sh"
  OCC=$(realpath "${SETUP_OCCBENCH:-$OCC}")
  # counted NAME DIR CMD...: CMD, then the number of files it wrote under
  # DIR in $W/files.NAME (the fault cases kill at moments within them).
  counted() {
    local name=$1 dir=$2
    shift 2
    "$@"
    find "$dir" -type f | wc -l > "$W/files.$name"
  }
  # timed NAME CMD...: CMD, its seconds in $W/seconds.NAME (run alone, so
  # that the fault cases' moments fall within such a run).
  timed() {
    local name=$1 a b
    shift
    a=$(date +%s.%N)
    "$@"
    b=$(date +%s.%N)
    awk -v a="$a" -v b="$b" 'BEGIN { printf "%.3f\n", b - a }' > "$W/seconds.$name"
  }
  o() { occ "$@" >> "$setup_log" 2>&1 || { echo "setup: occbench $* failed" >&2; tail -5 "$setup_log" >&2; exit 1; }; }
  # The tiny dataset, a detections, an estimates and a result file of it.
  (
    o generate --preset tiny --threads 1 --out "$W/tiny"
    sha256sum "$W/tiny/MANIFEST.sha256" | cut -c1-64 > "$W/hash"
    o detect --data "$W/tiny" --method bbox --out "$W/dets.json"
    o estimate --data "$W/tiny" --detections "$W/dets.json" --method bbox-plus --out "$W/est.json"
    o score --data "$W/tiny" --detections "$W/dets.json" --out "$W/r2d.json"
    o score --data "$W/tiny" --estimates "$W/est.json" --out "$W/r3d.json"
  ) &
  # Three scenes of tiny: what generate kills interrupt.
  if needs fault_generate || needs fault_merge || needs fault_annotate || needs /shards; then
    (
      printf '{"preset": "tiny", "scenes": 3}' > "$W/gen3.json"
      counted generate "$W/ref3" o generate --config "$W/gen3.json" --threads 1 --out "$W/ref3"
      # Twelve scenes as three shards: what merge kills interrupt (a merge
      # of three scenes is over in 0.1 s).
      printf '{"preset": "tiny", "scenes": 12}' > "$W/gen12.json"
      mkdir -p "$W/shards"
      for s in 0 1 2; do
        o generate --config "$W/gen12.json" --threads 1 --shard "$s/3" --out "$W/shards/shard-$s-of-3"
      done
    ) &
  fi
  fail=0
  for j in $(jobs -p); do wait "$j" || fail=1; done
  [ $fail = 0 ] || exit 1
  # Timed alone: the merge of those shards and a sweep of tiny (one
  # detector, one estimator), uninterrupted.
  if needs fault_merge; then
    timed merge o merge --out "$W/merged" "$W/shards"
  fi
  if needs fault_annotate; then
    timed annotate o annotate --bop "$W/ref3" --out "$W/annotated"
  fi
  if needs fault_sweep || needs sweep.json; then
    printf '%s' '{"format": "occbench-sweep/1", "name": "hostile", "datasets": [{"name": "t", "preset": "tiny", "seed": 1}], "detectors": ["bbox"], "estimators": ["bbox-plus"], "estimate_from": "bbox", "view_ratios": [1]}' > "$W/sweep.json"
    timed sweep o sweep --config "$W/sweep.json" --out "$W/sweep_ref"
    T=$W sweep_view "$W/sweep_ref" "$W/sweep_view"
  fi
) || { echo "setup failed"; cat "$setup_log"; exit 1; }
t1=$(date +%s.%N)

# --- one case --------------------------------------------------------------
run_case() {
  local i=$1 id=${IDS[$1]} want=${STATUS[$1]}
  local T=$W/case/${KINDS[$1]}-$id OUT=$W/case/${KINDS[$1]}-$id/out
  mkdir -p "$T"
  local to=$TIMEOUT
  [ "${KINDS[$i]}" = fault ] && to=180
  local start end s
  start=$(date +%s.%N)
  T=$T OUT=$OUT timeout -k 5 "$to" bash -c \
    '. "$HERE/helpers.sh"; '"$MEM_LIMIT"' cd "$T"; '"${CMDS[$i]}" \
    > "$T/log" 2>&1 < /dev/null
  s=$?
  end=$(date +%s.%N)
  local why=()
  if [ $s -eq 77 ]; then
    printf 'SKIP\t%s\t%s\n' "${KINDS[$i]}/$id" "$(grep -m1 SKIP "$T/log")" > "$W/result/$i"
    cleanup_case "$T"
    return
  fi
  if [ $s -eq 124 ] || [ $s -eq 137 ]; then
    why+=("hang: no exit within ${to} s (status $s)")
  elif [ $s -gt 128 ]; then
    why+=("crash: signal $((s - 128))")
  elif [ "$s" != "$want" ]; then
    why+=("status $s, expected $want")
  fi
  if [ "$want" = 2 ] || [ "$want" = 1 ]; then
    local e
    IFS='|' read -r -a e <<< "${EXPECT[$i]}"
    for x in "${e[@]}"; do
      [ -z "$x" ] && continue
      x=$(T=$T OUT=$OUT eval "printf '%s' \"$x\"")
      grep -qF -- "$x" "$T/log" || why+=("message lacks '$x'")
    done
    local size
    size=$(stat -c %s "$T/log")
    [ "$size" -le 4096 ] || why+=("message of $size bytes")
  fi
  if [ "$s" != 0 ] && [ -e "$OUT" ]; then why+=("output left under $OUT after status $s"); fi
  local left
  left=$(find "$T" -xdev \( -name '*.tmp-*' -o -name '*.tmp.[0-9]*' \) -not -path "$T/log" 2> /dev/null | head -3)
  [ -z "$left" ] || why+=("left behind: $(echo $left)")
  local secs
  secs=$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.1f", b - a }')
  if [ ${#why[@]} -eq 0 ]; then
    printf 'PASS\t%s\t%s s\t%s\n' "${KINDS[$i]}/$id" "$secs" \
      "$([ "${KINDS[$i]}" = fault ] && tr '\n' ' ' < "$T/log" | cut -c1-200)" > "$W/result/$i"
  else
    {
      printf 'FAIL\t%s\t%s s\t' "${KINDS[$i]}/$id" "$secs"
      (IFS=';'; printf '%s\n' "${why[*]}")
      printf '  command: %s\n' "${CMDS[$i]:0:300}"
      sed 's/^/  | /' "$T/log" | head -c 1500
      echo
    } > "$W/result/$i"
  fi
  cleanup_case "$T"
}

mkdir -p "$W/result" "$W/case"
for i in "${SEL[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$JOBS" ]; do wait -n; done
  run_case "$i" &
done
wait
t2=$(date +%s.%N)

# --- report ------------------------------------------------------------------
pass=0 failed=0 skip=0
for i in "${SEL[@]}"; do
  r=$W/result/$i
  if [ ! -f "$r" ]; then
    echo "FAIL	${KINDS[$i]}/${IDS[$i]}	no result"
    failed=$((failed + 1))
    continue
  fi
  case $(cut -f1 "$r" | head -1) in
    PASS)
      pass=$((pass + 1))
      [ "${VERBOSE:-0}" = 1 ] || [ "${KINDS[$i]}" = fault ] && cat "$r"
      ;;
    SKIP) skip=$((skip + 1)); cat "$r" ;;
    *) failed=$((failed + 1)); cat "$r" ;;
  esac
done
echo "cases by kind:"
for i in "${SEL[@]}"; do echo "${KINDS[$i]}"; done | sort | uniq -c
awk -v a="$t0" -v b="$t1" -v c="$t2" -v n=${#SEL[@]} -v p=$pass -v f=$failed -v s=$skip \
  'BEGIN { printf "%d cases: %d passed, %d failed, %d skipped; setup %.1f s, cases %.1f s\n", n, p, f, s, b - a, c - b }'
[ $failed -eq 0 ]
