#!/usr/bin/env bash
# A one-node SLURM cluster on this machine, to check the package's cluster path
# (hydra/launcher=slurm, hydra-submitit-launcher) before a real cluster:
#
#   experiments/slurm_one_node.sh up      # install (Debian: slurm-wlm, munge) if missing, start
#   experiments/slurm_one_node.sh env     # print the SLURM_CONF line to export for sbatch/sinfo
#   experiments/slurm_one_node.sh down    # stop the daemons this script started, nothing else
#
# Everything lives in $SLURM_ONE_NODE_DIR (default /tmp/snake_dqn_slurm): slurm.conf, spool and
# state folders, logs, and the pid files of the daemons it started. The system's /etc/slurm is not
# touched; clients find the cluster through SLURM_CONF. `up` is idempotent: a daemon already
# answering is left as it is (and is not stopped by `down`). Needs root (apt-get, daemons).
set -euo pipefail

DIR=${SLURM_ONE_NODE_DIR:-/tmp/snake_dqn_slurm}
CONF=$DIR/slurm.conf
PARTITION=${SLURM_ONE_NODE_PARTITION:-local}
export SLURM_CONF=$CONF

die() { echo "slurm_one_node: $*" >&2; exit 1; }

install_packages() {
    if command -v slurmctld >/dev/null && command -v slurmd >/dev/null && command -v munged >/dev/null; then
        return
    fi
    command -v apt-get >/dev/null || die "slurm-wlm and munge are missing and there is no apt-get to install them"
    [ "$(id -u)" = 0 ] || die "installing slurm-wlm and munge needs root"
    echo "slurm_one_node: installing slurm-wlm and munge (apt-get)"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge >"$DIR/apt.log" 2>&1 \
        || { apt-get update -q >>"$DIR/apt.log" 2>&1 && \
             DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge >>"$DIR/apt.log" 2>&1; } \
        || die "apt-get install slurm-wlm munge failed; see $DIR/apt.log"
}

write_conf() {
    local host cpus mem
    host=$(hostname -s)
    cpus=$(nproc)
    # RealMemory below what is free now, so slurmd never finds less than it was promised.
    mem=$(( $(free -m | awk '/^Mem:/ {print $7}') * 8 / 10 ))
    mkdir -p "$DIR/spool/ctld" "$DIR/spool/d" "$DIR/log"
    local tmp
    tmp=$(mktemp "$DIR/slurm.conf.XXXXXX")
    cat >"$tmp" <<EOF
# written by experiments/slurm_one_node.sh: one node, this machine
ClusterName=snake-dqn-local
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
StateSaveLocation=$DIR/spool/ctld
SlurmdSpoolDir=$DIR/spool/d
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
MailProg=/bin/true
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
SlurmctldPort=${SLURM_ONE_NODE_PORT:-6817}
SlurmdPort=$(( ${SLURM_ONE_NODE_PORT:-6817} + 1 ))
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=$PARTITION Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
    mv "$tmp" "$CONF"
}

munge_works() { munge -n 2>/dev/null | unmunge >/dev/null 2>&1; }

start_munge() {
    if munge_works; then return; fi
    mkdir -p /run/munge /var/log/munge /var/lib/munge
    chown munge:munge /run/munge /var/log/munge /var/lib/munge
    [ -s /etc/munge/munge.key ] || { mungekey --create >/dev/null 2>&1 || die "no /etc/munge/munge.key and mungekey failed"; chown munge:munge /etc/munge/munge.key; }
    runuser -u munge -- /usr/sbin/munged
    for _ in $(seq 50); do munge_works && break; sleep 0.1; done
    munge_works || die "munged did not start (see /var/log/munge/munged.log)"
    cp /run/munge/munged.pid "$DIR/munged.started"
}

node_ready() { sinfo -h -N -o %t 2>/dev/null | grep -qE '^(idle|mix|alloc)'; }

up() {
    mkdir -p "$DIR"
    install_packages
    if pgrep -x slurmctld >/dev/null && pgrep -x slurmd >/dev/null && node_ready; then
        echo "slurm_one_node: already up (SLURM_CONF=$CONF)"
        return
    fi
    write_conf
    start_munge
    if ! pgrep -x slurmctld >/dev/null; then  # (scontrol ping would wait out its timeouts)
        rm -f "$DIR/slurmctld.pid"
        slurmctld -i
        for _ in $(seq 100); do [ -s "$DIR/slurmctld.pid" ] && break; sleep 0.1; done
        cp "$DIR/slurmctld.pid" "$DIR/slurmctld.started" || die "slurmctld did not start; see $DIR/log/slurmctld.log"
    fi
    for _ in $(seq 100); do scontrol ping 2>/dev/null | grep -q UP && break; sleep 0.1; done
    scontrol ping 2>/dev/null | grep -q UP || die "slurmctld did not come up; see $DIR/log/slurmctld.log"
    if ! pgrep -x slurmd >/dev/null; then
        rm -f "$DIR/slurmd.pid"
        slurmd
        for _ in $(seq 100); do [ -s "$DIR/slurmd.pid" ] && break; sleep 0.1; done
        cp "$DIR/slurmd.pid" "$DIR/slurmd.started" || die "slurmd did not start; see $DIR/log/slurmd.log"
    fi
    for _ in $(seq 300); do node_ready && break; sleep 0.1; done
    node_ready || die "the node did not become idle; see $DIR/log/slurmd.log and sinfo"
    echo "slurm_one_node: up, partition $PARTITION on $(hostname -s) (export SLURM_CONF=$CONF)"
}

stop_started() {  # stop a daemon only if this script's pid file says it started it
    local name=$1 file=$DIR/$1.started pid
    [ -s "$file" ] || return 0
    pid=$(cat "$file")
    if kill -0 "$pid" 2>/dev/null; then
        kill "$pid"
        for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    fi
    rm -f "$file"
    echo "slurm_one_node: stopped $name ($pid)"
}

down() {
    [ -d "$DIR" ] || return 0
    stop_started slurmd
    stop_started slurmctld
    stop_started munged
}

case "${1:-}" in
    up) up ;;
    down) down ;;
    env) echo "export SLURM_CONF=$CONF" ;;
    *) die "usage: $0 up | down | env" ;;
esac
