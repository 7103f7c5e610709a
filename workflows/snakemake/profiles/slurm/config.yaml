# Snakemake 7 profile: every scan of the arbormesh Snakefile becomes one Slurm job.
#   snakemake -s workflows/snakemake/Snakefile --profile workflows/snakemake/profiles/slurm \
#             --config scans=DIR results=OUT [template=W.yaml] [threads=T]
# Memory and time per job come from the scan's image size (the Snakefile's `resources`,
# computed in cohort.py: 1024 MB + 64 B per voxel, 10 min + 2 min per million voxels);
# override them with --set-resources mesh:mem_mb=MB mesh:runtime=MINUTES. Partition and
# account: export SBATCH_PARTITION / SBATCH_ACCOUNT (sbatch reads them), or add
# --partition=... to the line below. Slurm logs: OUT/slurm-logs/. The cohort table is
# made on the submitting machine (a local rule).
cluster: >-
  mkdir -p slurm-logs &&
  sbatch --parsable
  --job-name=arbormesh-{wildcards.scan}
  --cpus-per-task={threads}
  --mem={resources.mem_mb}
  --time={resources.runtime}
  --output=slurm-logs/{rule}-{wildcards.scan}-%j.log
# Asks Slurm how a job ended, so a job Slurm killed (time or memory limit, node failure)
# counts as failed instead of being waited for.
cluster-status: slurm-status.py
cluster-cancel: scancel
jobs: 100
keep-going: true
latency-wait: 60
max-status-checks-per-second: 2
printshellcmds: true
rerun-incomplete: true
