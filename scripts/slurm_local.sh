#!/bin/bash
# A real one-node SLURM on this machine, for the cluster tests (and for trying the
# job-array scripts by hand).  Debian's slurmctld, slurmd, slurm-client and munge,
# run as root; the node is this machine with its real CPU count and memory.
#
#   scripts/slurm_local.sh start     # install if needed, configure, start; waits until the node is idle
#   scripts/slurm_local.sh stop      # stop the daemons (the configuration is left in /etc/slurm)
#   scripts/slurm_local.sh status    # sinfo
#
# Needs root and apt-get (a Debian machine).  Exits non-zero, saying why, when
# SLURM cannot be started; the tests marked `slurm` are then skipped, not failed.
set -euo pipefail

STATE=/var/lib/rollsweep-slurm
CONF=/etc/slurm/slurm.conf

die() { echo "slurm_local: $*" >&2; exit 1; }

install_packages() {
    command -v slurmctld >/dev/null && command -v slurmd >/dev/null && command -v sbatch >/dev/null \
        && command -v munged >/dev/null && return 0
    command -v apt-get >/dev/null || die "no apt-get: install slurmctld, slurmd, slurm-client and munge by hand"
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y -q slurmctld slurmd slurm-client munge >/dev/null 2>&1 \
        || { apt-get update -q >/dev/null 2>&1 && apt-get install -y -q slurmctld slurmd slurm-client munge >/dev/null 2>&1; } \
        || die "apt-get could not install slurmctld slurmd slurm-client munge"
}

write_config() {
    local host cpus memory
    host=$(hostname -s)
    cpus=$(nproc)
    memory=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 512 ))   # MB, leave some to the OS
    mkdir -p /etc/slurm "$STATE/ctld" "$STATE/d" /var/log/slurm
    cat > "$CONF" <<EOF
# written by rollsweep scripts/slurm_local.sh: one node, root as SlurmUser
ClusterName=rollsweep
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/backfill
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$STATE/d
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
ReturnToService=2
MpiDefault=none
KillWait=30
MinJobAge=300
SchedulerParameters=bf_interval=1
MessageTimeout=20
NodeName=$host CPUs=$cpus RealMemory=$memory State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP DefMemPerCPU=$(( memory / cpus ))
EOF
    echo "# written by rollsweep scripts/slurm_local.sh" > /etc/slurm/cgroup.conf
}

start() {
    [ "$(id -u)" = 0 ] || die "must run as root (the daemons run as root here)"
    install_packages
    write_config
    if [ ! -s /etc/munge/munge.key ]; then
        dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key status=none
    fi
    chown munge:munge /etc/munge/munge.key 2>/dev/null || true
    chmod 400 /etc/munge/munge.key
    mkdir -p /run/munge && chown munge:munge /run/munge 2>/dev/null || true
    pgrep -x munged >/dev/null || runuser -u munge -- munged 2>/dev/null || munged --force
    stop_daemons
    slurmctld
    slurmd
    for _ in $(seq 1 60); do
        if sinfo -h -o '%t' 2>/dev/null | grep -qE '^(idle|mix|alloc)'; then
            echo "slurm_local: node $(hostname -s) up: $(sinfo -h -o '%c CPUs, %m MB, state %t')"
            return 0
        fi
        scontrol update nodename="$(hostname -s)" state=resume >/dev/null 2>&1 || true
        sleep 1
    done
    sinfo >&2 || true
    tail -5 /var/log/slurm/slurmctld.log /var/log/slurm/slurmd.log >&2 || true
    die "the node did not become idle within 60 s"
}

stop_daemons() {
    pkill -x slurmd 2>/dev/null || true
    pkill -x slurmctld 2>/dev/null || true
    for _ in $(seq 1 20); do
        pgrep -x slurmd >/dev/null || pgrep -x slurmctld >/dev/null || return 0
        sleep 0.5
    done
}

case "${1:-}" in
    start) start ;;
    stop) stop_daemons; echo "slurm_local: stopped" ;;
    status) sinfo ;;
    *) echo "usage: $0 start|stop|status" >&2; exit 2 ;;
esac
