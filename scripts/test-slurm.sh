#!/usr/bin/env bash
# Runs the cohort workflow through a real Slurm: starts a single-node Slurm on this machine
# (munged with its own key and socket, slurmctld and slurmd as root, everything in a
# temporary folder, loopback only, no systemd), meshes two phantom scans through
# workflows/snakemake/profiles/slurm, checks OUT/cohort.csv against the phantoms' truth,
# and stops every daemon it started, also on failure or interruption.
#
#   scripts/test-slurm.sh [BUILD_DIR]        (default: build; needs BUILD_DIR/arbormesh)
#
# Exit status 0 only when the cohort is right and every daemon is gone. Needs Debian's
# slurm-wlm, munge and snakemake (scripts/install-deps.sh). ARBOR_SLURM_KEEP=1 keeps the
# temporary folder (configuration, daemon logs, results) for a look afterwards.
set -euo pipefail

here="$(cd "$(dirname "$0")/.." && pwd)"
build="$(cd "${1:-$here/build}" && pwd)"
[[ -x "$build/arbormesh" ]] || { echo "test-slurm: $build/arbormesh: not built" >&2; exit 2; }
[[ $(id -u) -eq 0 ]] || { echo "test-slurm: run as root (slurmctld and slurmd run as root here)" >&2; exit 2; }
for tool in munged mungekey slurmctld slurmd sbatch scontrol squeue scancel snakemake python3; do
  command -v "$tool" >/dev/null || { echo "test-slurm: $tool not found (scripts/install-deps.sh installs it)" >&2; exit 2; }
done

tmp="$(mktemp -d /tmp/arbormesh-slurm.XXXXXX)"
chmod 700 "$tmp"
mkdir -p "$tmp/munge" "$tmp/state" "$tmp/spool" "$tmp/log" "$tmp/run" "$tmp/work/scans"
pids=()       # every daemon started here, stopped in reverse order
snakemake_pid=
names=()
log() { echo "test-slurm: $*" >&2; }
log "folder $tmp"

# Processes whose environment holds `want` (our SLURM_CONF: job steps and job processes
# carry it, since slurmd and sbatch were started after it was exported).
find_by_env() {
  local want=$1 p
  for p in /proc/[0-9]*; do
    [[ "${p#/proc/}" == "$$" ]] && continue
    if tr '\0' '\n' <"$p/environ" 2>/dev/null | grep -qxF "$want"; then echo "${p#/proc/}"; fi
  done
}

