#!/bin/bash
# End-to-end checks against a real Slurm:
# - a small sweep run as a 3-task job array and merged gives exactly the CSV of the unsharded run;
# - a small multi-fidelity search with --cluster slurm (its full-model runs as job arrays) ends
#   with exactly the search state of the same search run here on one thread, and again when
#   resumed after losing its state and one task's outcome (a requeued search).
# Usage: scripts/slurm/ci-test.sh MAGSWIM_BINARY
set -euo pipefail
bin=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
repo=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d)
chmod 0755 "$work"  # munged needs every directory on its socket path searchable
trap '"$repo/scripts/slurm/localhost.sh" down "$work/slurm"; rm -rf "$work" || echo "warning: could not remove $work" >&2' EXIT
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

# The multi-fidelity search: a coarse full model and a small budget (it ends unconfirmed,
# exit 1, after 6 full-model runs in 3 batches), over the default three variables (the
# carangiform without its design file's [optimize] table).
sed '/^\[optimize\]/,$d' "$repo/designs/carangiform.toml" > "$work/carangiform.toml"
search() {
  "$bin" optimize "$work/carangiform.toml" --budget 10 --starts 2 --searches 1 \
    --full-budget 8 --cycles 2 --stability-axes none --set full.element_size_over_l=0.15 \
    --set full.steps_per_cycle=40 "$@" >/dev/null 2>&1 || true
}
RAYON_NUM_THREADS=1 search --out "$work/mf-local"
search --out "$work/mf-slurm" --cluster slurm --slurm-cpus 1
same() {
  if cmp -s "$work/mf-local/multifidelity.json" "$work/mf-slurm/multifidelity.json"; then
    echo "slurm multi-fidelity search ($1): state identical to the local run ($(ls -d "$work"/mf-slurm/slurm/batch-* | wc -l) job arrays)"
  else
    echo "slurm multi-fidelity search ($1): state differs from the local run" >&2
    diff "$work/mf-local/multifidelity.json" "$work/mf-slurm/multifidelity.json" | head -20 >&2
    exit 1
  fi
}
same "first run"
rm "$work/mf-slurm/multifidelity.json" "$work/mf-slurm/slurm/batch-2/outcome-1.json"
search --out "$work/mf-slurm" --cluster slurm --slurm-cpus 1 --resume
test -f "$work/mf-slurm/slurm/batch-2/outcome-1.json"
same "resumed"
