#!/usr/bin/env bash
# Combine the N shards' results into RESULTS/grades.csv, once every array task is done:
#
#   sbatch --dependency=afterok:ARRAY_JOB_ID scripts/slurm/merge.sbatch RESULTS N
#SBATCH --job-name=rlcourse-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
#SBATCH --output=rlcourse-merge-%j.out
set -euo pipefail

results=${1:?usage: sbatch merge.sbatch RESULTS N}
n=${2:?usage: sbatch merge.sbatch RESULTS N}
autograder=${AUTOGRADER:-autograder}

shards=()
for k in $(seq 1 "$n"); do
  shards+=("$results/shard-$k")
done
"$autograder" merge "${shards[@]}" --out "$results"
