#!/usr/bin/env bash
# How the cost grows (issue 17, point 4): generate against objects, resolution and rgb_samples;
# MVEE against vertex count; score against detections; estimate against views and objects.
# Not in ctest. Prints one row per point: wall s, user s, sys s (/usr/bin/time), peak RSS MiB,
# and wall and CPU (user + sys) per unit of work.
#
#   perf/scaling.sh [--occbench BIN] [--work DIR] [--threads T] [SECTION...]
#   SECTIONS: objects resolution samples mvee score views estobjects mveebench estbench
#   (default: all). mveebench and estbench run perf/mvee_scaling_benchmark and
#   tests/estimator/estimator_scaling_benchmark from the build folder (--bench-dir, default build/perf;
#   the estimator one is looked for in ../tests/estimator beside it;
#   `cmake --build build --target mvee_scaling_benchmark estimator_scaling_benchmark`): the MVEE
#   and the estimators alone, without a mesh or a dataset to read.
#   Environment: OBJECTS, RESOLUTIONS, SAMPLES, VERTICES, DETECTIONS, VIEWS, ESTOBJECTS
#   override the points (space-separated lists).
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
bin="${here}/../build/apps/occbench/occbench"
work="/tmp/occbench-scaling"
threads=2
bench_dir="${here}/../build/perf"
sections=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --occbench) bin="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --bench-dir) bench_dir="$2"; shift 2 ;;
    -h|--help) sed -n '2,14p' "$0"; exit 0 ;;
    *) sections+=("$1"); shift ;;
  esac
