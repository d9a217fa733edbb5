#!/bin/bash
# A one-node Slurm cluster (Debian 12's slurm-wlm 22.05 and munge) for the
# tests, run as root with every piece of state in one folder:
#
#   slurm_cluster.sh start STATE_DIR [OWNER_PID]   start munged, slurmctld, slurmd
#   slurm_cluster.sh stop STATE_DIR                stop them by their recorded pids
#   slurm_cluster.sh env STATE_DIR                 print "export SLURM_CONF=..."
#
# `start` writes STATE_DIR/slurm.conf (point the client commands at it with
# SLURM_CONF=STATE_DIR/slurm.conf), a munge key, socket and pid file of its
# own (the machine's munged, if any, is left alone), free TCP ports, and the
# daemons' pids in STATE_DIR/pids. It returns once the node is idle. With
# OWNER_PID, a watchdog stops the cluster when that process ends (a test
# killed by a timeout leaves no daemons behind).
#
# No systemd, no cgroups: ProctrackType=proctrack/linuxproc, TaskPlugin=
# task/none, accounting off. OverSubscribe=FORCE:4 lets more array tasks run
# at once than there are cores. Exit status: 0 done, 2 usage, 1 failure
# (with the daemons' logs named).
set -u

usage() {
  echo "usage: $0 start STATE_DIR [OWNER_PID] | stop STATE_DIR | env STATE_DIR" >&2
  exit 2
}

