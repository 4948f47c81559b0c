#!/usr/bin/env bash
# A Slurm job array that runs `godhs bench search` in 8 shards, one house subset per task.
# Submit from the repository root, after `cargo build --release -p godhs`, with the data where
# every node can read it:
#   sbatch examples/jobs/slurm-bench-search.sh
# then join the shards once every task has finished:
#   target/release/godhs bench merge bench-results/val-shard-* --out bench-results/val
#SBATCH --job-name=godhs-bench
#SBATCH --array=1-8
#SBATCH --cpus-per-task=4
#SBATCH --mem=2G
#SBATCH --time=01:00:00
#SBATCH --output=bench-results/slurm-%A-%a.log
set -euo pipefail
n="${SLURM_ARRAY_TASK_COUNT:-8}"
k="${SLURM_ARRAY_TASK_ID:?run this as a Slurm array task}"
target/release/godhs bench search \
  --houses ../shared/data/procthor/houses-val.jsonl \
  --assets ../shared/data/procthor/asset-database.json \
  --strategies godhs,coverage,random,oracle,flat,godhs-plus \
  --threads "${SLURM_CPUS_PER_TASK:-4}" \
  --shard "$k/$n" --out "bench-results/val-shard-$k" > /dev/null
