#!/usr/bin/env bash
# One shard of the class per array task: task K of N grades the K-th of N stable slices.
#
#   sbatch --array=1-N scripts/slurm/grade_shard.sbatch SUBMISSIONS RESULTS
#
# or scripts/slurm/submit.sh SUBMISSIONS RESULTS N, which queues the merge after the array.
# A task that is preempted and requeued grades only the students its shard has no result for.
#SBATCH --job-name=rlcourse-grade
#SBATCH --cpus-per-task=4
#SBATCH --mem-per-cpu=3G
#SBATCH --time=12:00:00
#SBATCH --requeue
#SBATCH --output=rlcourse-grade-%A_%a.out
set -euo pipefail

submissions=${1:?usage: sbatch --array=1-N grade_shard.sbatch SUBMISSIONS RESULTS}
results=${2:?usage: sbatch --array=1-N grade_shard.sbatch SUBMISSIONS RESULTS}
task=${SLURM_ARRAY_TASK_ID:?run this as a job array: sbatch --array=1-N}
n=${SLURM_ARRAY_TASK_COUNT:?run this as a job array: sbatch --array=1-N}
k=$((task - ${SLURM_ARRAY_TASK_MIN:-1} + 1))  # 1..N, whether the array counts from 0 or 1
autograder=${AUTOGRADER:-autograder}

"$autograder" grade-class "$submissions" --out "$results/shard-$k" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" --shard "$k/$n"
