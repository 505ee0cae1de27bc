#!/usr/bin/env bash
# Queue the grading of a class on N Slurm array tasks, and the merge after them:
#
#   scripts/slurm/submit.sh SUBMISSIONS RESULTS N
#
# SUBMISSIONS/<student>/<notebooks> and RESULTS must be on a file system every node sees.
set -euo pipefail

submissions=${1:?usage: submit.sh SUBMISSIONS RESULTS N}
results=${2:?usage: submit.sh SUBMISSIONS RESULTS N}
n=${3:?usage: submit.sh SUBMISSIONS RESULTS N}
here=$(cd "$(dirname "$0")" && pwd)

array=$(sbatch --parsable --array="1-$n" "$here/grade_shard.sbatch" "$submissions" "$results")
array=${array%%;*}
merge=$(sbatch --parsable --dependency="afterok:$array" "$here/merge.sbatch" "$results" "$n")
echo "grading: job array $array ($n tasks); merge: job ${merge%%;*} → $results/grades.csv"
