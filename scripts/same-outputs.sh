#!/usr/bin/env bash
# Checks that a change left the outputs alone: runs two arbormesh executables on the same
# cases and compares every file they write, byte for byte.
#
#   scripts/same-outputs.sh OLD_ARBORMESH NEW_ARBORMESH [WORKDIR]
#
# Cases: `arbormesh demo`; two phantom trees (a round-tipped one and one with stubs and
# flat ends) through phantom --surface, outlets and volume; outlets --tips-only; and, when
# the team's data is there (ARBOR_DATA_DIR, default ../shared/data), the real aorta surface
# and its open-ended version through outlets and volume. JSON files are compared with the
# run's own folder cut off their paths and without
# their timings, digests, peak memory and version (keys "seconds*", "timings_s", "digest",
# "peak_rss_bytes", "arbormesh_version"); report.json's "config" is compared on the keys
# both runs have, and keys only one run has are listed (a new parameter adds keys there).
# report.html holds times and is not compared. Exit 0 when every file is the same.
set -euo pipefail
[[ $# -ge 2 ]] || { sed -n '2,15p' "$0"; exit 2; }
old=$(readlink -f "$1")
new=$(readlink -f "$2")
work=${3:-$(mktemp -d /tmp/same-outputs.XXXXXX)}
data=$(readlink -f "${ARBOR_DATA_DIR:-$(dirname "$0")/../../shared/data}")
mkdir -p "$work"

cases() {  # $1 = executable, $2 = output folder
  local exe=$1 d=$2
  rm -rf "$d"
  mkdir -p "$d"
  "$exe" -q demo "$d/demo"
  "$exe" -q phantom --surface "$d/tree/surface.vtp" --truth "$d/tree/truth.json" -o "$d/tree/image.nii.gz" \
    --generations 4 --seed 3
  "$exe" -q outlets "$d/tree/surface.vtp" -o "$d/tree/capped.vtp" --report "$d/tree/outlets.json" \
    --split-caps "$d/tree/caps"
  "$exe" -q outlets "$d/tree/surface.vtp" --tips-only --report "$d/tree/tips.json"
  "$exe" -q volume "$d/tree/capped.vtp" -o "$d/tree/volume" --formats vtu,msh,simvascular,openfoam
  "$exe" -q phantom --surface "$d/ends/surface.vtp" --generations 4 --seed 5 --stub-share 0.5 \
    --flat-end-share 0.4 --root-end bulbous
  "$exe" -q outlets "$d/ends/surface.vtp" -o "$d/ends/capped.vtp" --report "$d/ends/outlets.json"
  if [[ -d "$data/vmtk-aorta" ]]; then
    "$exe" -q outlets "$data/vmtk-aorta/aorta-surface.vtp" -o "$d/aorta/capped.vtp" --report "$d/aorta/outlets.json"
    "$exe" -q volume "$d/aorta/capped.vtp" -o "$d/aorta/volume"
    "$exe" -q outlets "$data/vmtk-aorta/aorta-surface-open-ends.stl" -o "$d/aorta-open/capped.vtp" \
      --report "$d/aorta-open/outlets.json"
  fi
}

echo "same-outputs: old $old"
cases "$old" "$work/old"
echo "same-outputs: new $new"
cases "$new" "$work/new"

python3 - "$work/old" "$work/new" <<'EOF'
import json, os, sys
old, new = sys.argv[1], sys.argv[2]
VOLATILE = ("timings_s", "digest", "peak_rss_bytes", "arbormesh_version")

def strip(x):
    if isinstance(x, dict):
        return {k: strip(v) for k, v in x.items() if k not in VOLATILE and not k.startswith("seconds")}
    if isinstance(x, list):
        return [strip(v) for v in x]
    return x

def flat(x, prefix=""):
    out = {}
    for k, v in x.items():
        key = prefix + k
        if isinstance(v, dict): out.update(flat(v, key + "."))
        else: out[key] = v
    return out

def files(root):
    return sorted(os.path.relpath(os.path.join(d, f), root) for d, _, fs in os.walk(root) for f in fs)

a, b = files(old), files(new)
bad = [f"only in one run: {f}" for f in sorted(set(a) ^ set(b))]
same = 0
for f in sorted(set(a) & set(b)):
    if f.endswith("report.html"):
        continue
    pa, pb = os.path.join(old, f), os.path.join(new, f)
    if f.endswith(".json"):
        # Paths name the run's own folder: the same once that is cut off.
        ja = json.loads(open(pa).read().replace(old, "<run>"))
        jb = json.loads(open(pb).read().replace(new, "<run>"))
        if f.endswith("report.json"):
            ca, cb = flat(ja.pop("config")), flat(jb.pop("config"))
            for k in sorted(set(ca) ^ set(cb)):
                print(f"  {f}: config key only in the {'old' if k in ca else 'new'} run: {k} = {json.dumps((ca if k in ca else cb)[k])}")
            for k in sorted(set(ca) & set(cb)):
                if ca[k] != cb[k]:
                    bad.append(f"{f}: config {k}: {ca[k]} != {cb[k]}")
        if strip(ja) != strip(jb):
            bad.append(f"differs (beyond timings): {f}")
            continue
    elif open(pa, "rb").read() != open(pb, "rb").read():
        bad.append(f"differs: {f}")
        continue
    same += 1
print(f"same-outputs: {same} files the same", end="")
print("" if not bad else f", {len(bad)} differences:")
for line in bad: print("  " + line)
sys.exit(1 if bad else 0)
EOF
