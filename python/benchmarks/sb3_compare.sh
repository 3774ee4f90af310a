#!/usr/bin/env bash
# SB3's PPO against softrod's own PPO on the same MDP, seeds 0-4 each (report/sb3_vs_softrod.md):
#   run 4 and run 1B with the thesis recipe (SB3 defaults, n_steps 60, the run's batch size),
#   run 1B and run 4 with softrod's tuned recipe (configs/ppo_tuned.yaml; in SB3 terms in sb3_ppo.py).
# Every run uses one thread; JOBS run at a time (default 2). Needs a venv with the package and
# stable-baselines3: `pip install "./python[sb3]"`; PYTHON names its interpreter.
#   python/benchmarks/sb3_compare.sh OUT [CELLS]   (CELLS default: "4:thesis 1B:thesis 1B:tuned 4:tuned")
# then: $PYTHON python/benchmarks/compare_report.py OUT
# Time on 2 cores (2026-12-17): an SB3 run-4 thesis run takes ~35 min, a softrod one ~7 min.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=$1; cells=${2:-"4:thesis 1B:thesis 1B:tuned 4:tuned"}
py=${PYTHON:-python3}
mkdir -p "$out"
cargo build --release --quiet
cp target/release/softrod "$out/softrod-bin"
jobs=()
for cell in $cells; do
  run=${cell%%:*}; recipe=${cell##*:}
  for s in 0 1 2 3 4; do
    jobs+=("sb3 $run $recipe $s")
  done
  jobs+=("softrod $run $recipe")
done
one() {
  set -- $1
  if [ "$1" = sb3 ]; then
    "$py" python/benchmarks/sb3_ppo.py --run "$2" --recipe "$3" --seed "$4" --out "$out/sb3_run$2_$3/seed$4" > "$out/sb3_run$2_$3_$4.log" 2>&1
  else
    local sets=()
    case "$2" in
      4) sets+=(--set env.reward.scenario=3 --set "env.target.position=[0.0592,0.0,0.0783]" --set ppo.total_timesteps=360000) ;;
      1B) sets+=(--set env.reward.scenario=3 --set "env.target.position=[0.0592,0.0,0.0783]" --set ppo.total_timesteps=90000) ;;
    esac
    if [ "$3" = tuned ]; then sets=(--config configs/ppo_tuned.yaml "${sets[@]}"); else sets=(--config configs/thesis.yaml "${sets[@]}"); fi
    [ "$2" = 4 ] && [ "$3" = thesis ] && sets+=(--set ppo.batch_size=15)
    RAYON_NUM_THREADS=1 SOFTROD_BIN="$out/softrod-bin" JOBS=1 scripts/sweep.sh "$out/softrod_run$2_$3" "0 1 2 3 4" "${sets[@]}"
  fi
}
export -f one; export out py
printf '%s\n' "${jobs[@]}" | xargs -P "${JOBS:-2}" -I{} bash -c 'one "{}"'
