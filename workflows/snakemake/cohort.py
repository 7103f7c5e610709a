"""Helpers of the arbormesh Snakefile: finding the scans of a cohort, estimating what a
scan's job needs (memory, time) from the image size, and writing cohort.csv/cohort.html.

Python 3 standard library only (Debian 12's snakemake runs on the system Python).
"""

import csv
import gzip
import html
import io
import json
import math
import os
import re
import struct

# File endings taken as images (lower case); a folder is a scan when it holds DICOM files.
IMAGE_SUFFIXES = (".nii.gz", ".nii", ".nrrd", ".mha", ".mhd")

CSV_COLUMNS = ["scan", "status", "outlets", "tets", "seconds"]
STATUS_NAME = "scan-status.json"


def is_dicom_file(path):
    """True when the file has the DICOM preamble ('DICM' at byte 128)."""
    try:
        with open(path, "rb") as f:
            head = f.read(132)
        return len(head) == 132 and head[128:132] == b"DICM"
    except OSError:
        return False


def is_dicom_folder(path, probe=20):
    """True when one of the first `probe` files (by name) of the folder is DICOM."""
    try:
        names = sorted(os.listdir(path))
    except OSError:
        return False
    files = [os.path.join(path, n) for n in names if os.path.isfile(os.path.join(path, n))]
    return any(is_dicom_file(f) for f in files[:probe])


def scan_name(entry):
    """The scan name of a file or folder name: the name without its image ending."""
    low = entry.lower()
    for suffix in IMAGE_SUFFIXES:
        if low.endswith(suffix):
            return entry[: len(entry) - len(suffix)]
    return entry


def discover_scans(scans_dir, exclude=()):
    """{scan name: absolute path} for every image file and DICOM series folder directly
    in scans_dir (not recursive). `exclude`: folders to skip (e.g. the results folder when
    it lies inside scans_dir). Raises ValueError naming the folder when it does not exist,
    holds no scan, or two entries give the same scan name."""
    root = os.path.abspath(scans_dir)
    if not os.path.isdir(root):
        raise ValueError(f"scans={scans_dir}: no such folder")
    skip = {os.path.realpath(e) for e in exclude}
    scans, origin = {}, {}
    for entry in sorted(os.listdir(root)):
        if entry.startswith("."):
            continue
        path = os.path.join(root, entry)
        if os.path.realpath(path) in skip:
            continue
        if os.path.isfile(path):
            if not entry.lower().endswith(IMAGE_SUFFIXES):
                continue
        elif os.path.isdir(path):
            if not is_dicom_folder(path):
                continue
        else:
            continue
        name = scan_name(entry)
        if not re.fullmatch(r"[A-Za-z0-9._+-]+", name):
            raise ValueError(f"scans={scans_dir}: '{entry}': a scan name may hold only letters, digits and . _ + -")
        if name in scans:
            raise ValueError(f"scans={scans_dir}: '{origin[name]}' and '{entry}' both give the scan name '{name}'")
        scans[name], origin[name] = path, entry
    if not scans:
        raise ValueError(
            f"scans={scans_dir}: no images (*.nii.gz, *.nii, *.nrrd, *.mha, *.mhd or DICOM series folders)")
    return scans


def _nifti_voxels(head):
    for endian in "<>":
        if len(head) >= 348 and struct.unpack(endian + "i", head[0:4])[0] == 348:
            dim = struct.unpack(endian + "8h", head[40:56])
            return math.prod(max(1, d) for d in dim[1 : 1 + max(1, min(7, dim[0]))])
        if len(head) >= 540 and struct.unpack(endian + "i", head[0:4])[0] == 540:
            dim = struct.unpack(endian + "8q", head[16:80])
            return math.prod(max(1, d) for d in dim[1 : 1 + max(1, min(7, dim[0]))])
    return None


def _text_header_voxels(path, key_pattern):
    with open(path, "rb") as f:
        head = f.read(65536).decode("latin-1")
    for line in head.splitlines():
        m = re.match(key_pattern, line.strip(), re.IGNORECASE)
        if m:
            return math.prod(int(x) for x in m.group(1).split())
    return None


