#!/usr/bin/env bash
# Training throughput, the number a user feels, on this machine: environment steps/s (one
# control step = 1000 simulation steps) of the VecEnv with random actions, and PPO training
# episodes/s of `softrod train` for the thesis run-4 recipe (1 env, minibatch 15) and the tuned
# recipe (configs/ppo_tuned.yaml, 4 envs), each on 1 and 2 threads (RAYON_NUM_THREADS).
# Prints a markdown table. Usage: benches/throughput.sh [EPISODES, default 240]
set -euo pipefail
cd "$(dirname "$0")/.."
episodes=${1:-240}
cargo build --release --quiet --bin softrod --example vec_env_scaling
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
echo "date=$(date -u +%FT%TZ) cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs) episodes=$episodes"
echo
echo "| what | 1 thread | 2 threads |"
echo "|---|---|---|"
# VecEnv: ms per VecEnv step -> env steps/s (n envs per VecEnv step), loop inside the pool.
target/release/examples/vec_env_scaling --rounds 3 | awk -F' [|] ' '/^[0-9]/ {
  n = $1; split($2, a, " "); split($4, b, " ");
  printf "| VecEnv, %d envs, random actions: env steps/s | %.0f | %.0f |\n", n, n * 1000 / a[1], n * 1000 / b[1] }'
train() { # recipe-name threads args...
  local name=$1 threads=$2; shift 2
  local t0 t1
  t0=$(date +%s.%N)
  RAYON_NUM_THREADS=$threads target/release/softrod train --out "$out/$name-$threads" \
    --set ppo.total_timesteps=$((60 * episodes)) --set train.checkpoint_every=0 "$@" >/dev/null 2>&1
  t1=$(date +%s.%N)
  python3 -c "print('%.2f' % ($episodes / ($t1 - $t0)))"
}
for recipe in thesis tuned; do
  if [ $recipe = thesis ]; then args=(--config configs/thesis.yaml --set ppo.batch_size=15); label="PPO, thesis run-4 recipe (1 env, minibatch 15)"
  else args=(--config configs/ppo_tuned.yaml); label="PPO, tuned recipe (4 envs, minibatch 60)"; fi
  e1=$(train $recipe 1 "${args[@]}")
  e2=$(train $recipe 2 "${args[@]}")
  python3 -c "print('| $label: training episodes/s (env steps/s) | %s (%.0f) | %s (%.0f) |' % ('$e1', 60 * $e1, '$e2', 60 * $e2))"
done
