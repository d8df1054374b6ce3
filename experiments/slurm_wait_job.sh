#!/usr/bin/env bash
# experiments/slurm_wait_job.sh JOB_ID [TIMEOUT_S]: wait until SLURM's job JOB_ID reaches a terminal
# state (at most TIMEOUT_S seconds, default 120), print "SLURM job ID: STATE", and exit 0 only when
# that state is COMPLETED. A job whose result submitit has already read can still be COMPLETING
# (its epilog, the step's clean-up) on a busy machine: that is not yet an answer.
set -uo pipefail
id=$1
timeout=${2:-120}
waited=0
while :; do
    state=$(scontrol show job "$id" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | head -1 || true)
    state=${state#JobState=}
    case "$state" in
        PENDING | CONFIGURING | RUNNING | COMPLETING | SUSPENDED | REQUEUED | RESIZING | STAGE_OUT | SIGNALING)
            if [ "$waited" -ge "$timeout" ]; then
                echo "SLURM job $id: still $state after $timeout s" >&2
                exit 1
            fi
            sleep 1
            waited=$((waited + 1))
            ;;
        *) break ;;
    esac
done
if [ "$state" != COMPLETED ]; then
    echo "SLURM job $id: ${state:-unknown to scontrol}" >&2
    exit 1
fi
if [ "$waited" -gt 0 ]; then
    echo "SLURM job $id: COMPLETED (after $waited s in a non-terminal state)"
else
    echo "SLURM job $id: COMPLETED"
fi
