#!/usr/bin/env bash
# Runs libFuzzer targets of a `make fuzz` build (TESTING.md), one at a time.
#
#   fuzz/run.sh BUILD_DIR SECONDS [--cpu] TARGET...
#
# Each target fuzzes for SECONDS of wall-clock time (libFuzzer's
# -max_total_time), or with --cpu until it has used SECONDS of CPU time
# (user + sys, in sessions of at most 300 s: on a loaded machine wall time
# overstates the work done). The seeds in fuzz/corpus/TARGET are read, new
# inputs go to BUILD_DIR/fuzz-corpus/TARGET (never into the tree), a crash to
# BUILD_DIR/fuzz-artifacts/TARGET/. One line per target goes to stdout and to
# BUILD_DIR/fuzz-summary.txt: CPU seconds, executions, corpus files, crashes.
# Exit status 1 when any target found something.
set -uo pipefail
if [ $# -lt 3 ]; then
  echo "usage: $0 BUILD_DIR SECONDS [--cpu] TARGET..." >&2
  exit 2
fi
build=$1 seconds=$2
shift 2
cpu_mode=0
if [ "${1:-}" = --cpu ]; then cpu_mode=1; shift; fi
here=$(cd "$(dirname "$0")" && pwd)
summary=$build/fuzz-summary.txt
status=0
# CPU seconds (user + sys) used so far by this script's finished children
# (`times` in this shell: in a $(...) subshell it would count the subshell's).
cpu_file=$(mktemp)
trap 'rm -f "$cpu_file" "$cpu_file.now"' EXIT
child_cpu() {
  times >"$cpu_file"
  tail -1 "$cpu_file" | awk '{split($1,a,"m"); split($2,b,"m");
    printf "%.1f\n", a[1]*60+a[2]+b[1]*60+b[2]}'
}
# Leaks are findings too (libFuzzer's default); the limits keep a "valid"
# input from growing without bound: 2 GiB of RSS (a malloc larger than that
# is reported at once), 64 KiB inputs, 30 s per input.
# Leaks inside assimp (not ours, fuzz/lsan.supp) are not findings.
export LSAN_OPTIONS="suppressions=$here/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
flags=(-rss_limit_mb=2048 -malloc_limit_mb=2048 -max_len=65536 -timeout=30
       -print_final_stats=1)

for t in "$@"; do
  exe=$build/fuzz/$t
  [ -x "$exe" ] || { echo "$0: no $exe (make fuzz builds it)" >&2; exit 2; }
  corpus=$build/fuzz-corpus/$t artifacts=$build/fuzz-artifacts/$t/
  mkdir -p "$corpus" "$artifacts"
  case $t in
    fuzz_png) dict=(-dict="$here/dict/png.dict") ;;
    fuzz_mesh) dict=(-dict="$here/dict/mesh.dict") ;;
    *) dict=(-dict="$here/dict/json.dict") ;;
  esac
  log=$build/fuzz-$t.log
  : >"$log"
  child_cpu >"$cpu_file.now"
  cpu_before=$(cat "$cpu_file.now") cpu_total=0 execs=0 crashed=0
  while :; do
    left=$seconds
    if [ $cpu_mode = 1 ]; then
      left=$(awk -v s="$seconds" -v c="$cpu_total" 'BEGIN{l=s-c; if (l>300) l=300; printf "%d", (l<1?0:l+0.999)}')
      [ "$left" -le 0 ] && break
    fi
    "$exe" "${flags[@]}" "${dict[@]}" -max_total_time="$left" \
      -artifact_prefix="$artifacts" "$corpus" "$here/corpus/$t" >>"$log" 2>&1
    rc=$?
    child_cpu >"$cpu_file.now"
    cpu_total=$(awk -v a="$(cat "$cpu_file.now")" -v b="$cpu_before" 'BEGIN{printf "%.1f", a-b}')
    n=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | awk '{s+=$2} END{print s+0}')
    execs=$n
    # A finding leaves a crash-, leak-, timeout- or oom- file; a
    # nonzero status without one (an interrupt) is not a finding.
    if ls "$artifacts" | grep -qE "^(crash|leak|timeout|oom)-"; then crashed=1; break; fi
    if [ $rc -ne 0 ]; then echo "$t: stopped with status $rc" >&2; break; fi
    [ $cpu_mode = 1 ] || break
  done
  files=$(find "$corpus" -type f | wc -l)
  line="$t cpu_s=$cpu_total execs=$execs corpus_files=$files crash=$crashed log=$log"
  echo "$line" | tee -a "$summary"
  if [ $crashed = 1 ]; then
    status=1
    echo "$t: finding saved under $artifacts (last lines of $log):" >&2
    tail -30 "$log" >&2
  fi
done
exit $status
