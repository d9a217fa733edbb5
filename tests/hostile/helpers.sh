# Functions the hostile cases (cases.sh) call, sourced into each case's
# shell by replay.sh. Each case runs in its own folder $T; what it writes as
# its output is $OUT ($T/out), which the runner checks is absent after a
# failed run, with no OUT.tmp-* staging folder beside it.
#
#   OCC   the occbench executable      W     inputs built once (read only)
#   DATA  $W/tiny, a tiny dataset      M     assimp's test models
#   T     this case's folder           OUT   $T/out

# occbench ARGS, retried while another build relinks the executable.
occ() {
  local s i
  for i in $(seq 40); do
    "$OCC" "$@"
    s=$?
    [ $s -ne 126 ] && [ $s -ne 127 ] && return $s
    sleep 2
  done
  return $s
}

# JSON nested N levels deep: {"a": {"a": ... 1 ... }}.
nest() {
  yes '{"a": ' | head -n "$1" | tr -d '\n'
  printf 1
  yes '}' | head -n "$1" | tr -d '\n'
}
# The same with lists: [[[ ... ]]].
nestl() {
  yes '[' | head -n "$1" | tr -d '\n'
  yes ']' | head -n "$1" | tr -d '\n'
}

# put FILE TEXT: FILE (made with its folders) holds exactly TEXT.
put() {
  mkdir -p "$(dirname "$1")"
  printf '%s' "$2" > "$1"
}

# --- generator configs -------------------------------------------------
# gen JSON [ARGS]: generate from the config JSON ($T/c.json) into $OUT.
gen() {
  put "$T/c.json" "$1"
  shift
  occ generate --config "$T/c.json" --out "$OUT" --threads 1 "$@"
}
# tgen PATCH [ARGS]: gen of {"preset": "tiny", PATCH...}; PATCH is the
# members without braces.
tgen() {
  local patch=$1
  shift
  gen "{\"preset\": \"tiny\", $patch}" "$@"
}
# mesh_target FILE [ARGS]: FILE as the target of the tiny config.
mesh_target() {
  local m=$1
  shift
  gen "{\"preset\": \"tiny\", \"objects\": [{\"model\": \"$m\", \"size_mm\": 110, \"count\": 1, \"role\": \"target\"}, {\"model\": [\"cup\", \"fruit\", \"teapot\"], \"size_mm\": 100, \"count\": 3, \"role\": \"distractor\"}]}" "$@"
}

# --- sweep configs -----------------------------------------------------
# sw MEMBERS: a sweep of tiny with MEMBERS merged in ($T/s.json).
sw() {
  put "$T/s.json" "{\"format\": \"occbench-sweep/1\", \"name\": \"h\", \"datasets\": [{\"name\": \"t\", \"preset\": \"tiny\"}], \"detectors\": [\"bbox\"], \"estimators\": [\"bbox-plus\"], \"view_ratios\": [1]$1}"
  occ sweep --config "$T/s.json" --out "$OUT"
}
# swraw TEXT: a sweep config of exactly TEXT.
swraw() {
  put "$T/s.json" "$1"
  occ sweep --config "$T/s.json" --out "$OUT"
}

