#!/usr/bin/env bash
# occbench's annotated frame against one Blender Cycles render of the same view (issue 17,
# point 5). Not in ctest.
#
#   perf/blender_compare.sh [--occbench BIN] [--data DIR | --preset NAME] [--views N]
#       [--threads T] [--rounds R] [--work DIR] [--no-persistent-data]
#
# 1. The dataset: --data DIR (written by `occbench generate`), else `occbench generate --preset
#    NAME` (default duck) into WORK/data.
# 2. occbench: `occbench generate` of the same config (DIR/dataset.json's "config"), R rounds;
#    the per-frame time is the round's wall (and user + sys) over the images it writes (every
#    annotated frame: RGB, depth, amodal and visible masks of every instance, JSON, COCO,
#    manifest). The rounds' MANIFEST.sha256 is compared with DIR's (same bytes expected when DIR
#    was written by the same binary). The figure includes the process start and the planning
#    spread over the frames: use a dataset of many frames (duck: 100; tiny's 8 frames are mostly
#    start-up).
# 3. Blender: perf/blender_render.py renders the first N views (default 20) of scene 0 with
#    Cycles, 1 sample, no bounces, with the object-index pass, without and with file output, in
#    R rounds interleaved with occbench's; the per-frame figure is the median over views and
#    rounds. View 0's object-index pass is compared with occbench's mask_visib/ (IoU per GT).
# --no-persistent-data: Cycles rebuilds its scene (BVH, kernels' data) for every render, as a
# script that calls render once per frame without Blender's persistent data would; by default it
# keeps it between views (its best case).
# Prints both per-frame times and their ratios. Needs Blender (Debian: apt-get install -y
# --no-install-recommends blender; 3.4.1 on Debian 12) and python3.
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
bin="${here}/../build/apps/occbench/occbench"
data=""
preset="duck"
views=20
threads=2
rounds=3
work="/tmp/occbench-blender-compare"
extra=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --occbench) bin="$2"; shift 2 ;;
    --data) data="$2"; shift 2 ;;
    --preset) preset="$2"; shift 2 ;;
    --views) views="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --rounds) rounds="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --no-persistent-data) extra+=(--no-persistent-data); shift ;;
    -h|--help) sed -n '2,24p' "$0"; exit 0 ;;
    *) echo "blender_compare.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
if ! command -v blender >/dev/null 2>&1; then
  echo "blender_compare.sh: Blender is not installed. On Debian/Ubuntu:" >&2
  echo "  apt-get install -y --no-install-recommends blender" >&2
  exit 2
fi
[[ -x "$bin" ]] || { echo "blender_compare.sh: no occbench binary at $bin (--occbench BIN)" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "blender_compare.sh: needs GNU time (/usr/bin/time)" >&2; exit 2; }
mkdir -p "$work"
if [[ -z "$data" ]]; then
  data="$work/data"
  "$bin" generate --preset "$preset" --out "$data" --threads "$threads" --force >/dev/null
fi
[[ -f "$data/dataset.json" ]] || { echo "blender_compare.sh: $data/dataset.json: missing" >&2; exit 2; }
cfg="$work/config.json"
python3 -c 'import json, sys; json.dump(json.load(open(sys.argv[1]))["config"], open(sys.argv[2], "w"), indent=1)' \
  "$data/dataset.json" "$cfg"

echo "occbench: $("$bin" --version 2>&1 | tail -n 1)"
echo "blender: $(blender --version 2>/dev/null | head -n 1)"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo "dataset: $data; Cycles: $views views of scene 0; rounds: $rounds; threads: $threads; persistent data: $([[ ${#extra[@]} -gt 0 ]] && echo off || echo on)"

occ_wall=() occ_cpu=() bl_logs=()
for ((r = 1; r <= rounds; ++r)); do
  out="$work/occbench_round"
  /usr/bin/time -f '%e %U %S %M' -o "$work/time.txt" \
    "$bin" generate --config "$cfg" --out "$out" --threads "$threads" --force >/dev/null
  read -r wall user sys rss <"$work/time.txt"
  images=$(find "$out" -path '*/rgb/*' -type f | wc -l)
  same="differs from the dataset's"
  cmp -s "$out/MANIFEST.sha256" "$data/MANIFEST.sha256" && same="same as the dataset's"
  occ_wall+=("$(awk -v w="$wall" -v n="$images" 'BEGIN { print w / n }')")
  occ_cpu+=("$(awk -v u="$user" -v s="$sys" -v n="$images" 'BEGIN { print (u + s) / n }')")
  echo "round $r: occbench generate: $images frames in $wall s wall ($user user, $sys sys, peak $((rss / 1024)) MiB; MANIFEST $same)"
  rm -rf "$out"
  log="$work/blender_round_$r.log"
  blender -b --factory-startup -P "$here/blender_render.py" -- --data "$data" --views "$views" \
    --threads "$threads" --out "$work/blender_out" --validate-view 0 ${extra[@]+"${extra[@]}"} >"$log" 2>&1 ||
    { echo "blender_compare.sh: Blender failed, see $log" >&2; tail -n 20 "$log" >&2; exit 1; }
  bl_logs+=("$log")
  echo "round $r: cycles: $(grep '^cycles_median_s' "$log") $(grep '^cycles_with_files_median_s' "$log") $(grep '^cycles_cpu_median_s' "$log") $(grep '^cycles_first_view_s' "$log")"
done

median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
# Cycles' per-frame medians over every view of every round (the first view of each round, which
# loads the kernels and builds the scene, included; it is printed apart above).
views_of() { grep -h "^view " "${bl_logs[@]}" | sed -E "$1"; }
bl_bare=$(views_of 's/^view [0-9]+: cycles ([0-9.]+) s.*/\1/' | median)
bl_bare_cpu=$(views_of 's/.*cycles [0-9.]+ s \(CPU ([0-9.]+) s\).*/\1/' | median)
bl_files=$(views_of 's/.*with file output ([0-9.]+) s.*/\1/' | median)
bl_files_cpu=$(views_of 's/.*with file output [0-9.]+ s \(CPU ([0-9.]+) s\).*/\1/' | median)
ow=$(printf '%s\n' "${occ_wall[@]}" | median)
oc=$(printf '%s\n' "${occ_cpu[@]}" | median)
echo
echo "mask agreement, view 0 (Cycles object-index pass against occbench mask_visib/):"
grep -h "^iou " "${bl_logs[0]}" | sed 's/^/  /'
grep -h "^iou_min_visible" "${bl_logs[0]}" | sed 's/^/  /'
echo
awk -v ow="$ow" -v oc="$oc" -v b="$bl_bare" -v bc="$bl_bare_cpu" -v f="$bl_files" -v fc="$bl_files_cpu" 'BEGIN {
  printf "occbench annotated frame (generate, median of rounds): %.4f s wall, %.4f s CPU\n", ow, oc
  printf "cycles 1 sample, object index, no file output (median): %.4f s wall, %.4f s CPU\n", b, bc
  printf "cycles with file output (RGB PNG + index EXR) (median): %.4f s wall, %.4f s CPU\n", f, fc
  printf "ratio cycles / occbench, no file output: %.1fx wall, %.1fx CPU\n", b / ow, bc / oc
  printf "ratio cycles / occbench, with file output: %.1fx wall, %.1fx CPU\n", f / ow, fc / oc
}'
