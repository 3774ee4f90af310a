#!/usr/bin/env bash
# One thesis episode (60060 steps, n = 30) in PyElastica and in softrod, on this machine, one
# after the other; prints the times and the ratios, for softrod's default build (fused
# multiply-add kernels) and for the feature `pyelastica-bits` (PyElastica's arithmetic, its
# bits; the same 1e-8 m validation gate). Needs `pip install pyelastica==0.3.3.post2`.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet --example time_episode
cargo build --release --quiet --features pyelastica-bits --example time_episode --target-dir target/pyelastica-bits
py=$(python3 validation/reference/time_pyelastica.py --reps 3)
echo "$py"
rs=$(target/release/examples/time_episode --reps 5)
echo "$rs"
rb=$(target/pyelastica-bits/release/examples/time_episode --reps 5)
echo "$rb" | sed 's/^softrod_/softrod_pyelastica_bits_/'
p=$(echo "$py" | sed -n 's/^pyelastica_episode_s=//p')
s=$(echo "$rs" | sed -n 's/^softrod_episode_s=//p')
b=$(echo "$rb" | sed -n 's/^softrod_episode_s=//p')
python3 -c "print('date=' + __import__('datetime').date.today().isoformat()); print('ratio_pyelastica_over_softrod=%.1f' % ($p / $s)); print('ratio_pyelastica_over_softrod_pyelastica_bits=%.1f' % ($p / $b))"