done
[[ ${#sections[@]} -gt 0 ]] ||
  sections=(objects resolution samples mvee score views estobjects mveebench estbench)
[[ -x "$bin" ]] || { echo "scaling.sh: no occbench binary at $bin (--occbench BIN)" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "scaling.sh: needs GNU time (/usr/bin/time; apt-get install time)" >&2; exit 2; }
inputs="python3 ${here}/scaling_inputs.py"
mkdir -p "$work"

# run LABEL WORK_UNITS CMD...: prints LABEL, wall, user, sys, peak RSS MiB, wall / unit in ms
run() {
  local label="$1" units="$2"; shift 2
  local t
  if ! /usr/bin/time -f '%e %U %S %M' "$@" >/dev/null 2>"$work/err.txt"; then
    echo "scaling.sh: $label failed:" >&2; cat "$work/err.txt" >&2; exit 1
  fi
  t="$(tail -n 1 "$work/err.txt")"
  read -r wall user sys rss <<<"$t"
  awk -v l="$label" -v w="$wall" -v u="$user" -v s="$sys" -v m="$rss" -v n="$units" \
    'BEGIN { printf "| %s | %.2f | %.2f | %.2f | %.0f | %.3f | %.3f |\n", l, w, u, s, m / 1024, 1000 * w / n, 1000 * (u + s) / n }'
}

header() {
  echo
  echo "### $1"
  echo
  echo "| $2 | wall s | user s | sys s | peak MiB | wall ms / $3 | CPU ms / $3 |"
  echo "|---|---|---|---|---|---|---|"
}

gen() {  # gen KIND VALUE LABEL: generate a config's dataset, 10 views
  local cfg="$work/gen_$1_$2.json" out="$work/gen_$1_$2"
  $inputs config "$1" "$2" "$cfg"
  run "$3" 10 nice -n 5 "$bin" generate --config "$cfg" --out "$out" --threads "$threads" --force
  rm -rf "$out"
}

for s in "${sections[@]}"; do
  case "$s" in
    objects)
      header "generate: objects per scene (cups, 10 views, 640x480, rgb_samples 2)" objects frame
      for n in ${OBJECTS:-5 20 50 100}; do gen objects "$n" "$n"; done ;;
    resolution)
      header "generate: resolution (16 cups, 10 views, rgb_samples 2)" resolution frame
      for r in ${RESOLUTIONS:-640x480 1280x960 1920x1080}; do gen resolution "$r" "$r"; done ;;
    samples)
      header "generate: rgb_samples (16 cups, 10 views, 640x480)" rgb_samples frame
      for n in ${SAMPLES:-1 2 4 8}; do gen samples "$n" "$n"; done ;;
    mvee)
      for kind in sphere cloud; do
        header "mvee: vertices ($kind on the ellipsoid 50 x 30 x 20 mm)" vertices "1k vertices"
        for n in ${VERTICES:-1000 10000 100000 1000000}; do
          ply="$work/${kind}_$n.ply"
          [[ -f "$ply" ]] || $inputs "$kind" "$n" "$ply" >/dev/null
          run "$n" "$(awk -v n="$n" 'BEGIN { print n / 1000 }')" nice -n 5 "$bin" mvee "$ply"
        done
      done ;;
    score)
      data="$work/duck"
      [[ -f "$data/dataset.json" ]] || nice -n 5 "$bin" generate --preset duck --out "$data" \
        --threads "$threads" >/dev/null
      [[ -f "$work/duck_oracle.json" ]] || nice -n 5 "$bin" detect --data "$data" \
        --method oracle-noise --out "$work/duck_oracle.json" >/dev/null
      header "score: detections (duck preset, 100 images, 649 visible GTs)" detections \
        "1k detections"
      for n in ${DETECTIONS:-1000 10000 100000 1000000}; do
        det="$work/det_$n.json"
        [[ -f "$det" ]] || $inputs detections "$work/duck_oracle.json" "$n" "$det"
        run "$n" "$(awk -v n="$n" 'BEGIN { print n / 1000 }')" nice -n 5 "$bin" score \
          --data "$data" --detections "$det" --out "$work/score_$n.json"
      done ;;
    views)
      for k in ${VIEWS:-10 100 1000}; do
        data="$work/est_views_$k"
        if [[ ! -f "$data/dataset.json" ]]; then
          $inputs config views "$k" "$data.json"
          nice -n 5 "$bin" generate --config "$data.json" --out "$data" --threads "$threads" \
            >/dev/null
          nice -n 5 "$bin" detect --data "$data" --method oracle-noise --out "$data.det.json" \
            >/dev/null
        fi
      done
      for m in e-var evar-kl; do
        header "estimate --method $m: views (one scene, 16 cups, 160x120, a dataset per count)" \
          views "object-view"
        for k in ${VIEWS:-10 100 1000}; do
          data="$work/est_views_$k"
          run "$k" "$((16 * k))" nice -n 5 "$bin" estimate --data "$data" --detections \
            "$data.det.json" --method "$m" --threads "$threads" --out "$work/est_views_${m}_$k.json"
        done
      done
      # The same dataset of the most views, --views K of it: what reading costs apart.
      nv="$(echo ${VIEWS:-10 100 1000} | awk '{ print $NF }')"
      data="$work/est_views_$nv"
      header "estimate --method e-var --views K of the $nv-view dataset" views "object-view"
      for k in ${VIEWS:-10 100 1000}; do
        run "$k" "$((16 * k))" nice -n 5 "$bin" estimate --data "$data" --detections \
          "$data.det.json" --method e-var --views "$k" --threads "$threads" \
          --out "$work/est_views_k_$k.json"
      done ;;
    estobjects)
      for m in e-var evar-kl; do
        header "estimate --method $m: objects (10 cups per scene, 20 views, 160x120)" objects \
          "object"
        for n in ${ESTOBJECTS:-10 100 1000}; do
          data="$work/est_objects_$n"
          if [[ ! -f "$data/dataset.json" ]]; then
            $inputs config estobjects "$n" "$data.json"
            nice -n 5 "$bin" generate --config "$data.json" --out "$data" --threads "$threads" \
              >/dev/null
            nice -n 5 "$bin" detect --data "$data" --method oracle-noise --out "$data.det.json" \
              >/dev/null
          fi
          run "$n" "$n" nice -n 5 "$bin" estimate --data "$data" --detections "$data.det.json" \
            --method "$m" --threads "$threads" --out "$work/est_objects_${m}_$n.json"
        done
      done ;;
    mveebench)
      echo; echo "### mvee_scaling_benchmark (ComputeMvee and ConvexHullVertices alone)"; echo
      nice -n 5 "$bench_dir/mvee_scaling_benchmark" --repeats 3 ${VERTICES:-} ;;
    estbench)
      echo; echo "### estimator_scaling_benchmark (Estimate and EstimateAll alone)"; echo
      nice -n 5 "$bench_dir/../tests/estimator/estimator_scaling_benchmark" --repeats 7 ;;
    *) echo "scaling.sh: unknown section $s" >&2; exit 2 ;;
  esac
done
