#!/bin/bash
# Runs the main commands on both models into OUTDIR, for comparing two builds numerically with
# scripts/regress/compare.py (a refactoring must leave every number unchanged). About 4 minutes on 2 cores.
# Usage: scripts/regress/run.sh MAGSWIM_BINARY OUTDIR
B=$1; O=$2; mkdir -p $O; cd "$(dirname "$0")/../.."
set -x  # each command and its time go to stderr
time $B reproduce --out $O/reproduce > $O/reproduce.log 2>&1
time $B optimize --out $O/opt --json > $O/opt.json 2> $O/opt.err
time $B optimize --out $O/optv --verify full --budget 60 --starts 10 --json > $O/optv.json 2> $O/optv.err
time $B verify designs/carangiform.toml designs/drag-induced.toml designs/field-induced.toml --cycles 2 --json > $O/verify.json 2> $O/verify.err
time $B verify $O/reproduce/carangiform/mn_fn --top 2 --json > $O/verify_sweep.json 2> $O/verify_sweep.err
time $B stability designs/carangiform.toml --model full --angles 0,45 --axes y --cycles 2 --json > $O/stab_full.json 2> $O/stab_full.err
time $B simulate designs/finger-shaped.toml --model full --cycles 1 --json --out $O/sim_full --flow 5 > $O/sim_full.json 2> $O/sim_full.err
time $B deform designs/carangiform.toml --model full --field-mt 5 --angle 90 --json > $O/deform_full.json
time $B deform designs/carangiform.toml --field-mt 5 --angle 90 --json > $O/deform_rod.json
time $B flow designs/carangiform.toml --model full --cycles 1 --frames 2 --resolution 9 --out $O/flow --json > $O/flow.json
time $B resistance designs/carangiform.toml --compare --json > $O/resist.json
time $B export designs/carangiform.toml --out $O/export --cycles 2 > $O/export.log
echo ALLDONE
