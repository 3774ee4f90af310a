#!/usr/bin/env bash
# One thesis episode (60060 steps, n = 30) in PyElastica and in softrod, on this machine, one
# after the other; prints both times and the ratio. Needs `pip install pyelastica==0.3.3.post2`.
set -euo pipefail
cd "$(dirname "$0")/.."
py=$(python3 validation/reference/time_pyelastica.py --reps 3)
echo "$py"
rs=$(cargo run --release --quiet --example time_episode -- --reps 5)
echo "$rs"
p=$(echo "$py" | sed -n 's/^pyelastica_episode_s=//p')
s=$(echo "$rs" | sed -n 's/^softrod_episode_s=//p')
python3 -c "print('date=' + __import__('datetime').date.today().isoformat()); print('ratio_pyelastica_over_softrod=%.1f' % ($p / $s))"