# --- method files ------------------------------------------------------
HASH_FIELD() { printf '"dataset": "%s"' "$(cat "$W/hash")"; }
# det ENTRIES: score a detections file ($T/det.json) of ENTRIES (the list's
# members) on DATA.
det() {
  put "$T/det.json" "{\"format\": \"occbench-detections/1\", \"method\": \"m\", $(HASH_FIELD), \"detections\": [$1]}"
  occ score --data "$DATA" --detections "$T/det.json" --out "$OUT"
}
# detraw TEXT [VERB]: a detections file of exactly TEXT, given to score
# (or to `estimate` with VERB=estimate).
detraw() {
  put "$T/det.json" "$1"
  if [ "${2:-score}" = estimate ]; then
    occ estimate --data "$DATA" --detections "$T/det.json" --method bbox-plus --out "$OUT"
  else
    occ score --data "$DATA" --detections "$T/det.json" --out "$OUT"
  fi
}
# A good detection, with MEMBERS (JSON members) replacing or adding to it.
D() {
  local base='"scene_id": 0, "im_id": 0, "obj_id": 1, "score": 0.9, "bbox": [73, 43, 25, 41], "inst_id": 0'
  printf '{%s%s}' "$base" "${1:+, $1}"
}
# est ENTRIES: score an estimates file ($T/est.json) of ENTRIES.
est() {
  put "$T/est.json" "{\"format\": \"occbench-estimates/1\", \"method\": \"m\", $(HASH_FIELD), \"estimates\": [$1]}"
  occ score --data "$DATA" --estimates "$T/est.json" --out "$OUT"
}
estraw() {
  put "$T/est.json" "$1"
  occ score --data "$DATA" --estimates "$T/est.json" --out "$OUT"
}
# A good estimate with MEMBERS added (a repeated member is refused as a
# duplicate key: use Eo to leave members out).
E() {
  printf '{"scene_id": 0, "inst_id": 0, "obj_id": 1, "center": [0, 0, 0], "axes": [30, 20, 10], "R": [1, 0, 0, 0, 1, 0, 0, 0, 1], "views_used": [0, 1, 2]%s}' "${1:+, $1}"
}
# Eo KEY: the good estimate without member KEY.
Eo() { E | sed -E "s/\"$1\": (\[[^]]*\]|[^,}]*)(, )?//; s/, \}/}/"; }

# --- result files ------------------------------------------------------
# res NAME TEXT: a results folder $T/res with a good result file and
# $T/res/sub/NAME holding TEXT; lb runs the leaderboard over it.
res() {
  mkdir -p "$T/res/sub"
  cp "$W/r2d.json" "$T/res/good.json"
  put "$T/res/sub/$1" "$2"
}
lb() { occ leaderboard --results "${1:-$T/res}" --out "$OUT"; }
# R PARAMS BREAKDOWNS: a result file as score writes it, with these members.
R() {
  printf '{"breakdowns": %s, "command": "occbench score", "dataset": "%064d", "extra": {}, "format": "occbench-result/1", "method": "m", "metrics": {"AP_star": 50.0}, "occbench_version": "x", "params": %s, "status": "ok", "task": "detection2d", "timing": {}}' \
    "${2:-{\}}" 0 "${1:-{\}}"
}

# --- datasets ----------------------------------------------------------
# data: a copy of DATA at $T/d to corrupt (a copy, not links: DATA stays).
data() { cp -r "$DATA" "$T/d"; }
S0=test/000000

# --- faults ------------------------------------------------------------
# The seeded moment of fault case N in a run of NAME, the same on every run
# (the seed is N): a fraction in [5 %, 95 %) of the work an uninterrupted
# run of the setup did, so that the moments spread over the work on a fast
# machine as on a loaded one. The work is the files it wrote
# ($W/files.NAME: generate, whose files appear as it renders) or else its
# seconds ($W/seconds.NAME: merge and sweep, whose files come in bursts).
moment() {
  local f=$W/files.$2
  [ -f "$f" ] || f=$W/seconds.$2
  awk -v s="$1" -v n="$(cat "$f")" \
    'BEGIN { srand(s); printf "%.3f", n * (0.05 + 0.9 * rand()) }'
}
# Files written so far under $OUT and its staging folders.
written() { find "$T" -mindepth 1 -maxdepth 1 -name 'out*' -exec find {} -type f \; 2> /dev/null | wc -l; }

