#!/bin/sh
# tiny_dataset.sh OCCBENCH OUT: the tiny preset's dataset at OUT, as
# OCCBENCH generates it now. The ctest fixture tiny_dataset runs it once per
# ctest run (tests/CMakeLists.txt); TinyDataset() (tiny_dataset.h) runs it
# when a test executable runs outside ctest and finds no OUT.
#
# Other ctest runs in the same build tree may be reading OUT while this
# runs, so OUT is never written in place: the dataset is generated beside it
# and, under a lock, put in its place with one rename only when it differs
# from OUT (the same binary gives the same bytes, so a rerun with an
# unchanged occbench leaves OUT alone).
set -eu
bin=$1
out=$2
mkdir -p "$(dirname "$out")"
work=$(mktemp -d "$out.new.XXXXXX")
trap 'rm -rf "$work"' EXIT
"$bin" generate --preset tiny --threads 2 --out "$work/tiny"
exec 9>"$out.lock"
flock 9
if [ -d "$out" ]; then
  if diff -r -q "$out" "$work/tiny" >/dev/null; then
    exit 0
  fi
  mv -T "$out" "$work/old"
fi
mv -T "$work/tiny" "$out"
