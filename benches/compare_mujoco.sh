#!/usr/bin/env bash
# The MuJoCo anchor: the thesis rod (L = 0.1 m, r = 9 mm, E = 50 kPa, G = E/3, rho = 1040.6 kg/m^3,
# 30 segments, clamped, no gravity) under a 5 mN transverse tip force switched on at t = 0, in
# softrod (examples/probes/cable_anchor.rs) and in MuJoCo (benches/mujoco_cable.py: its 1-D flex cable
# and a chain of spring-hinged bodies, the first segment clamped as softrod clamps its first
# element). For each code and integrator: the largest time step at which the run is stable and
# the final tip within 1 % of the converged (smallest-dt) tip, the largest at which the whole
# trajectory (every 0.1 s) is within 1 %, the wall time per simulated second at each, and the
# static tip deviation between the models. Needs `pip install mujoco`. Prints a markdown table.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-target/compare_mujoco}
mkdir -p "$out"
cargo build --release --quiet --example cable_anchor
target/release/examples/cable_anchor --json "$out/softrod.json" > "$out/softrod.txt"
python3 benches/mujoco_cable.py --clamp firstedge \
  --dts 1e-5,2e-5,5e-5,1e-4,2e-4,5e-4,1e-3,2e-3,5e-3,1e-2,2e-2,5e-2,0.1,0.2,0.5 \
  --json "$out/mujoco.json" > "$out/mujoco.txt"
python3 - "$out" <<'PY'
import json, math, sys
out = sys.argv[1]
s = json.load(open(out + "/softrod.json"))
m = json.load(open(out + "/mujoco.json"))
print("date: %s; MuJoCo %s; softrod %s (%s kernels, %s arithmetic)" % (
    __import__("datetime").date.today(), m["mujoco_version"], s["version"], s["kernels"], s["arithmetic"]))
print()
print("| code / model | integrator | largest dt, final tip within 1 % | wall s per simulated s | largest dt, trajectory within 1 % | wall s per simulated s |")
print("|---|---|---|---|---|---|")
rows = [r for r in s["rows"] if r["stable"]]
traj = [r for r in rows if r["relative_trajectory_error"] <= 0.01]
print("| softrod (Cosserat rod) | position Verlet | %.3g s | %.3g | %.3g s | %.3g |" % (
    s["largest_passing_dt"], s["largest_passing_wall_s_per_sim_s"], traj[-1]["dt"], traj[-1]["wall_s_per_sim_s"]))
by = {}
for r in m["rows"]:
    by.setdefault((r["model"], r["integrator"]), []).append(r)
names = {"flex": "MuJoCo flex cable", "chain": "MuJoCo hinge chain"}
for (model, integ), rs in by.items():
    ok = [r for r in rs if r.get("passes")]
    ok_t = [r for r in ok if r.get("traj_err") is not None and r["traj_err"] <= 0.01]
    if not ok:
        print("| %s | %s | none | - | none | - |" % (names.get(model, model), integ))
        continue
    a, b = max(ok, key=lambda r: r["dt"]), (max(ok_t, key=lambda r: r["dt"]) if ok_t else None)
    print("| %s | %s | %.3g s | %.3g | %s | %s |" % (names.get(model, model), integ, a["dt"], a["wall_per_sim_s"],
          "%.3g s" % b["dt"] if b else "none", "%.3g" % b["wall_per_sim_s"] if b else "-"))
print()
ts = s["converged_tip"]
for key, tip in m["converged"].items():
    t = tip["tip"] if isinstance(tip, dict) else tip
    d = math.dist(ts, t)
    print("static tip, softrod - %s: %.4e m (%.2f %% of softrod's deflection %.4e m)" % (key, d, 100 * d / math.dist(ts, [0, 0, 0.1]), math.dist(ts, [0, 0, 0.1])))
PY