# killed N NAME CMD...: runs CMD in its own session and kills its whole
# group with SIGKILL at moment N (polling the files written every 10 ms, or
# after so many seconds), then reaps it. Says when, or that it finished
# first.
killed() {
  local n=$1 name=$2
  shift 2
  local k w=0 at
  k=$(moment "$n" "$name")
  setsid "$@" > "$T/killed.log" 2>&1 &
  local pid=$!
  if [ -f "$W/files.$name" ]; then
    k=${k%.*}
    while kill -0 "$pid" 2> /dev/null; do
      w=$(written)
      [ "$w" -ge "$k" ] && break
      sleep 0.01
    done
    at="after $w of $(cat "$W/files.$name") files"
  else
    sleep "$k"
    at="at $k s of $(cat "$W/seconds.$name") s"
  fi
  if kill -0 "$pid" 2> /dev/null; then
    kill -9 -- "-$pid" 2> /dev/null
    wait "$pid" 2> /dev/null
    if [ -n "$(staging "$T" out)" ]; then
      echo "killed $at, mid-work (a staging folder left)"
    else
      echo "killed $at"
    fi
  else
    wait "$pid"
    echo "finished (status $?) before the moment ($at)"
  fi
}

# same_tree A B: the same files with the same bytes (else what differs).
same_tree() {
  if ! diff -r -q "$1" "$2" > "$T/diff.txt" 2>&1; then
    echo "differs from the uninterrupted run:"
    head -5 "$T/diff.txt"
    return 1
  fi
}
# staging DIR NAME: the staging folders and lock files left beside DIR/NAME.
staging() { find "$1" -maxdepth 1 -name "$2.tmp*" 2> /dev/null; }

# After a kill: OUT absent (or whole, when the run had finished), then a
# rerun of CMD... succeeds, leaves no staging folder and equals REF.
rerun_same() {
  local ref=$1
  shift
  if [ -e "$OUT" ]; then
    echo "output present after the kill: checking it is whole"
    same_tree "$ref" "$OUT" || return 1
    return 0
  fi
  "$@" > "$T/rerun.log" 2>&1 || {
    echo "rerun failed ($?):"
    tail -3 "$T/rerun.log"
    return 1
  }
  [ -z "$(staging "$T" out)" ] || {
    echo "staging left after the rerun: $(staging "$T" out)"
    return 1
  }
  same_tree "$ref" "$OUT" && echo "rerun identical to the uninterrupted run"
}

# fault_generate N: kill -9 generate (3 scenes of tiny) at moment N.
fault_generate() {
  killed "$1" generate "$OCC" generate --config "$W/gen3.json" --threads 1 --out "$OUT"
  rerun_same "$W/ref3" occ generate --config "$W/gen3.json" --threads 1 --out "$OUT"
}
# fault_merge N: kill -9 merge of three shards (12 scenes of tiny); the
# rerun gives the bytes of the uninterrupted merge of the setup.
fault_merge() {
  killed "$1" merge "$OCC" merge --out "$OUT" "$W/shards"
  rerun_same "$W/merged" occ merge --out "$OUT" "$W/shards"
}
# fault_annotate N: kill -9 `annotate --bop` of the three-scene dataset
# (another writer of datasets); the rerun gives the bytes of the setup's
# uninterrupted run.
fault_annotate() {
  killed "$1" annotate "$OCC" annotate --bop "$W/ref3" --out "$OUT"
  rerun_same "$W/annotated" occ annotate --bop "$W/ref3" --out "$OUT"
}
# A sweep folder's files, the results' timing members left out (the only
# member a rerun changes), its path written SWEEP and the sweep_key (a hash
# of the commands, which hold the path) left out, the logs and the step
# cache aside.
sweep_view() {
  rm -rf "$2"
  mkdir -p "$2"
  (cd "$1" && find data detections estimates scores results -type f -not -path '*.tmp*' 2> /dev/null | sort) |
    while read -r f; do
      mkdir -p "$2/$(dirname "$f")"
      sed -e '/"timing": {/,/}/d' -e '/"sweep_key": /d' -e "s|$1|SWEEP|g" "$1/$f" > "$2/$f"
    done
}
# fault_sweep N: kill -9 sweep and the step it runs (its process group) at
# moment N; every file already under OUT is whole (as an uninterrupted run
# wrote it), a rerun resumes and ends with the same files.
fault_sweep() {
  killed "$1" sweep "$OCC" sweep --config "$W/sweep.json" --out "$OUT"
  if [ -e "$OUT" ]; then
    sweep_view "$OUT" "$T/partial"
    (cd "$T/partial" && find . -type f) | while read -r f; do
      cmp -s "$T/partial/$f" "$W/sweep_view/$f" || echo "after the kill: $f is not as an uninterrupted run writes it"
    done | grep . && return 1
  fi
  occ sweep --config "$W/sweep.json" --out "$OUT" > "$T/rerun.log" 2>&1 || {
    echo "rerun failed: $(tail -3 "$T/rerun.log")"
    return 1
  }
  local left
  left=$(find "$OUT" -name '*.tmp*')
  [ -z "$left" ] || {
    echo "staging left after the rerun: $left"
    return 1
  }
  sweep_view "$OUT" "$T/view"
  same_tree "$W/sweep_view" "$T/view" && echo "rerun identical to the uninterrupted run"
}

