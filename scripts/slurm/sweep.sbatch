#!/bin/bash
# A magswim sweep as a Slurm job array: task K of N runs shard K/N of the plan.
#
#   sbatch --array=0-$((N-1)) scripts/slurm/sweep.sbatch PLAN OUTDIR [magswim sweep options]
#   sbatch --dependency=afterok:<array job id> --wrap "magswim merge OUTDIR/shard-* --out OUTDIR/results.csv"
#
# Each task writes OUTDIR/shard-K and resumes it if the task is requeued. Set MAGSWIM to the
# binary's path if it is not on PATH. Keep N <= MaxArraySize (1001 by default).
#SBATCH --job-name=magswim-sweep
#SBATCH --cpus-per-task=2
#SBATCH --output=magswim-sweep-%A_%a.out
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: sbatch --array=0-(N-1) $0 PLAN OUTDIR [magswim sweep options]" >&2
  exit 2
fi
plan=$1
out=$2
shift 2
exec "${MAGSWIM:-magswim}" sweep "$plan" --shard slurm --resume \
  --out "$out/shard-${SLURM_ARRAY_TASK_ID}" --threads "${SLURM_CPUS_PER_TASK:-1}" "$@"
