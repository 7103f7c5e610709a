#!/usr/bin/env python3
"""Snakemake 7 --cluster-status for Slurm: prints running, success or failed for a job id
(what `sbatch --parsable` printed: "ID" or "ID;CLUSTER"). Asks `scontrol show job`
(slurmctld keeps finished jobs for MinJobAge, 300 s by default), then `sacct` (when
accounting is set up). A job neither knows is reported as success: snakemake then checks
that the job's output exists and fails the job when it does not."""

import subprocess
import sys
import time

RUNNING = {"PENDING", "CONFIGURING", "RUNNING", "COMPLETING", "SUSPENDED", "REQUEUED", "REQUEUE_HOLD",
           "REQUEUE_FED", "RESIZING", "SIGNALING", "STAGE_OUT", "STOPPED", "RESV_DEL_HOLD"}
SUCCESS = {"COMPLETED"}


def state_from_scontrol(job):
    r = subprocess.run(["scontrol", "show", "job", "-o", job], capture_output=True, text=True)
    if r.returncode != 0:
        return None, "Invalid job id" in r.stderr
    for field in r.stdout.split():
        if field.startswith("JobState="):
            return field.split("=", 1)[1], False
    return None, False


def state_from_sacct(job):
    try:
        r = subprocess.run(["sacct", "-j", job, "-X", "-n", "-P", "-o", "State"], capture_output=True, text=True)
    except OSError:
        return None
    lines = [l.strip() for l in r.stdout.splitlines() if l.strip()]
    return lines[0].split()[0] if r.returncode == 0 and lines else None


def main():
    job = sys.argv[1].split(";")[0].strip()
    state = None
    for attempt in range(5):  # slurmctld may be busy for a moment
        state, unknown = state_from_scontrol(job)
        if state or unknown:
            break
        time.sleep(2 * (attempt + 1))
    if state is None:
        state = state_from_sacct(job)
    if state is None or state in SUCCESS:
        print("success")
    elif state in RUNNING:
        print("running")
    else:
        print("failed")


if __name__ == "__main__":
    main()
