# Snakemake profile for a Slurm cluster, through Snakemake's Slurm executor
# plugin (snakemake-executor-plugin-slurm, installed by
# scripts/setup-workflow.sh):
#
#   snakemake -s workflow/Snakefile --profile workflow/profiles/slurm \
#       --config shards=20
#
# Every shard is one Slurm job of `threads` cores (workflow/config.yaml).
# Set the account and the partition of your cluster here, or on the command
# line: --default-resources slurm_account=ACCOUNT slurm_partition=PARTITION.
executor: slurm
jobs: 50
latency-wait: 60
rerun-incomplete: true
printshellcmds: true
default-resources:
  # slurm_account: ACCOUNT
  # slurm_partition: PARTITION
  runtime: 120
  mem_mb: 4000
