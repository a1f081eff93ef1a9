#!/usr/bin/env bash
# A campaign on a Slurm cluster: one array task per shard, then one merge that waits for them.
# The shards share nothing but the campaign file: task I runs the runs K with K mod N = I and
# writes its own directory; `detumble merge` checks that they are shards of one campaign (by
# its hash) with every run exactly once, and writes the table the unsharded campaign gives.
#
#   sbatch --array=0-15 deploy/slurm_sweep.sh campaigns/robustness_planar.toml /scratch/$USER/robust
#   # when the array is done (or submit the merge with --dependency=afterok:<array job id>):
#   MERGE=1 sbatch deploy/slurm_sweep.sh campaigns/robustness_planar.toml /scratch/$USER/robust
#
# Needs `detumble` on PATH of the compute nodes (cargo install --path crates/detumble-cli) and
# the campaign, its scenario and the models on a shared file system.
#SBATCH --job-name=detumble-sweep
#SBATCH --cpus-per-task=4
#SBATCH --time=01:00:00
#SBATCH --output=%x-%A_%a.out
set -euo pipefail

campaign=${1:?usage: slurm_sweep.sh CAMPAIGN.toml OUT_DIR}
out=${2:?usage: slurm_sweep.sh CAMPAIGN.toml OUT_DIR}

if [ "${MERGE:-0}" = 1 ]; then
    # Every shard directory the array wrote, in index order.
    mapfile -t shards < <(find "$out" -maxdepth 1 -type d -name 'shard-*' | sort -V)
    exec detumble merge "${shards[@]}" --out "$out/merged" --quiet
fi

index=${SLURM_ARRAY_TASK_ID:?run as an array job (sbatch --array=0-N)}
# The array's size: SLURM_ARRAY_TASK_COUNT where Slurm sets it, else max - min + 1.
count=${SLURM_ARRAY_TASK_COUNT:-$((SLURM_ARRAY_TASK_MAX - SLURM_ARRAY_TASK_MIN + 1))}
# Exit 3 (a run invalid) still wrote every row: the shard is done, the merge runs and reports
# it with its own exit 3; anything else is the task's failure.
status=0
detumble sweep "$campaign" --shard "$index/$count" --jobs "${SLURM_CPUS_PER_TASK:-1}" \
    --out "$out/shard-$index" --quiet || status=$?
if [ "$status" = 3 ]; then status=0; fi
exit "$status"
