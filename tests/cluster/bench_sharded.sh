#!/bin/bash
# Sharded generation benchmark (BENCHMARKS.md, "Sharded generation"): the
# cups preset's settings with 8 scenes of 15 views, in one process and as
# 1, 2 and 4 shards through the local one-node Slurm cluster, then the
# overheads (a shard with no scenes, tiny through the launcher, merge).
#
#   tests/cluster/bench_sharded.sh OCCBENCH WORK_DIR     (as root)
#   SHARDS="2 4" EXTRA="--threads 1" tests/cluster/bench_sharded.sh ...
set -u
[ $# -eq 2 ] || { echo "usage: $0 OCCBENCH WORK_DIR" >&2; exit 2; }
B=$(realpath "$1")
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$2" && cd "$2" || exit 1
# The cups preset with 8 scenes of 15 views (instead of 2 of 60).
cat >cups8.json <<'JSON'
{"preset": "cups", "name": "cups-8x15", "scenes": 8, "camera": {"views": 15}}
JSON
S=$PWD/state
rm -rf "$S" out-*
"$here/slurm_cluster.sh" start "$S" >/dev/null || exit 1
trap '"$here/slurm_cluster.sh" stop "$S"' EXIT
export SLURM_CONF=$S/slurm.conf
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
t() {
  local s e
  s=$(date +%s.%N)
  "$@"
  e=$(date +%s.%N)
  echo "wall $(echo "$e - $s" | bc) s: $*"
}
t "$B" generate --config cups8.json --threads 2 --out out-one
for n in ${SHARDS:-1 2 4}; do
  echo "== $n shards (load $(cut -d' ' -f1 /proc/loadavg))"
  t "$B" generate --config cups8.json --launcher slurm --shards "$n" --poll 0.2 --out "out-$n" ${EXTRA:-}
  cmp out-one/MANIFEST.sha256 "out-$n/MANIFEST.sha256" && echo "manifest identical"
  grep -h "^wrote" "out-$n.shards"/slurm/logs/*.log
done
echo "== fixed cost of a shard with no scenes"
t "$B" generate --config cups8.json --shard 9/10 --threads 2 --out out-empty
echo "== tiny: one process vs 4 shards"
t "$B" generate --preset tiny --out out-tiny1
t "$B" generate --preset tiny --launcher slurm --shards 4 --poll 0.2 --out out-tiny4
echo "== merge again by hand (4 shards)"
[ -d out-4.shards ] && t "$B" merge --out out-merge out-4.shards
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
