#!/bin/bash
# End-to-end check against a real Slurm: a small sweep run as a 3-task job array and merged must
# give exactly the CSV of the unsharded run. Usage: scripts/slurm/ci-test.sh MAGSWIM_BINARY
set -euo pipefail
bin=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
repo=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d)
chmod 0755 "$work"  # munged needs every directory on its socket path searchable
trap '"$repo/scripts/slurm/localhost.sh" down "$work/slurm"; rm -rf "$work"' EXIT
plan=$repo/tests/data/sweep-small.toml
"$bin" sweep "$plan" --out "$work/whole" >/dev/null
"$repo/scripts/slurm/localhost.sh" up "$work/slurm"
export SLURM_CONF=$work/slurm/slurm.conf
cd "$work"
MAGSWIM=$bin sbatch --wait --array=0-2 --cpus-per-task=1 "$repo/scripts/slurm/sweep.sbatch" "$plan" "$work/array" >/dev/null
"$bin" merge "$work"/array/shard-* --out "$work/merged.csv"
if cmp -s "$work/merged.csv" "$work/whole/results.csv"; then
  echo "slurm array sweep: merged CSV identical to the unsharded run ($(($(wc -l < "$work/merged.csv") - 1)) points)"
else
  diff "$work/merged.csv" "$work/whole/results.csv" | head -20 >&2
  echo "slurm array sweep: merged CSV differs from the unsharded run" >&2
  exit 1
fi
