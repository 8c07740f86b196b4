# Slurm cluster through snakemake-executor-plugin-slurm (installed by environment.lock):
#   .venv/bin/snakemake --profile profiles/slurm
# Each job is one Slurm job; the rules' own `threads` and `resources` (mem_mb, runtime
# in minutes) size it. Set your account and partition below (or with
# --default-resources slurm_account=... slurm_partition=...).
executor: slurm
jobs: 50
latency-wait: 60
rerun-incomplete: true
default-resources:
  slurm_account: "your_account"
  slurm_partition: "your_partition"
  mem_mb: 2000
  runtime: 30
set-resources:
  extract_features:
    mem_mb: 4000
    runtime: 60
  fit_cells:
    mem_mb: 4000
    runtime: 60