def scan_voxels(path):
    """Number of voxels of a scan, from the image header (NIfTI-1/2 also gzipped, NRRD,
    MetaImage); for a DICOM folder or an unreadable header, the bytes on disk / 2."""
    try:
        low = path.lower()
        if os.path.isdir(path):
            total = sum(os.path.getsize(os.path.join(path, n)) for n in os.listdir(path)
                        if os.path.isfile(os.path.join(path, n)))
            return max(1, total // 2)
        if low.endswith(".nii.gz"):
            with gzip.open(path, "rb") as f:
                n = _nifti_voxels(f.read(540))
        elif low.endswith(".nii"):
            with open(path, "rb") as f:
                n = _nifti_voxels(f.read(540))
        elif low.endswith(".nrrd"):
            n = _text_header_voxels(path, r"sizes:\s*([0-9 ]+)$")
        elif low.endswith((".mha", ".mhd")):
            n = _text_header_voxels(path, r"DimSize\s*=\s*([0-9 ]+)$")
        else:
            n = None
        if n:
            return int(n)
        return max(1, os.path.getsize(path) // 2)
    except (OSError, ValueError, EOFError, struct.error):
        return 1


# Job size from the image size. Measured on the 2-core development machine (README,
# "Cohorts"): peak memory 80-280 MB and 5-60 s for phantoms of 0.3-1.2 million voxels,
# 210 MB and 7 s for the vmtk aorta level set (2.1 million voxels). The estimate keeps a
# wide margin: the tetrahedra, not the voxels, set the cost, and a real scan's vessel
# fraction is unknown before segmenting.
MEM_MB_BASE = 1024          # MB for any scan
MEM_BYTES_PER_VOXEL = 64    # plus this per voxel
MINUTES_BASE = 10           # minutes for any scan
MINUTES_PER_MVOXEL = 2.0    # plus this per million voxels


def job_mem_mb(path):
    """Slurm --mem (MB) for a scan: MEM_MB_BASE + MEM_BYTES_PER_VOXEL per voxel."""
    return int(MEM_MB_BASE + math.ceil(scan_voxels(path) * MEM_BYTES_PER_VOXEL / 2**20))


def job_minutes(path):
    """Slurm --time (minutes) for a scan: MINUTES_BASE + MINUTES_PER_MVOXEL per million voxels."""
    return int(MINUTES_BASE + math.ceil(scan_voxels(path) / 1e6 * MINUTES_PER_MVOXEL))


def _write_atomic(path, text):
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "w", encoding="utf-8", newline="") as f:
        f.write(text)
    os.replace(tmp, path)


def read_status(path):
    """The scan-status.json a mesh job wrote, or a 'failed' record when it is unreadable."""
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        scan = os.path.basename(os.path.dirname(path))
        return {"scan": scan, "status": "failed", "error": f"{path}: unreadable status ({e})"}


def _cell(v, digits=None):
    if v is None:
        return ""
    if digits is not None and isinstance(v, (int, float)):
        return f"{v:.{digits}f}"
    return str(v)


def write_cohort(status_files, csv_path, html_path):
    """cohort.csv (scan,status,outlets,tets,seconds; one row per scan, sorted by scan)
    and cohort.html (the same with a thumbnail, key figures and the error of a failed
    scan, links to each report.html) from the scans' status files."""
    rows = sorted((read_status(p) for p in status_files), key=lambda r: r.get("scan", ""))
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for r in rows:
        w.writerow([r.get("scan", ""), r.get("status", "failed"), _cell(r.get("outlets")),
                    _cell(r.get("tets")), _cell(r.get("seconds"), 2)])
    _write_atomic(csv_path, out.getvalue())

    base = os.path.dirname(os.path.abspath(html_path))
    n_ok = sum(1 for r in rows if r.get("status") == "ok")
    e = html.escape
    h = ["<!DOCTYPE html>", '<html lang="en">', "<head>", '<meta charset="utf-8">',
         "<title>arbormesh cohort</title>",
         "<style>body{font-family:sans-serif;margin:1.5em;color:#222}table{border-collapse:collapse}"
         "th,td{border:1px solid #ccc;padding:4px 8px;text-align:left;vertical-align:middle}th{background:#f0f0f0}"
         "td{font-variant-numeric:tabular-nums}.ok{color:#070;font-weight:bold}.failed{color:#b00;font-weight:bold}"
         "img{width:240px;border:1px solid #ddd}.err{color:#b00;max-width:40em}</style>",
         "</head>", "<body>", "<h1>arbormesh cohort</h1>",
         f"<p>{len(rows)} scans: {n_ok} ok, {len(rows) - n_ok} failed. The same figures: "
         '<a href="cohort.csv">cohort.csv</a>.</p>',
         '<table class="cohort">',
         "<tr><th>scan</th><th>picture</th><th>status</th><th>outlets</th><th>tetrahedra</th>"
         "<th>smallest dihedral (&#176;)</th><th>surface triangles</th><th>seconds</th><th>notes</th></tr>"]
    for r in rows:
        scan = r.get("scan", "")
        status = r.get("status", "failed")
        folder = os.path.join(base, scan)
        rel = lambda name: e(f"{scan}/{name}")  # noqa: E731 - relative links keep the folder movable
        pic = ""
        if os.path.exists(os.path.join(folder, "report-surface.png")):
            pic = f'<img src="{rel("report-surface.png")}" alt="{e(scan)}">'
        if os.path.exists(os.path.join(folder, "report.html")):
            pic = f'<a href="{rel("report.html")}">{pic or "report"}</a>'
        notes = ""
        if status != "ok":
            notes = f'<span class="err">{e(str(r.get("error", "")))}</span>'
            if os.path.exists(os.path.join(folder, "arbormesh.log")):
                notes += f' (<a href="{rel("arbormesh.log")}">log</a>)'
        elif r.get("warnings"):
            notes = f"{len(r['warnings'])} warning(s): " + e("; ".join(str(x) for x in r["warnings"][:3]))
        h.append(f'<tr id="scan-{e(scan)}"><td>{e(scan)}</td><td>{pic}</td><td class="{e(status)}">{e(status)}</td>'
                 f"<td>{_cell(r.get('outlets'))}</td><td>{_cell(r.get('tets'))}</td>"
                 f"<td>{_cell(r.get('min_dihedral_deg'), 2)}</td><td>{_cell(r.get('triangles'))}</td>"
                 f"<td>{_cell(r.get('seconds'), 1)}</td><td>{notes}</td></tr>")
    h += ["</table>", "</body>", "</html>", ""]
    _write_atomic(html_path, "\n".join(h))