# tmpfs DIR SIZE [OPTS]: a small tmpfs at DIR; exits 77 (skip) when mounting
# is not permitted (not root, or no CAP_SYS_ADMIN).
tmpfs() {
  mkdir -p "$1"
  mount -t tmpfs -o "size=$2${3:+,$3}" tmpfs "$1" 2> "$T/mount.log" || {
    echo "SKIP: cannot mount a tmpfs at $1: $(cat "$T/mount.log")"
    exit 77
  }
}
# full DIR: a 1 MiB tmpfs at DIR, filled up.
full() {
  tmpfs "$1" 1m
  dd if=/dev/zero of="$1/filler" bs=64k 2> /dev/null
  true
}
# robind DIR: DIR a read-only bind mount of an empty folder.
robind() {
  mkdir -p "$1" "$T/rw"
  { mount --bind "$T/rw" "$1" && mount -o remount,bind,ro "$1"; } 2> "$T/mount.log" || {
    echo "SKIP: cannot bind-mount read-only at $1: $(cat "$T/mount.log")"
    exit 77
  }
}
# immutable DIR: DIR with chattr +i (exits 77 where the file system has no
# such attribute).
immutable() {
  mkdir -p "$1"
  chattr +i "$1" 2> "$T/chattr.log" || {
    echo "SKIP: chattr +i $1: $(cat "$T/chattr.log")"
    exit 77
  }
}

# --- permission bits, as a user they apply to ---------------------------
# Root ignores permission bits, so these cases run occbench as an
# unprivileged user: as root, nobody (uid and gid 65534, through setpriv,
# no groups, no capabilities); as any other user, that user itself. A root
# that cannot switch users (setpriv missing, or no CAP_SETUID) skips (77).
NOBODY=65534
as_user() {  # as_user CMD...: CMD as that user (an executable, not a function)
  if [ "$(id -u)" != 0 ]; then
    "$@"
    return
  fi
  setpriv --reuid=$NOBODY --regid=$NOBODY --clear-groups --inh-caps=-all \
    --bounding-set=-all "$@"
}
# uocc ARGS: occbench ARGS as that user (the inputs under $W readable to it).
uocc() {
  if [ "$(id -u)" = 0 ]; then
    as_user true 2> "$T/setpriv.log" || {
      echo "SKIP: cannot run as uid $NOBODY: $(cat "$T/setpriv.log")"
      exit 77
    }
    chmod a+rx "$W" "$W/case" "$T"  # mktemp -d made $W 0700
  fi
  as_user "$OCC" "$@"
}
# user_dir DIR [MODE]: DIR owned by that user, with MODE (default 755).
user_dir() {
  mkdir -p "$1"
  [ "$(id -u)" = 0 ] && chown $NOBODY:$NOBODY "$1"
  chmod "${2:-755}" "$1"
}
# foreign_dir DIR: DIR (mode 755) owned by a user other than that one: root
# when running as root; skipped (77) otherwise (no other owner can be made).
foreign_dir() {
  [ "$(id -u)" = 0 ] || { echo "SKIP: not root: cannot make a folder another user owns"; exit 77; }
  mkdir -p "$1"
  chmod 755 "$1"
}
