#!/bin/bash
# A private Slurm cluster on this machine (slurmctld + slurmd + munge, Debian packages), for
# testing job-array sweeps. Needs root and apt.
#
#   scripts/slurm/localhost.sh up STATE_DIR     install if needed, configure, start, wait ready
#   scripts/slurm/localhost.sh down STATE_DIR   stop the daemons started by `up`
#
# After `up`, export SLURM_CONF=STATE_DIR/slurm.conf for sbatch, squeue, scontrol.
set -euo pipefail
cmd=${1:?usage: $0 up|down STATE_DIR}
state=$(mkdir -p "${2:?usage: $0 up|down STATE_DIR}" && cd "$2" && pwd)
conf=$state/slurm.conf

install() {
  command -v slurmctld >/dev/null && command -v munged >/dev/null && return
  # Keep the packages' own init scripts from starting system-wide daemons.
  local policy=/usr/sbin/policy-rc.d created=0
  if [ ! -e $policy ]; then printf '#!/bin/sh\nexit 101\n' > $policy; chmod +x $policy; created=1; fi
  DEBIAN_FRONTEND=noninteractive apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
    slurmctld slurmd slurm-client munge >/dev/null
  if [ $created = 1 ]; then rm -f $policy; fi
}

up() {
  install
  local host mem
  host=$(hostname -s)
  mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 512 ))
  mkdir -p "$state/munge" "$state/spool/ctld" "$state/spool/d" "$state/log"
  chmod 0755 "$state" "$state/munge"
  if [ ! -f "$state/munge.key" ]; then
    dd if=/dev/urandom of="$state/munge.key" bs=1024 count=1 status=none
  fi
  chmod 0400 "$state/munge.key"
  cat > "$conf" <<CONF
ClusterName=magswim
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$state/munge/munge.socket.2
StateSaveLocation=$state/spool/ctld
SlurmdSpoolDir=$state/spool/d
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/log/slurmctld.log
SlurmdLogFile=$state/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
DependencyParameters=kill_invalid_depend
SchedulerParameters=batch_sched_delay=0
ReturnToService=2
NodeName=$host NodeAddr=127.0.0.1 NodeHostname=localhost CPUs=$(nproc) RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
  munged --key-file="$state/munge.key" --socket="$state/munge/munge.socket.2" \
    --pid-file="$state/munged.pid" --log-file="$state/log/munged.log" --seed-file="$state/munge.seed"
  slurmctld -f "$conf"
  slurmd -f "$conf" -N "$host"
  export SLURM_CONF=$conf
  for _ in $(seq 1 60); do
    if scontrol ping 2>/dev/null | grep -q UP && [ "$(sinfo -h -o %T 2>/dev/null)" = idle ]; then
      echo "slurm up: export SLURM_CONF=$conf"
      return
    fi
    sleep 1
  done
  echo "slurm did not become ready; logs in $state/log" >&2
  exit 1
}

down() {
  # Only what `up` started, by its pid files.
  # Each daemon is waited for (up to 20 s, then SIGKILL): slurmctld writes its state files as it
  # shuts down, and removing the state directory under it fails.
  for pid in "$state/slurmd.pid" "$state/slurmctld.pid" "$state/munged.pid"; do
    [ -f "$pid" ] || continue
    p=$(cat "$pid")
    kill "$p" 2>/dev/null || true
    for _ in $(seq 200); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$p" 2>/dev/null || true
    rm -f "$pid"
  done
}

case $cmd in
  up) up ;;
  down) down ;;
  *) echo "usage: $0 up|down STATE_DIR" >&2; exit 2 ;;
esac
