#!/usr/bin/env bash
# Thesis PPO run 4 (scenario 3, target [0.0592, 0, 0.0783], batch 15, 6000 episodes) for several
# seeds, one `softrod train` + `softrod eval` each (the same config as `reproduce_thesis --only 4`,
# which runs seeds 0..K-1 with --seeds K), then a markdown summary of the deterministic policies'
# final tip errors. Usage: scripts/run4_seeds.sh OUT_DIR SEED... (about 6-9 min per seed per core;
# JOBS seeds run at a time, default one per core). `--summary-only OUT_DIR` rewrites the summary.
# SOFTROD_BIN=path uses a fixed binary (so rebuilding the tree mid-sweep cannot change the runs).
set -euo pipefail
cd "$(dirname "$0")/.."
summary_only=0
if [ "${1:-}" = "--summary-only" ]; then summary_only=1; shift; fi
out=$1; shift
mkdir -p "$out"
if [ $summary_only = 0 ]; then
  bin=${SOFTROD_BIN:-target/release/softrod}
  [ -n "${SOFTROD_BIN:-}" ] || cargo build --release --quiet --bin softrod
  run_seed() {
    local s=$1 start
    start=$(date +%s)
    "$bin" train --out "$out/run4_seed$s" --set env.reward.scenario=3 \
      --set "env.target.position=[0.0592, 0.0, 0.0783]" --set ppo.batch_size=15 \
      --set ppo.total_timesteps=360000 --set ppo.seed=$s --set train.checkpoint_every=0 > "$out/log_$s.txt" 2>&1
    "$bin" eval --checkpoint "$out/run4_seed$s/final.ckpt" >> "$out/log_$s.txt" 2>&1
    echo "wall_s=$(( $(date +%s) - start ))" >> "$out/log_$s.txt"
    grep -h "final tip error" "$out/log_$s.txt" | sed "s/^/seed $s: /"
  }
  export -f run_seed
  export bin out
  # JOBS seeds at a time (default: one per core); each run is single-threaded and deterministic.
  printf '%s\n' "$@" | xargs -P "${JOBS:-$(nproc)}" -I{} bash -c 'run_seed {}'
fi
python3 - "$out" <<'PY'
import csv, glob, os, re, statistics, sys
out = sys.argv[1]
rows = []
for log in sorted(glob.glob(os.path.join(out, "log_*.txt")), key=lambda p: int(re.findall(r"\d+", os.path.basename(p))[0])):
    seed = int(re.findall(r"\d+", os.path.basename(log))[0])
    text = open(log, errors="replace").read()
    tip = re.search(r"final tip error: ([0-9.]+) mm", text)
    ret = re.search(r"return: (-?[0-9.]+)", text)
    last_s = re.search(r"mean tip error over the last second: ([0-9.]+) mm", text)
    if not tip:
        continue
    curve = os.path.join(out, f"run4_seed{seed}", "learning_curve.csv")
    if os.path.exists(curve):
        r = [float(x["return"]) for x in csv.DictReader(open(curve))]
        mean100 = sum(r[-100:]) / 100
    else:  # the curve was not kept: the training log's last line has the same mean
        mean100 = float(re.search(r"mean return \(last 100\) (-?[0-9.]+)", text).group(1))
    rows.append((seed, float(tip.group(1)), float(last_s.group(1)) if last_s else float("nan"), float(ret.group(1)), mean100))
tips = sorted(row[1] for row in rows)
with open(os.path.join(out, "SUMMARY.md"), "w") as f:
    f.write("# Thesis run 4 over seeds (deterministic policy after 6000 episodes)\n\n")
    f.write("Written by `scripts/run4_seeds.sh`. Thesis: 0.3 mm final tip error, mean return -1.13.\n\n")
    f.write("| seed | final tip error (mm) | mean tip error, last second (mm) | return of the policy | mean return, last 100 episodes |\n|---|---|---|---|---|\n")
    for seed, tip, last, ret, mean in rows:
        f.write(f"| {seed} | {tip:.2f} | {last:.2f} | {ret:.3f} | {mean:.3f} |\n".replace("| nan |", "| n/a |"))
    if tips:
        f.write(f"\n{len(tips)} seeds: median {statistics.median(tips):.2f} mm, min {tips[0]:.2f} mm, max {tips[-1]:.2f} mm; "
                f"{sum(t <= 0.3 for t in tips)} of {len(tips)} within 0.3 mm, {sum(t <= 1.3 for t in tips)} within 1.3 mm (scenario 3's bonus radius).\n")
print(open(os.path.join(out, "SUMMARY.md")).read())
PY
