#!/usr/bin/env bash
# One training recipe over several seeds: `softrod train` + `softrod eval` per seed, JOBS at a time
# (default one per core), then one line per seed in OUT/results.tsv:
#   seed  final_tip_error_mm  return_of_policy  mean_return_last100  episodes  wall_s
# Usage: scripts/sweep.sh OUT "SEED..." [--set KEY=VALUE ...]   (the sets define the recipe)
# SOFTROD_BIN=path uses a fixed binary (so rebuilding the tree mid-sweep cannot change the runs).
set -euo pipefail
cd "$(dirname "$0")/.."
out=$1; seeds=$2; shift 2
mkdir -p "$out"
bin=${SOFTROD_BIN:-target/release/softrod}
printf '%s\n' "$@" > "$out/recipe.txt"
run_seed() {
  local s=$1 start log
  start=$(date +%s); log="$out/log_$s.txt"
  "$bin" train --out "$out/seed$s" "${sets[@]}" --set ppo.seed=$s --set train.checkpoint_every=0 > "$log" 2>&1 || { echo "seed $s: train failed" >&2; return 0; }
  "$bin" eval --checkpoint "$out/seed$s/final.ckpt" >> "$log" 2>&1 || { echo "seed $s: eval failed" >&2; return 0; }
  local tip ret mean eps
  tip=$(sed -n 's/.*final tip error: \([0-9.]*\) mm.*/\1/p' "$log" | tail -1)
  ret=$(sed -n 's/^return: \(-\?[0-9.]*\).*/\1/p' "$log" | tail -1)
  mean=$(python3 -c "import csv,sys; r=[float(x['return']) for x in csv.DictReader(open('$out/seed$s/learning_curve.csv'))]; print('%.4f %d' % (sum(r[-100:])/min(100,len(r)), len(r)))")
  printf '%s\t%s\t%s\t%s\t%s\n' "$s" "$tip" "$ret" "$mean" "$(( $(date +%s) - start ))" | tr ' ' '\t' >> "$out/results.tsv"
  # Progress: seeds done of the sweep, elapsed time and an ETA at the rate so far.
  local done total el
  done=$(wc -l < "$out/results.tsv"); total=$(wc -w <<< "$seeds"); el=$(( $(date +%s) - sweep_start ))
  echo "seed $s: $tip mm | $done/$total seeds | ${el} s elapsed, ETA $(( el * (total - done) / done )) s"
}
sets=("$@")
sweep_start=$(date +%s)
export -f run_seed; export bin out seeds sweep_start
# bash arrays do not export: pass the sets through a file
for s in $seeds; do echo "$s"; done | xargs -P "${JOBS:-$(nproc)}" -I{} bash -c 'mapfile -t sets < "$out/recipe.txt"; run_seed {}'
