#!/usr/bin/env python3
"""One scan of a cohort: runs `arbormesh run` (arbormesh from PATH) into OUT/<scan>/ and
writes OUT/<scan>/scan-status.json whether the run succeeded or not, so a failed scan
becomes a 'failed' row of cohort.csv instead of stopping the workflow.

    mesh_scan.py --scan NAME --input IMAGE --output-dir OUT/NAME --status OUT/NAME/scan-status.json
                 [--template W.yaml] [--threads N]

Without a template it writes OUT/<scan>/workflow.yaml (input and output_dir only: every
other key at its default) and runs that; with one it runs
`arbormesh run W.yaml --set input=IMAGE --output-dir OUT/<scan>`.
Exit status 0 whenever the status file was written (also for a failed scan); 1 only when
even that was impossible.
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import time


def write_atomic(path, text):
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)


def read_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def run(args):
    out_dir = os.path.abspath(args.output_dir)
    os.makedirs(out_dir, exist_ok=True)
    image = os.path.abspath(args.input)
    status = {"scan": args.scan, "input": image, "status": "failed", "outlets": None, "tets": None,
              "seconds": None, "exit_status": None, "error": None}
    exe = shutil.which("arbormesh")
    if exe is None:
        status["error"] = "arbormesh not found on PATH"
        return status
    if args.template:
        cmd = [exe, "run", os.path.abspath(args.template), "--set", "input=" + json.dumps(image),
               "--output-dir", out_dir]
    else:
        workflow = os.path.join(out_dir, "workflow.yaml")
        write_atomic(workflow, "# written by the arbormesh Snakefile: every other key at its default\n"
                               f"input: {json.dumps(image)}\noutput_dir: {json.dumps(out_dir)}\n")
        cmd = [exe, "run", workflow]
    env = dict(os.environ)
    if args.threads > 0:
        cmd += ["--set", f"threads={args.threads}"]
        # ITK and OpenMP would otherwise take every core of the node, not the job's share.
        env["OMP_NUM_THREADS"] = str(args.threads)
        env["ITK_GLOBAL_DEFAULT_NUMBER_OF_THREADS"] = str(args.threads)
    status["command"] = cmd
    print("mesh_scan: " + " ".join(cmd), file=sys.stderr, flush=True)

    clock = time.monotonic()
    errors = []
    proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=sys.stderr, stderr=subprocess.PIPE,
                            env=env, text=True, errors="replace")
    for line in proc.stderr:  # passed on to the log, error lines kept for the status
        sys.stderr.write(line)
        if line.startswith("arbormesh: error:"):
            errors.append(line[len("arbormesh: error:"):].strip())
    rc = proc.wait()
    status["seconds"] = round(time.monotonic() - clock, 3)
    status["exit_status"] = rc

    report = read_json(os.path.join(out_dir, "report.json")) or {}
    stages = report.get("stages", {})
    status["outlets"] = stages.get("outlets", {}).get("outlets")
    status["tets"] = stages.get("volume", {}).get("tets")
    status["min_dihedral_deg"] = stages.get("volume", {}).get("min_dihedral_deg")
    status["triangles"] = stages.get("surface", {}).get("triangles")
    status["warnings"] = report.get("warnings", [])
    if rc == 0 and report.get("status") == "done":
        status["status"] = "ok"
    elif rc < 0:
        status["error"] = f"arbormesh was killed by signal {-rc} (memory or time limit?)"
    else:
        status["error"] = errors[0] if errors else f"arbormesh exited with status {rc}"
    return status


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scan", required=True)
    p.add_argument("--input", required=True)
    p.add_argument("--output-dir", required=True)
    p.add_argument("--status", required=True)
    p.add_argument("--template", default="")
    p.add_argument("--threads", type=int, default=0)
    args = p.parse_args()
    try:
        status = run(args)
    except Exception as e:  # the row must exist whatever happened
        status = {"scan": args.scan, "input": args.input, "status": "failed", "error": f"mesh_scan: {e}"}
    try:
        os.makedirs(os.path.dirname(os.path.abspath(args.status)), exist_ok=True)
        write_atomic(args.status, json.dumps(status, indent=2) + "\n")
    except OSError as e:
        print(f"mesh_scan: cannot write {args.status}: {e}", file=sys.stderr)
        return 1
    print(f"mesh_scan: {args.scan}: {status['status']}" + (f" ({status.get('error')})" if status.get("error") else ""),
          file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
