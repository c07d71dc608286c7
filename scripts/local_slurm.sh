#!/usr/bin/env bash
# A single-node Slurm cluster on this machine, for tests and measurements (as root): munged (unless
# one answers already), slurmctld and slurmd on ports of their own, all state in DIR.
#   scripts/local_slurm.sh start DIR   prints "export SLURM_CONF=DIR/slurm.conf" once the node is idle
#   scripts/local_slurm.sh stop DIR    stops what start started
# Exit 77 when it cannot start (not root, Slurm or munge missing, daemons that do not come up).
set -uo pipefail
action="${1:-}"
dir="${2:-}"
[ -n "$action" ] && [ -n "$dir" ] || { echo "usage: $0 start|stop DIR" >&2; exit 2; }
cannot() { echo "local_slurm: $1" >&2; exit 77; }

if [ "$action" = stop ]; then
  for f in slurmd slurmctld; do
    [ -f "$dir/$f.pid" ] && kill "$(cat "$dir/$f.pid")" 2>/dev/null
  done
  for _ in $(seq 20); do
    pgrep -f "$dir/slurm.conf" >/dev/null || break
    sleep 0.25
  done
  pkill -9 -f "$dir/slurm.conf" 2>/dev/null
  if [ -f "$dir/munged.pidfile" ]; then
    kill "$(cat "$(cat "$dir/munged.pidfile")")" 2>/dev/null
    rm -f "$(cat "$dir/munged.pidfile")"
  fi
  exit 0
fi
[ "$action" = start ] || { echo "usage: $0 start|stop DIR" >&2; exit 2; }
for program in munged munge unmunge slurmctld slurmd sinfo; do
  command -v "$program" >/dev/null || cannot "$program is not installed (scripts/bootstrap.sh installs slurm-wlm and munge)"
done
[ "$(id -u)" = 0 ] || cannot "starting slurmd needs root"
mkdir -p "$dir/state" "$dir/spool" "$dir/logs"

if ! munge -n </dev/null 2>/dev/null | unmunge >/dev/null 2>&1; then
  # munged runs as munge: its pid file goes where munge may write, and DIR says where.
  mkdir -p /run/munge && chown munge:munge /run/munge && chmod 755 /run/munge
  pidfile="/run/munge/satstereo-$$.pid"
  echo "$pidfile" > "$dir/munged.pidfile"
  runuser -u munge -- munged --pid-file="$pidfile" || cannot "munged does not start"
  for _ in $(seq 20); do
    munge -n </dev/null 2>/dev/null | unmunge >/dev/null 2>&1 && break
    sleep 0.25
  done
  munge -n </dev/null 2>/dev/null | unmunge >/dev/null 2>&1 || cannot "munged does not answer"
else
  rm -f "$dir/munged.pidfile"  # not ours: stop leaves it running
fi

host="$(hostname -s)"
port=$((20000 + ($$ % 10000) * 2))
cat > "$dir/slurm.conf" <<CONF
ClusterName=satstereo-local
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
SlurmctldPort=$port
SlurmdPort=$((port + 1))
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/logs/slurmctld.log
SlurmdLogFile=$dir/logs/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
NodeName=$host CPUs=$(nproc) RealMemory=$(($(free -m | awk '/Mem:/ {print $2}') * 9 / 10)) State=UNKNOWN
PartitionName=local Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -f "$dir/slurm.conf" || cannot "slurmctld does not start: $(tail -3 "$dir/logs/slurmctld.log" 2>/dev/null)"
slurmd -f "$dir/slurm.conf" || cannot "slurmd does not start: $(tail -3 "$dir/logs/slurmd.log" 2>/dev/null)"
for _ in $(seq 60); do
  SLURM_CONF="$dir/slurm.conf" sinfo -h -o %T 2>/dev/null | grep -q idle && break
  sleep 0.5
done
SLURM_CONF="$dir/slurm.conf" sinfo -h -o %T 2>/dev/null | grep -q idle ||
  { "$0" stop "$dir"; cannot "the node did not come up: $(tail -3 "$dir/logs/"*.log)"; }
echo "export SLURM_CONF=$dir/slurm.conf"
