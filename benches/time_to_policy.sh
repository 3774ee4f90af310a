#!/usr/bin/env bash
# The time from `softrod train` to run 4's policy within 0.3 mm, against the machine: for each
# seed, 30 thesis episodes in PyElastica 0.3.3 (validation/reference/time_pyelastica.py --reps 30,
# one core, as PyElastica runs), then `softrod train --config configs/ppo_fast.yaml` with that
# seed (2 cores), the final deterministic policy evaluated with `softrod eval`. One after the
# other, so both see the same machine. Needs `pip install pyelastica==0.3.3.post2`.
#
#     benches/time_to_policy.sh [SEEDS...]        # default: 400 401 402 403 404
#
# Prints one row per seed: PyElastica's 30 episodes (s), softrod's wall time, its rollout and
# update times (s), the final tip error (mm), and the ratio; then the medians.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet --bin softrod
py=${PYTHON:-python3}
seeds=("$@")
[ ${#seeds[@]} -eq 0 ] && seeds=(400 401 402 403 404)
out=$(mktemp -d)
echo "seed | PyElastica, 30 episodes (s) | softrod train (s) | rollouts (s) | updates (s) | final tip error (mm) | PyElastica / softrod"
for seed in "${seeds[@]}"; do
  pe=$("$py" validation/reference/time_pyelastica.py --reps 30 | sed -n 's/^runs_s=//p' | tr ',' '\n' | awk '{s += $1} END {printf "%.1f", s}')
  start=$(date +%s.%N)
  line=$(target/release/softrod train --config configs/ppo_fast.yaml --set ppo.seed="$seed" --set train.checkpoint_every=0 --out "$out/seed$seed" 2>/dev/null | tail -1)
  end=$(date +%s.%N)
  tip=$(target/release/softrod eval --checkpoint "$out/seed$seed/final.ckpt" 2>/dev/null | sed -n "s/^final tip error: \([0-9.e+-]*\) mm.*/\1/p")
  ro=$(echo "$line" | sed -n 's/.*rollouts \([0-9.]*\) s.*/\1/p')
  up=$(echo "$line" | sed -n 's/.*updates \([0-9.]*\) s.*/\1/p')
  python3 -c "w = $end - $start; print('$seed | $pe | %.1f | $ro | $up | $tip | %.2f' % (w, $pe / w))"
done | tee "$out/rows.txt"
python3 - "$out/rows.txt" <<'PY'
import statistics, sys
rows = [l.split(" | ") for l in open(sys.argv[1])]
med = lambda k: statistics.median(float(r[k]) for r in rows)
print("median | %.1f | %.1f | %.1f | %.1f | | %.2f" % (med(1), med(2), med(3), med(4), med(6)))
PY
rm -rf "$out"
