#!/bin/bash
# slurm-local.sh - a private single-node Slurm on this machine, for trying the
# scripts of docs/cluster.md and for their test (tests/batch/test_slurm.sh).
#   scripts/slurm-local.sh start DIR   munge key, munged, slurm.conf, slurmctld and
#                                      slurmd, all under DIR; waits for the node idle
#   export SLURM_CONF=DIR/slurm.conf   then sbatch, srun, sinfo, squeue as usual
#   scripts/slurm-local.sh stop DIR    stops the three daemons (by their pid files)
# Needs root (SlurmUser=root) and Debian's slurm-wlm and munge
# (scripts/setup.sh --slurm). Nothing outside DIR is written or read but the
# installed binaries and plugins: its own munge key and socket, its own ports.
set -euo pipefail
cmd=${1:-} D=${2:-}
[ -n "$cmd" ] && [ -n "$D" ] || { sed -n '2,10p' "$0" >&2; exit 2; }

stop() {
  local f pid
  [ -d "$D" ] || return 0
  D=$(cd "$D" && pwd)
  # cancel what still runs (a test that timed out), so no job step outlives slurmd
  if [ -s "$D/slurmctld.pid" ] && [ -e "$D/slurm.conf" ]; then
    SLURM_CONF=$D/slurm.conf scancel --quiet --full --user=root 2>/dev/null || true
    for _ in $(seq 50); do
      [ -z "$(SLURM_CONF=$D/slurm.conf squeue -h -o %i 2>/dev/null)" ] && break
      sleep 0.2
    done
  fi
  for f in slurmd slurmctld munged; do
    [ -s "$D/$f.pid" ] || continue
    pid=$(cat "$D/$f.pid")
    rm -f "$D/$f.pid"
    # only the daemon started on DIR (its command line names DIR), not whatever
    # process has a stale pid file's number now
    ours "$pid" || continue
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
}

ours() { { tr '\0' ' ' < "/proc/$1/cmdline"; } 2>/dev/null | grep -qF "$D/"; }

# a TCP port nobody listens on, from a range (Slurm's default is 6817/6818)
free_port() {
  local p
  for p in $(seq "$1" "$2"); do
    ss -Htln "sport = :$p" 2>/dev/null | grep -q . || { echo "$p"; return; }
  done
  echo "slurm-local: no free port in $1..$2" >&2; exit 1
}

start() {
  [ "$(id -u)" -eq 0 ] || { echo "slurm-local: needs root (SlurmUser=root)" >&2; exit 1; }
  for b in munged mungekey slurmctld slurmd sinfo; do
    command -v "$b" >/dev/null || [ -x "/usr/sbin/$b" ] ||
      { echo "slurm-local: $b not found (scripts/setup.sh --slurm)" >&2; exit 1; }
  done
  PATH=$PATH:/usr/sbin
  mkdir -p "$D"
  D=$(cd "$D" && pwd)
  local f
  for f in munged slurmctld slurmd; do
    if [ -s "$D/$f.pid" ] && ours "$(cat "$D/$f.pid")"; then
      echo "slurm-local: $f already runs on $D (scripts/slurm-local.sh stop $D)" >&2; exit 1
    fi
  done
  # munged wants the socket's directories searchable by all and writable by
  # root only (mktemp -d gives 700; /tmp itself is sticky, which munged accepts)
  chmod 755 "$D"
  local up=$D
  while [ "$up" != / ]; do
    up=$(dirname "$up")
    [ "$(( 0$(stat -c %a "$up") & 01 ))" -ne 0 ] ||
      { echo "slurm-local: $up is not searchable by all (chmod o+x): munged refuses its socket below it" >&2; exit 1; }
  done
  mkdir -p "$D/munge" "$D/state" "$D/spool"
  chmod 755 "$D/munge"
  mungekey --create --keyfile "$D/munge/munge.key" --force
  munged --key-file "$D/munge/munge.key" --socket "$D/munge/socket" \
         --pid-file "$D/munged.pid" --log-file "$D/munged.log" \
         --seed-file "$D/munge/seed"
  local node cpus cport dport
  node=$(hostname -s) cpus=$(nproc)
  cport=$(free_port 16817 16917) dport=$(free_port $((cport + 1)) 17017)
  # addresses 127.0.0.1: the host name need not resolve (a container's often does not)
  cat > "$D/slurm.conf" <<CONF
# single-node Slurm of scripts/slurm-local.sh
ClusterName=railcal
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$cport
SlurmdPort=$dport
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$D/munge/socket
StateSaveLocation=$D/state
SlurmdSpoolDir=$D/spool
SlurmctldPidFile=$D/slurmctld.pid
SlurmdPidFile=$D/slurmd.pid
SlurmctldLogFile=$D/slurmctld.log
SlurmdLogFile=$D/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
SchedulerParameters=kill_invalid_depend
MpiDefault=none
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
KillWait=5
MinJobAge=30
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=local Nodes=$node Default=YES MaxTime=INFINITE State=UP OverSubscribe=FORCE
CONF
  export SLURM_CONF=$D/slurm.conf
  slurmctld -f "$SLURM_CONF"
  slurmd -f "$SLURM_CONF"
  # the node comes up idle within a few seconds
  for _ in $(seq 60); do
    [ "$(sinfo -h -n "$node" -o %t 2>/dev/null)" = idle ] && { echo "slurm-local: $node idle, SLURM_CONF=$SLURM_CONF" >&2; return; }
    sleep 0.5
  done
  echo "slurm-local: the node did not come up idle in 30 s; logs:" >&2
  tail -n 20 "$D"/*.log >&2 || true
  stop
  exit 1
}

case "$cmd" in
  start) start ;;
  stop) stop ;;
  *) sed -n '2,10p' "$0" >&2; exit 2 ;;
esac