[ $# -ge 2 ] || usage
cmd=$1
state=$2
owner=${3:-}

# A TCP port nobody listens on (from a random start in 20000-59999).
free_port() {
  local used p i
  used=$(ss -Htln 2>/dev/null | awk '{print $4}' | sed 's/.*://')
  p=$((20000 + (RANDOM * 32768 + RANDOM) % 40000))
  for ((i = 0; i < 200; i++)); do
    if ! grep -qx "$p" <<<"$used" && ! grep -qx "$p" <<<"${taken:-}"; then
      taken="${taken:-}"$'\n'"$p"
      echo "$p"
      return 0
    fi
    p=$((p + 1))
  done
  return 1
}

# Running and not a zombie (this machine's init reaps orphans slowly).
alive() {
  local st
  st=$(awk '{print $3}' "/proc/$1/stat" 2>/dev/null) || return 1
  [ -n "$st" ] && [ "$st" != Z ]
}

stop_cluster() {
  local pidfile=$state/pids pid name i
  [ -f "$pidfile" ] || return 0
  # Jobs first (their processes are children of slurmd's slurmstepd).
  if [ -f "$state/slurm.conf" ] && command -v scancel >/dev/null; then
    SLURM_CONF=$state/slurm.conf timeout 5 scancel --quiet --user root >/dev/null 2>&1 || true
    wait_for "[ -z \"\$(SLURM_CONF='$state/slurm.conf' squeue -h -o %i 2>/dev/null)\" ]" 50 || true
  fi
  # Reverse order of start: watchdog, slurmd, slurmctld, munged.
  tac "$pidfile" | while read -r name pid; do
    [ -n "$pid" ] || continue
    # Only a process that still runs the program we started (pids are reused).
    if [ -r "/proc/$pid/cmdline" ] && tr '\0' ' ' <"/proc/$pid/cmdline" | grep -q "$name"; then
      kill -TERM "$pid" 2>/dev/null || true
      for ((i = 0; i < 50; i++)); do
        alive "$pid" || break
        sleep 0.1
      done
      kill -KILL "$pid" 2>/dev/null || true
    fi
  done
  # slurmstepd processes of jobs still running (their parent slurmd is gone).
  if [ -d "$state/slurmd" ]; then
    for pid in $(pgrep -f "slurmstepd" 2>/dev/null); do
      if grep -qs "$state" "/proc/$pid/environ" 2>/dev/null; then
        kill -KILL "$pid" 2>/dev/null || true
      fi
    done
  fi
  rm -f "$pidfile"
}

fail() {
  echo "slurm_cluster.sh: $1" >&2
  for log in "$state"/munged.log "$state"/slurmctld.log "$state"/slurmd.log; do
    [ -f "$log" ] && { echo "--- $log (last lines)" >&2; tail -n 15 "$log" >&2; }
  done
  stop_cluster
  exit 1
}

# Waits up to $2 tenths of a second for the command $1 to succeed.
wait_for() {
  local i
  for ((i = 0; i < $2; i++)); do
    eval "$1" >/dev/null 2>&1 && return 0
    sleep 0.1
  done
  return 1
}

start_cluster() {
  [ "$(id -u)" = 0 ] || { echo "slurm_cluster.sh: must run as root" >&2; exit 1; }
  for prog in munged slurmctld slurmd sinfo; do
    command -v "$prog" >/dev/null || [ -x "/usr/sbin/$prog" ] ||
      { echo "slurm_cluster.sh: $prog not installed (make deps: slurm-wlm, munge)" >&2; exit 1; }
  done
  [ -f "$state/pids" ] && { echo "slurm_cluster.sh: $state/pids exists: stop it first" >&2; exit 1; }
  mkdir -p "$state" || exit 1
  state=$(cd "$state" && pwd)
  mkdir -p "$state/munge" "$state/slurmctld" "$state/slurmd"
  chmod 755 "$state" "$state/munge"
  : >"$state/pids"

  # munge: own key, socket and pid file.
  head -c 1024 /dev/urandom >"$state/munge/munge.key"
  chmod 400 "$state/munge/munge.key"
  local socket=$state/munge/munge.socket
  /usr/sbin/munged --force --socket="$socket" --key-file="$state/munge/munge.key" \
    --pid-file="$state/munge/munged.pid" --log-file="$state/munged.log" \
    --seed-file="$state/munge/munged.seed" || fail "munged did not start"
  wait_for "[ -s '$state/munge/munged.pid' ] && [ -S '$socket' ]" 50 || fail "munged gave no socket"
  echo "munged $(cat "$state/munge/munged.pid")" >>"$state/pids"

  local host node ctld_port d_port
  host=$(hostname -s)
  node=$(/usr/sbin/slurmd -C | head -n 1)
  [ -n "$node" ] || fail "slurmd -C printed nothing"
  ctld_port=$(free_port) && d_port=$(free_port) || fail "no free TCP port"
  cat >"$state/slurm.conf" <<EOF
# Written by tests/cluster/slurm_cluster.sh: a one-node test cluster.
ClusterName=occbench-test
SlurmctldHost=$host
SlurmctldPort=$ctld_port
SlurmdPort=$d_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$state/slurmctld
SlurmdSpoolDir=$state/slurmd
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/slurmctld.log
SlurmdLogFile=$state/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MailProg=/bin/true
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MinJobAge=60
KillWait=5
InactiveLimit=0
MaxArraySize=100001
SlurmctldDebug=info
SlurmdDebug=info
$node
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP OverSubscribe=FORCE:4
EOF
  export SLURM_CONF=$state/slurm.conf
  /usr/sbin/slurmctld -i -f "$SLURM_CONF" || fail "slurmctld did not start"
  wait_for "[ -s '$state/slurmctld.pid' ]" 100 || fail "slurmctld wrote no pid file"
  echo "slurmctld $(cat "$state/slurmctld.pid")" >>"$state/pids"
  /usr/sbin/slurmd -f "$SLURM_CONF" || fail "slurmd did not start"
  wait_for "[ -s '$state/slurmd.pid' ]" 100 || fail "slurmd wrote no pid file"
  echo "slurmd $(cat "$state/slurmd.pid")" >>"$state/pids"
  wait_for "sinfo -h -o %T | grep -qx idle" 300 || fail "the node did not become idle"

  if [ -n "$owner" ]; then
    # Watchdog: stops the cluster once the owner process is gone.
    nohup setsid bash -c '
      while kill -0 '"$owner"' 2>/dev/null; do sleep 1; done
      [ -f "'"$state"'/pids" ] && exec "'"$0"'" stop "'"$state"'"' \
      occ-slurm-watchdog >/dev/null 2>&1 </dev/null &
    echo "occ-slurm-watchdog $!" >>"$state/pids"
  fi
  echo "export SLURM_CONF=$state/slurm.conf"
}

case "$cmd" in
  start) start_cluster ;;
  stop) stop_cluster ;;
  env) echo "export SLURM_CONF=$(cd "$state" && pwd)/slurm.conf" ;;
  *) usage ;;
esac