stop_daemons() {
  local rc=$?
  set +e
  if [[ -n "${snakemake_pid:-}" ]] && kill -0 "$snakemake_pid" 2>/dev/null; then
    # INT, as Ctrl-C: timeout passes it on, snakemake cancels its Slurm jobs (scancel).
    kill -INT "$snakemake_pid"
    for _ in $(seq 1 120); do kill -0 "$snakemake_pid" 2>/dev/null || break; sleep 0.5; done
    kill -KILL "$snakemake_pid" 2>/dev/null
    wait "$snakemake_pid" 2>/dev/null
  fi
  local conf="${SLURM_CONF:-}"
  if [[ -n "$conf" && ${#pids[@]} -ge 3 ]] && kill -0 "${pids[1]}" 2>/dev/null; then
    local jobs
    jobs=$(squeue -h -o %i 2>/dev/null)
    if [[ -n "$jobs" ]]; then
      log "cancelling jobs $jobs"
      scancel $jobs 2>/dev/null
      for _ in $(seq 1 40); do [[ -z "$(squeue -h -o %i 2>/dev/null)" ]] && break; sleep 0.5; done
    fi
  fi
  export -n SLURM_CONF  # from here on our own helpers do not carry it
  local i
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
    local pid=${pids[$i]}
    kill -0 "$pid" 2>/dev/null || continue
    kill -TERM "$pid" 2>/dev/null
    for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
    if kill -0 "$pid" 2>/dev/null; then
      log "${names[$i]} (pid $pid) did not stop on TERM: killing it"
      kill -KILL "$pid" 2>/dev/null
    fi
    wait "$pid" 2>/dev/null
  done
  if [[ -n "$conf" ]]; then
    local stray
    stray=$(find_by_env "SLURM_CONF=$conf")
    if [[ -n "$stray" ]]; then
      log "stopping what our Slurm left running: $stray"
      kill -TERM $stray 2>/dev/null
      sleep 2
      kill -KILL $stray 2>/dev/null
    fi
  fi
  local left
  left=$(pgrep -f "$tmp"; [[ -n "$conf" ]] && find_by_env "SLURM_CONF=$conf")
  if [[ -n "$left" ]]; then
    log "processes still running from $tmp: $left"
    [[ $rc -eq 0 ]] && rc=1
  fi
  if [[ $rc -ne 0 ]]; then
    for f in "$tmp"/log/*.log; do [[ -f "$f" ]] && { echo "---- $f (last lines)" >&2; tail -n 15 "$f" >&2; }; done
  fi
  if [[ "${ARBOR_SLURM_KEEP:-0}" == 1 ]]; then log "kept $tmp"; else rm -rf "$tmp"; fi
  exit "$rc"
}
trap stop_daemons EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

start() {  # start NAME COMMAND...: a daemon in the foreground of a background job
  local name=$1
  shift
  "$@" >"$tmp/log/$name.out" 2>&1 &
  pids+=($!)
  names+=("$name")
}

wait_for() {  # wait_for SECONDS WHAT COMMAND...
  local seconds=$1 what=$2
  shift 2
  local deadline=$((SECONDS + seconds))
  until "$@" >/dev/null 2>&1; do
    if ((SECONDS >= deadline)); then log "$what: not ready after $seconds s"; return 1; fi
    sleep 0.5
  done
}

free_port() {
  python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

# --- munge: own key, socket, pid, log and seed files -----------------------------------
mungekey --create --keyfile="$tmp/munge/munge.key" --bits=1024
chmod 400 "$tmp/munge/munge.key"
socket="$tmp/munge/munge.socket.2"
start munged munged --foreground --force --socket="$socket" --key-file="$tmp/munge/munge.key" \
  --pid-file="$tmp/run/munged.pid" --log-file="$tmp/log/munged.log" --seed-file="$tmp/munge/munged.seed"
wait_for 20 munged bash -c "munge -n -S '$socket' | unmunge -S '$socket'"

# --- slurm.conf: one node (this machine, as slurmd -C sees it), loopback addresses ------
# The node is called localhost: it resolves to 127.0.0.1 everywhere, so the daemons bind
# to loopback (NoInAddrAny, NoCtldInAddrAny) whatever this machine's name resolves to.
host=localhost
node_line=$(slurmd -C | head -n 1)
cpus=$(sed -n 's/.*CPUs=\([0-9]*\).*/\1/p' <<<"$node_line")
mem=$(sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p' <<<"$node_line")
ctld_port=$(free_port)
slurmd_port=$(free_port)
while [[ "$slurmd_port" == "$ctld_port" ]]; do slurmd_port=$(free_port); done
export SLURM_CONF="$tmp/slurm.conf"
cat >"$SLURM_CONF" <<EOF
# single-node test cluster written by scripts/test-slurm.sh
ClusterName=arbortest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
CommunicationParameters=NoInAddrAny,NoCtldInAddrAny
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/run/slurmctld.pid
SlurmdPidFile=$tmp/run/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
MinJobAge=600
SlurmctldTimeout=30
SlurmdTimeout=60
InactiveLimit=0
KillWait=5
PlugStackConfig=$tmp/plugstack.conf
NodeName=$host NodeAddr=127.0.0.1 NodeHostname=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
: >"$tmp/plugstack.conf"

start slurmctld slurmctld -D -c -f "$SLURM_CONF"
start slurmd slurmd -D -f "$SLURM_CONF" -N "$host"
wait_for 60 "slurm node" bash -c "scontrol show node '$host' | grep -Eq 'State=(IDLE|MIXED|ALLOCATED)'"
log "slurm up: node $host ($cpus CPUs, $mem MB), slurmctld port $ctld_port, slurmd port $slurmd_port"

# Loopback only: every listening socket of our daemons is on 127.x.x.x.
if command -v ss >/dev/null; then
  for port in "$ctld_port" "$slurmd_port"; do
    listen=$(ss -Hltn "sport = :$port" | awk '{print $4}')
    [[ -n "$listen" ]] || { log "nothing listens on port $port"; exit 1; }
    if grep -Evq '^127\.[0-9.]+:' <<<"$listen"; then log "port $port is not loopback only: $listen"; exit 1; fi
  done
fi

# --- two phantom scans of different shapes, through the Slurm profile --------------------
work="$tmp/work"
export PATH="$build:$PATH"
arbormesh -q phantom -o "$work/scans/fork.nii.gz" --truth "$work/fork-truth.json" \
  --generations 1 --root-radius 1.5 --spacing 0.3 --seed 11
arbormesh -q phantom -o "$work/scans/tree.mha" --truth "$work/tree-truth.json" \
  --generations 2 --root-radius 1.5 --spacing 0.3 --asymmetry 0.3 --curvature 0.4 --seed 12
cat >"$work/template.yaml" <<'EOF'
segmentation: {lower: 200}
volume: {edge_length: 0.6, formats: [vtu]}
EOF
clock=$SECONDS
cd "$work"
# In the background, so that a signal to this script is handled at once (wait returns).
timeout 480 snakemake -s "$here/workflows/snakemake/Snakefile" \
  --profile "$here/workflows/snakemake/profiles/slurm" \
  --config scans=scans results=results template=template.yaml >"$tmp/log/snakemake.log" 2>&1 &
snakemake_pid=$!
set +e
wait "$snakemake_pid"
status=$?
set -e
snakemake_pid=
log "snakemake through Slurm: exit status $status in $((SECONDS - clock)) s"
[[ $status -eq 0 ]] || { tail -n 40 "$tmp/log/snakemake.log" >&2; exit 1; }

# --- checks --------------------------------------------------------------------------
python3 - "$work" <<'EOF'
import csv, json, os, sys
work = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(work, "results", "cohort.csv"))))
want = {name: len(json.load(open(os.path.join(work, f"{name}-truth.json")))["tips"]) for name in ("fork", "tree")}
got = {r["scan"]: r for r in rows}
errors = []
if sorted(got) != sorted(want):
    errors.append(f"cohort.csv scans {sorted(got)}, expected {sorted(want)}")
for name, tips in want.items():
    r = got.get(name)
    if r is None:
        continue
    if r["status"] != "ok":
        errors.append(f"{name}: status {r['status']}")
    if r["outlets"] != str(tips):
        errors.append(f"{name}: {r['outlets']} outlets, truth {tips}")
    if not r["tets"] or int(r["tets"]) <= 0:
        errors.append(f"{name}: no tetrahedra")
logs = sorted(os.listdir(os.path.join(work, "results", "slurm-logs")))
if len([l for l in logs if l.startswith("mesh-")]) != 2:
    errors.append(f"expected 2 Slurm job logs, found {logs}")
for e in errors:
    print("test-slurm: " + e, file=sys.stderr)
print("test-slurm: cohort.csv:", *(f"{r['scan']} {r['status']} {r['outlets']} outlets {r['tets']} tets {r['seconds']} s"
                                   for r in rows), sep="\n  ", file=sys.stderr)
sys.exit(1 if errors else 0)
EOF
# The jobs ran under Slurm, not beside it: slurmctld knows them as completed.
for f in "$work"/results/slurm-logs/mesh-*.log; do
  id=${f##*-}
  id=${id%.log}
  state=$(scontrol show job -o "$id" | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')
  [[ "$state" == COMPLETED ]] || { log "Slurm job $id: state '$state', expected COMPLETED"; exit 1; }
done
log "ok: two scans meshed as Slurm jobs, outlet counts equal the truth"
