# shellcheck shell=bash
# A one-node Slurm on localhost for tests and measurements: munged, slurmctld and slurmd run as
# the calling user (root in CI) from a generated slurm.conf and munge key in a directory of
# their own, on free ports, and are stopped by slurm_down. Source it, then:
#   slurm_up DIR      start the daemons (state, logs, sockets under DIR); sets SLURM_CONF
#   slurm_down        stop every daemon slurm_up started (call it from an EXIT trap)
#   slurm_wait JOBID  wait until no task of the job is pending or running (timeout: 120 s)
#   slurm_states JOBID  the job's task states, one per line (e.g. COMPLETED, FAILED, CANCELLED)
# Needs the Debian packages slurm-wlm and munge (scripts/setup.sh installs them).

slurm_pids=()

slurm_down() {
  local p
  # jobs first, so that no task outlives slurmd
  if [ ${#slurm_pids[@]} -gt 0 ] && [ -n "${SLURM_CONF:-}" ]; then
    timeout 10 scancel --user="$(id -un)" 2> /dev/null || true
    for _ in $(seq 50); do [ -z "$(timeout 5 squeue -h 2> /dev/null)" ] && break; sleep 0.1; done
  fi
  for p in "${slurm_pids[@]}"; do kill "$p" 2> /dev/null || true; done
  for p in "${slurm_pids[@]}"; do
    # up to 10 s for a clean exit, then SIGKILL
    for _ in $(seq 100); do kill -0 "$p" 2> /dev/null || break; sleep 0.1; done
    kill -9 "$p" 2> /dev/null || true
    wait "$p" 2> /dev/null || true
  done
  slurm_pids=()
}

# two free TCP ports on localhost
_slurm_ports() {
  /usr/bin/python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*(x.getsockname()[1] for x in s))'
}

slurm_up() {
  local dir=$1 host user ctld_port d_port cpus
  host=$(hostname -s)
  user=$(id -un)
  cpus=$(nproc)
  read -r ctld_port d_port <<< "$(_slurm_ports)"
  mkdir -p "$dir"/{munge,state,spool}
  chmod 700 "$dir" "$dir/munge"
  # munge: a fresh 1 KiB key, readable by its owner only
  head -c 1024 /dev/urandom > "$dir/munge/munge.key"
  chmod 400 "$dir/munge/munge.key"
  munged -F --force --socket="$dir/munge/munge.socket" --key-file="$dir/munge/munge.key" \
    --pid-file="$dir/munge/munged.pid" --log-file="$dir/munge/munged.log" \
    --seed-file="$dir/munge/munged.seed" 2> "$dir/munge/stderr" &
  slurm_pids+=($!)
  cat > "$dir/slurm.conf" <<EOF
ClusterName=nhtrack-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$d_port
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
SchedulerType=sched/backfill
SchedulerParameters=sched_min_interval=0
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MinJobAge=3600
KillWait=2
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
  export SLURM_CONF="$dir/slurm.conf"
  # munged is ready when its socket answers
  for _ in $(seq 100); do
    [ -S "$dir/munge/munge.socket" ] && break
    sleep 0.1
  done
  [ -S "$dir/munge/munge.socket" ] || { cat "$dir/munge/stderr" "$dir/munge/munged.log" >&2 2> /dev/null; return 1; }
  slurmctld -D -c -f "$SLURM_CONF" > "$dir/slurmctld.out" 2>&1 &
  slurm_pids+=($!)
  slurmd -D -f "$SLURM_CONF" -N "$host" > "$dir/slurmd.out" 2>&1 &
  slurm_pids+=($!)
  # up when the node is idle (slurmd registered)
  for _ in $(seq 300); do
    case "$(sinfo -h -o %T 2> /dev/null)" in idle*) return 0 ;; esac
    sleep 0.1
  done
  echo "slurm_up: the node did not come up in 30 s; logs:" >&2
  tail -n 20 "$dir/slurmctld.log" "$dir/slurmd.log" "$dir"/*.out >&2 2> /dev/null
  return 1
}

slurm_states() {
  scontrol -o show job "$1" 2> /dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p'
}

slurm_wait() {
  local st
  for _ in $(seq 1200); do
    # done when the job is known (MinJobAge keeps it) and no task is pending or running
    st=$(slurm_states "$1")
    if [ -n "$st" ] && ! grep -qE '^(PENDING|RUNNING|CONFIGURING|COMPLETING|SUSPENDED)$' <<< "$st"; then
      return 0
    fi
    sleep 0.1
  done
  echo "slurm_wait: job $1 still not done after 120 s" >&2
  return 1
}
