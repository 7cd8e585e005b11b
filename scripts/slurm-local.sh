#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for the sweep's Slurm test (Debian slurm-wlm and
# munge; as root, without systemd):
#   bash scripts/slurm-local.sh start   # installs what is missing, starts munged, slurmctld, slurmd
#   bash scripts/slurm-local.sh stop    # stops the daemons it started (by their pid files)
# State, spool, logs and pid files live in $SLURM_LOCAL (default /tmp/pilc-slurm).
set -euo pipefail
STATE="${SLURM_LOCAL:-/tmp/pilc-slurm}"

start() {
    if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
        export DEBIAN_FRONTEND=noninteractive
        apt-get update -qq
        apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
    fi
    mkdir -p /etc/munge /var/lib/munge /var/log/munge /run/munge "$STATE"/{state,spool,log}
    [[ -f /etc/munge/munge.key ]] || dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2>/dev/null
    chown -R munge:munge /etc/munge /var/lib/munge /var/log/munge /run/munge
    chmod 400 /etc/munge/munge.key
    if ! pgrep -x munged >/dev/null; then
        su -s /bin/sh munge -c "/usr/sbin/munged --pid-file=/run/munge/munged.pid"
        cp /run/munge/munged.pid "$STATE/munged.pid" 2>/dev/null || true
    fi
    local host cpus mem
    host=$(hostname -s)
    cpus=$(nproc)
    mem=$(free -m | awk '/Mem/{print int($2*0.8)}')
    mkdir -p /etc/slurm
    cat >/etc/slurm/slurm.conf <<CONF
ClusterName=pilc-local
SlurmctldHost=$host
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
StateSaveLocation=$STATE/state
SlurmdSpoolDir=$STATE/spool
SlurmctldLogFile=$STATE/log/slurmctld.log
SlurmdLogFile=$STATE/log/slurmd.log
SlurmUser=root
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
    /usr/sbin/slurmctld
    sleep 1
    /usr/sbin/slurmd
    for _ in $(seq 1 30); do
        if sinfo -h -o '%T' 2>/dev/null | grep -q idle; then
            echo "slurm: node $host idle"
            return 0
        fi
        sleep 1
    done
    echo "slurm-local.sh: the node did not come up (logs in $STATE/log)" >&2
    return 1
}

stop() {
    for d in slurmd slurmctld munged; do
        local pidfile="$STATE/$d.pid"
        if [[ -f "$pidfile" ]]; then
            kill "$(cat "$pidfile")" 2>/dev/null || true
            rm -f "$pidfile"
        fi
    done
}

case "${1:-}" in
start) start ;;
stop) stop ;;
*)
    echo "usage: $0 start|stop" >&2
    exit 2
    ;;
esac
