#!/usr/bin/env python3
"""Regenerate the PyElastica reference data of the softrod validation suite.

PyElastica 0.3.3.post2 is used as a library: it builds the rod, does the
time stepping, the fixed base and the damping.  The only model code in this
file is the thesis tip actuation (docs/model.md, "Pneumatic actuation") and the axial test
force, written as PyElastica forcing classes.

Usage (from the repository root):

    pip install pyelastica==0.3.3.post2
    python3 validation/reference/generate.py            # about 2-3 minutes
    python3 validation/reference/generate.py --long     # + three 60-200 s runs

Output goes to validation/reference/data/ (see README.md there).  If the
shared reference runs are found (../shared/reference/pyelastica next to the
repository, or --shared PATH), every reproduced run is compared with them and
the deviations are printed and stored in summary.json.
"""

import argparse
import json
import os
import platform
import sys
import time

import numpy as np
import numba
import elastica as ea
from elastica.timestepper import extend_stepper_interface
from importlib.metadata import version as _dist_version

PYELASTICA_VERSION = _dist_version("pyelastica")

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "data")
REPO = os.path.dirname(os.path.dirname(HERE))

# --------------------------------------------------------------------------
# Rod of the thesis
# --------------------------------------------------------------------------
LENGTH = 0.1  # m
RADIUS = 0.009  # m
AREA = np.pi * RADIUS**2

# The material constants are derived from two figures that the shared
# reference run printed for the rod it built (results.json, exp0_matrices),
# so that our rod is built from bit-identical inputs:
#   total_mass = rho * pi r^2 L   and   EA = E * pi r^2.
EXP0_TOTAL_MASS = 0.026479991215645825  # kg
EXP0_EA = 12.723450247038661  # N
YOUNGS_MODULUS = EXP0_EA / AREA  # -> 50000.0 Pa
DENSITY = EXP0_TOTAL_MASS / (AREA * LENGTH)  # -> 1040.5979 kg/m^3
SHEAR_MODULUS = YOUNGS_MODULUS / 3.0  # G = E / (2 (1 + 0.5))

# Pneumatic actuation (docs/model.md, "Pneumatic actuation")
DU = 1e-5  # N added per simulation step per unit command
FMAX = 0.6  # N, upper clamp of each actuator force
RAMP_RATE = 0.06  # N/s, = DU / dt at n = 30, a = 0.05 (1e-5 / 1.6667e-4)
AXIAL_45PA = 0.01145  # N, 45 Pa * pi r^2 rounded as in the thesis

BLOWUP_DISTANCE = 10.0 * LENGTH  # a node farther than this from the base = unstable


def time_step(n, a):
    """dt = a L / n (the thesis rule)."""
    return a * LENGTH / n


# --------------------------------------------------------------------------
# Forcing classes
# --------------------------------------------------------------------------
class ActuatorState:
    """Shared, mutable state of the four actuators.

    PyElastica instantiates forcing classes itself, so the forces live in this
    object, which the caller keeps and the forcing class updates.

    commands(step) -> sequence of four ints in {-1, 0, 1} (step counted from 1),
    or None for constant forces (`constant`, no rate limit).
    """

    def __init__(self, commands=None, constant=None, du=DU, fmax=FMAX):
        self.commands = commands
        self.du = du
        self.fmax = fmax
        # plain Python floats (IEEE doubles, same arithmetic as numpy, less overhead)
        self.F = [0.0] * 4 if constant is None else [float(v) for v in constant]
        self.step = 0  # number of simulation steps started so far

    def advance(self):
        """Called once per simulation step, before the loads are applied:
        F_i <- clamp(F_i + u_i du, 0, fmax)."""
        self.step += 1
        if self.commands is not None:
            u = self.commands(self.step)
            self.F = [min(max(f + float(ui) * self.du, 0.0), self.fmax)
                      for f, ui in zip(self.F, u)]


class ThesisActuation(ea.NoForces):
    """Four-actuator tip forcing in the thesis convention.

    Evaluated at the half-step state that PyElastica passes to the forcing
    classes (after compute_internal_forces_and_torques):
      force on the last node (global) = (F1 + F2 + F3 + F4) * t_{n-1};
      torque on the last element (material frame):
        (t1, t2, t3) = Q_{n-1} t_{n-1},  (s1, s2, s3) = (-t2, t1, t3),
        tau_th = 0.5 R [(F1-F2) s3, (F3-F4) s3, (F4-F3) s2 - (F1-F2) s1],
        tau_local = (tau_th_2, -tau_th_1, tau_th_3),  R = rod.radius[-1].
    """

    def __init__(self, state):
        super().__init__()
        self.state = state

    def apply_forces(self, system, time=np.float64(0.0)):
        # apply_forces runs exactly once per step, before apply_torques:
        # this is where the rate-limited force update happens.
        self.state.advance()
        F1, F2, F3, F4 = self.state.F
        total = ((F1 + F2) + F3) + F4  # left to right, as written
        system.external_forces[:, -1] += total * system.tangents[:, -1]

    def apply_torques(self, system, time=np.float64(0.0)):
        F1, F2, F3, F4 = self.state.F
        t_loc = system.director_collection[:, :, -1] @ system.tangents[:, -1]
        s1, s2, s3 = -t_loc[1], t_loc[0], t_loc[2]
        R = system.radius[-1]
        # Operation order matters at the last bit; this order, 0.5 * R * (...)
        # evaluated left to right, reproduces the shared runs bit for bit:
        tau_th1 = 0.5 * R * (F1 - F2) * s3
        tau_th2 = 0.5 * R * (F3 - F4) * s3
        tau_th3 = 0.5 * R * ((F4 - F3) * s2 - (F1 - F2) * s1)
        system.external_torques[0, -1] += tau_th2
        system.external_torques[1, -1] += -tau_th1
        system.external_torques[2, -1] += tau_th3


class AxialTipForce(ea.NoForces):
    """Constant force on the last node, along the tip tangent or along fixed +z."""

    def __init__(self, magnitude, along="z"):
        super().__init__()
        self.magnitude = magnitude
        self.along = along

    def apply_forces(self, system, time=np.float64(0.0)):
        if self.along == "tangent":
            system.external_forces[:, -1] += self.magnitude * system.tangents[:, -1]
        else:
            system.external_forces[2, -1] += self.magnitude


# --------------------------------------------------------------------------
# One simulation
# --------------------------------------------------------------------------
@numba.njit(cache=True)
def _blowup_check(pos, base, limit):
    """0 if every node is finite and within `limit` of the base, else 1 (non-finite) or 2 (too far)."""
    worst = 0.0
    for k in range(pos.shape[1]):
        d2 = 0.0
        for i in range(3):
            v = pos[i, k]
            if not np.isfinite(v):
                return 1  # non-finite
            d2 += (v - base[i]) ** 2
        worst = max(worst, d2)
    return 2 if worst > limit * limit else 0


BLOWUP_WHY = {1: "non-finite", 2: "distance"}


class Simulator(ea.BaseSystemCollection, ea.Constraints, ea.Forcing, ea.Damping):
    pass


def run(n=30, a=0.05, c=0.1, nsteps=60000, state=None, axial=None,
        record_every=100, check_every_step=True, stop_on_blowup=True,
        direction=(0.0, 0.0, 1.0), normal=(0.0, 1.0, 0.0), gravity=None, before_actuation=()):
    """Run one simulation and return a dict with rows and final state.

    state: ActuatorState (thesis actuation) or None; axial: (magnitude, along)
    or None; direction, normal: the rod's rest direction d3 and normal d1;
    gravity: None or the acceleration (PyElastica's GravityForces, added
    before the actuation); before_actuation: (forcing class, args, kwargs) added after gravity
    and before the actuation (the obstacles).  A row (step, t, x, y, z, F1..F4) is recorded at every multiple of
    record_every; F is the force used during that step.
    """
    dt = time_step(n, a)
    sim = Simulator()
    rod = ea.CosseratRod.straight_rod(
        n,
        np.zeros(3),  # start
        np.array(direction, dtype=np.float64),  # direction d3 (default +z)
        np.array(normal, dtype=np.float64),  # normal d1 (default +y)
        LENGTH,
        RADIUS,
        DENSITY,
        youngs_modulus=YOUNGS_MODULUS,
        shear_modulus=SHEAR_MODULUS,
    )
    sim.append(rod)
    sim.constrain(rod).using(
        ea.OneEndFixedBC, constrained_position_idx=(0,), constrained_director_idx=(0,)
    )
    if gravity is not None:
        sim.add_forcing_to(rod).using(ea.GravityForces, acc_gravity=np.array(gravity, dtype=np.float64))
    for cls, a_, kw in before_actuation:
        sim.add_forcing_to(rod).using(cls, *a_, **kw)
    if state is None:
        state = ActuatorState()  # idle actuators (F = 0 is still recorded)
    else:
        sim.add_forcing_to(rod).using(ThesisActuation, state)
    if axial is not None:
        sim.add_forcing_to(rod).using(AxialTipForce, axial[0], axial[1])
    sim.dampen(rod).using(ea.AnalyticalLinearDamper, damping_constant=c, time_step=dt)
    sim.finalize()

    stepper = ea.PositionVerlet()
    do_step, stages = extend_stepper_interface(stepper, sim)
    pos = rod.position_collection
    base = pos[:, 0].copy()

    # Blow-up bookkeeping.  The primary criterion (the one that decides
    # `stable`) is checked after EVERY step: any non-finite position, or any
    # node farther than BLOWUP_DISTANCE from the base.  To relate it to runs
    # that checked less often or only the tip, we also record, after the
    # primary criterion fired, the first step at which each of
    #   any-node / tip-only  x  checked every step / every 10 / every 100
    # would have fired (stepping on up to MAX_EXTRA steps to find them).
    MAX_EXTRA = 2000
    first = {}  # key -> (step, time)
    keys = [(crit, every) for crit in ("any_node", "tip") for every in (1, 10, 100)]

    def check(k, t):
        code = _blowup_check(pos, base, BLOWUP_DISTANCE)
        tip = _blowup_check(pos[:, -1:], base, BLOWUP_DISTANCE)
        for crit, bad in (("any_node", code), ("tip", tip)):
            if bad:
                for every in (1, 10, 100):
                    if k % every == 0 and (crit, every) not in first:
                        first[(crit, every)] = (k, float(t), BLOWUP_WHY[bad])

    rows = []
    t = np.float64(0.0)
    k = 0
    blowup_step = None
    t0 = time.perf_counter()
    with np.errstate(all="ignore"):
        for k in range(1, nsteps + 1):
            t = do_step(stepper, stages, sim, t, dt)
            if k % record_every == 0:
                rows.append((k, float(t), *map(float, pos[:, -1]), *map(float, state.F)))
            if check_every_step:
                check(k, t)
                if blowup_step is None and ("any_node", 1) in first:
                    blowup_step = k
                if blowup_step is not None and (len(first) == len(keys) or k - blowup_step >= MAX_EXTRA):
                    break
    blowup = None
    if blowup_step is not None:
        s_, t_, why = first[("any_node", 1)]
        blowup = {"step": s_, "time": t_, "criterion": why, "checked": "every step, any node"}
        for crit, every in keys:
            v = first.get((crit, every))
            blowup["%s_every_%d" % (crit, every)] = None if v is None else {"step": v[0], "time": v[1]}
    wall = time.perf_counter() - t0
    finite = bool(np.isfinite(pos).all())
    return {
        "n": n, "a": a, "dt": dt, "c": c, "nsteps": nsteps, "steps_done": k,
        "t_end": float(t), "stable": blowup is None,  # (unchecked runs: True)
        "blowup": blowup,
        "final_tip": [float(v) for v in pos[:, -1]] if blowup is None else None,
        "final_positions": pos.T.tolist() if (blowup is None and finite) else None,
        "F_end": [float(v) for v in state.F],
        "rows": rows, "wall_s": wall, "steps_per_s": k / wall,
    }


# --------------------------------------------------------------------------
# Output
# --------------------------------------------------------------------------
HEADER = "step,t,x,y,z,F1,F2,F3,F4\n"


def write_traj(name, rows):
    """Write NAME.csv (shared-file format) and NAME.full.csv (%.17g)."""
    with open(os.path.join(DATA, name + ".csv"), "w") as f:
        f.write(HEADER)
        for r in rows:
            f.write("%d,%.6f,%.9e,%.9e,%.9e,%.6e,%.6e,%.6e,%.6e\n" % r)
    with open(os.path.join(DATA, name + ".full.csv"), "w") as f:
        f.write(HEADER)
        for r in rows:
            f.write("%d," % r[0] + ",".join("%.17g" % v for v in r[1:]) + "\n")


def read_csv(path):
    with open(path) as f:
        lines = f.read().splitlines()
    return lines[0], lines[1:]


def compare_with_shared(name, rows, shared_dir):
    """Compare our rows with the shared traj/NAME.csv (9 significant digits)."""
    path = os.path.join(shared_dir, "traj", name + ".csv")
    if not os.path.exists(path):
        return None
    _, lines = read_csv(path)
    ours = {r[0]: r for r in rows}
    dmax, nfmt, nrow = 0.0, 0, 0
    for line in lines:
        v = line.split(",")
        step = int(v[0])
        r = ours.get(step)
        if r is None:
            return {"error": "step %d missing in our run" % step}
        nrow += 1
        dmax = max(dmax, max(abs(float(v[i]) - r[i]) for i in (2, 3, 4)))
        mine = "%d,%.6f,%.9e,%.9e,%.9e,%.6e,%.6e,%.6e,%.6e" % r
        nfmt += mine != line
    return {
        "rows_compared": nrow,
        "max_abs_dev_xyz_vs_printed_m": dmax,  # bounded by the 9-digit print
        "rows_differing_as_text": nfmt,
    }


def dev(ours, ref):
    """max |ours - ref| over a vector (None if either is missing)."""
    if ours is None or ref is None:
        return None
    return float(max(abs(x - y) for x, y in zip(ours, ref)))


def brief(res, extra=None):
    """The scalar figures of a run, for summary.json."""
    out = {k: res[k] for k in ("n", "a", "dt", "c", "nsteps", "steps_done", "t_end",
                               "stable", "blowup", "final_tip", "F_end", "wall_s",
                               "steps_per_s")}
    if extra:
        out.update(extra)
    return out


def tip_at(res, step):
    for r in res["rows"]:
        if r[0] == step:
            return list(r[2:5])
    return None


# --------------------------------------------------------------------------
# Command schedules
# --------------------------------------------------------------------------
def ramp_schedule(actuator, ramp_steps):
    """u_actuator = +1 for steps 1..ramp_steps, then 0 (hold)."""
    up = [0, 0, 0, 0]
    up[actuator] = 1
    zero = [0, 0, 0, 0]
    return lambda k: up if k <= ramp_steps else zero


def action_schedule(action, steps):
    """A fixed command vector for the first `steps` steps, then hold."""
    zero = [0, 0, 0, 0]
    return lambda k: action if k <= steps else zero


def mixed_commands(n_control=60, seed=7):
    rng = np.random.default_rng(seed)
    return rng.integers(-1, 2, size=(n_control, 4))  # values in {-1, 0, 1}


# --------------------------------------------------------------------------
# Experiments
# --------------------------------------------------------------------------
def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--shared", default=os.path.join(REPO, "..", "shared", "reference", "pyelastica"),
                    help="directory of the shared reference runs (optional)")
    ap.add_argument("--gravity-only", action="store_true",
                    help="only the gravity runs (data/gravity.json and their CSVs, ~1 min)")
    ap.add_argument("--contact-only", action="store_true",
                    help="only the contact runs (data/contact.json and their CSVs, ~1 min)")
    ap.add_argument("--long", action="store_true",
                    help="also run the 200 s axial (c=0.1) and two 60 s holds (~2 min more)")
    args = ap.parse_args()
    os.makedirs(DATA, exist_ok=True)
    contact_runs()
    if args.contact_only:
        return
    gravity_runs()
    if args.gravity_only:
        return
    shared = os.path.abspath(args.shared)
    ref = None
    if os.path.exists(os.path.join(shared, "results.json")):
        with open(os.path.join(shared, "results.json")) as f:
            ref = json.load(f)
        print("shared reference found:", shared)
    else:
        print("shared reference not found (%s): no comparison" % shared)

    print("E   = %r Pa" % YOUNGS_MODULUS)
    print("rho = %r kg/m^3" % DENSITY)
    print("G   = %r Pa" % SHEAR_MODULUS)

    summary = {
        "versions": {
            "pyelastica": PYELASTICA_VERSION, "numpy": np.__version__,
            "numba": numba.__version__, "python": sys.version.split()[0],
            "platform": platform.platform(),
        },
        "material": {
            "length": LENGTH, "radius": RADIUS, "youngs_modulus": YOUNGS_MODULUS,
            "density": DENSITY, "shear_modulus": SHEAR_MODULUS,
            "derived_from": {"total_mass": EXP0_TOTAL_MASS, "EA": EXP0_EA},
        },
        "actuation": {"du": DU, "fmax": FMAX, "ramp_rate_N_per_s": RAMP_RATE,
                      "axial_force": AXIAL_45PA,
                      "blowup_distance": BLOWUP_DISTANCE,
                      "blowup_check": "every simulation step"},
        "experiments": {},
    }
    E_ = summary["experiments"]
    t_start = time.perf_counter()

    # --- rod check against exp0 ------------------------------------------
    rod = ea.CosseratRod.straight_rod(30, np.zeros(3), np.array([0.0, 0.0, 1.0]),
                                      np.array([0.0, 1.0, 0.0]), LENGTH, RADIUS, DENSITY,
                                      youngs_modulus=YOUNGS_MODULUS, shear_modulus=SHEAR_MODULUS)
    rodinfo = {
        "bend_matrix_last": np.diag(rod.bend_matrix[:, :, -1]).tolist(),
        "shear_matrix_last": np.diag(rod.shear_matrix[:, :, -1]).tolist(),
        "mass_nodes_first_second_last": [float(rod.mass[0]), float(rod.mass[1]), float(rod.mass[-1])],
        "total_mass": float(rod.mass.sum()),
        "inertia_last_diag": np.diag(rod.mass_second_moment_of_inertia[:, :, -1]).tolist(),
        "directors_elem0_rows_d1_d2_d3": rod.director_collection[:, :, 0].tolist(),
    }
    if ref is not None:
        r0 = ref["exp0_matrices"]
        rodinfo["max_dev_vs_shared"] = max(
            dev(rodinfo["bend_matrix_last"], r0["bend_matrix_last"]),
            dev(rodinfo["shear_matrix_last"], r0["shear_matrix_last"]),
            dev(rodinfo["mass_nodes_first_second_last"], r0["mass_nodes_first_last"]),
            dev(rodinfo["inertia_last_diag"], r0["inertia_last_diag"]),
            abs(rodinfo["total_mass"] - r0["total_mass"]))
        print("exp0 rod matrices: max dev vs shared = %.3g" % rodinfo["max_dev_vs_shared"])
    E_["exp0_rod"] = rodinfo

    def report(name, res, extra=None, ref_tip=None, shared_name=None):
        """Write the trajectory, compare, and store the figures."""
        write_traj(name, res["rows"])
        fig = brief(res, extra)
        fig["final_positions"] = res["final_positions"]
        if shared_name is not None and ref is not None:
            cmp_ = compare_with_shared(shared_name, res["rows"], shared)
            fig["vs_shared_traj"] = cmp_
            print("  vs shared traj/%s.csv: %s" % (shared_name, cmp_))
        if ref_tip is not None:
            fig["shared_final_tip"] = ref_tip
            fig["final_tip_dev_vs_shared_m"] = dev(res["final_tip"], ref_tip)
            print("  final tip dev vs results.json: %.3g m" % fig["final_tip_dev_vs_shared_m"])
        E_[name] = fig
        print("  %s: tip %s  (%.1f s, %.0f steps/s)" % (name, res["final_tip"], res["wall_s"],
                                                      res["steps_per_s"]))
        return fig

    R = (lambda *keys: _get(ref, keys))

    # --- 1. reproduce the six shared trajectories --------------------------
    # exp1: 0.01145 N axial tip force, c = 1, 40 s, recorded every 1000 steps.
    # Which direction?  Both are run; the one that reproduces results.json is
    # kept (see 'axial_direction_check' in summary.json).
    print("exp1_axial_c1 ...")
    res_z = run(c=1.0, nsteps=240000, axial=(AXIAL_45PA, "z"), record_every=1000)
    res_t = run(c=1.0, nsteps=240000, axial=(AXIAL_45PA, "tangent"), record_every=1000)
    ref_tip = R("exp1_axial", "c=1", "final_tip")
    E_["axial_direction_check"] = {
        "fixed_z_final_tip": res_z["final_tip"], "tangent_final_tip": res_t["final_tip"],
        "fixed_z_dev_vs_shared": dev(res_z["final_tip"], ref_tip),
        "tangent_dev_vs_shared": dev(res_t["final_tip"], ref_tip),
        "fixed_z_minus_tangent_z": res_z["final_tip"][2] - res_t["final_tip"][2],
    }
    print("  axial direction:", E_["axial_direction_check"])
    report("exp1_axial_c1", res_z, {"forcing": "0.01145 N on the last node along fixed +z"},
           ref_tip, "exp1_axial_c1")
    report("exp1_axial_c1_tangent", res_t,
           {"forcing": "0.01145 N on the last node along the last tangent (variant)"}, ref_tip)

    # exp2/exp3: 0.1 N on F3 from t = 0, set directly (no rate limit).
    const_f3 = lambda: ActuatorState(constant=[0.0, 0.0, 0.1, 0.0])
    print("exp2/exp3 constant F3 = 0.1 N ...")
    res_c1000 = run(c=1000.0, nsteps=60000, state=const_f3())
    report("exp2_dt_a0.05", res_c1000, {"forcing": "F3 = 0.1 N constant from step 1, c = 1000"},
           R("exp2_dt_sweep", "a=0.05", "final_tip"), "exp2_dt_a0.05")
    report("exp3_damp_c1000", res_c1000, {"forcing": "F3 = 0.1 N constant from step 1"},
           R("exp3_damping", "c=1000", "final_tip"), "exp3_damp_c1000")
    res_c01 = run(c=0.1, nsteps=60000, state=const_f3())
    report("exp3_damp_c0.1", res_c01, {"forcing": "F3 = 0.1 N constant from step 1"},
           R("exp3_damping", "c=0.1", "final_tip"), "exp3_damp_c0.1")
    # the rejected variant: the same 0.1 N reached through the rate limit
    res_rl = run(c=0.1, nsteps=60000, state=ActuatorState(commands=ramp_schedule(2, 10000)),
                 record_every=100)
    cmp_rl = compare_with_shared("exp3_damp_c0.1", res_rl["rows"], shared) if ref else None
    E_["exp3_rate_limited_variant"] = {"description": "F3 ramped 1e-5 N/step to 0.1 N (rejected)",
                                       "final_tip": res_rl["final_tip"], "vs_shared_traj": cmp_rl}
    print("  rate-limited variant vs exp3_damp_c0.1.csv:", cmp_rl)

    # exp4: one control action on F3 (1000 steps of +1e-5 N), then hold, 10.01 s.
    print("exp4_single_action_thesis ...")
    res = run(nsteps=60060, state=ActuatorState(commands=ramp_schedule(2, 1000)))
    report("exp4_single_action_thesis", res,
           {"forcing": "u3 = +1 for steps 1..1000, then 0", "final_tip_mm": [1e3 * v for v in res["final_tip"]]},
           R("exp4_single_action", "thesis", "final_tip"), "exp4_single_action_thesis")

    # ramps: F3 += RAMP_RATE * dt per step for 3.3 s, then hold to 10.01 s.
    flex = {}
    for n in (30, 40, 50):
        dt = time_step(n, 0.05)
        ramp_steps = round(3.3 / dt)
        total = round(10.01 / dt)
        du = DU if n == 30 else RAMP_RATE * dt  # RAMP_RATE * dt == 1e-5 exactly at n = 30
        name = "exp_ramp_n%d_time" % n
        print("%s (ramp %d steps of %r N, %d steps) ..." % (name, ramp_steps, du, total))
        res = run(n=n, nsteps=total, state=ActuatorState(commands=ramp_schedule(2, ramp_steps), du=du))
        report(name, res,
               {"forcing": "u3 = +1 (du N per step) for steps 1..ramp_steps, then 0",
                "du": du, "ramp_steps": ramp_steps,
                "tip_at_ramp_end": tip_at(res, ramp_steps) if ramp_steps % 100 == 0 else None},
               R("exp5_ramp", "n=30", "final_tip") if n == 30 else None,
               name if n == 30 else None)
        flex["n=%d" % n] = {"dt": dt, "du": du, "ramp_steps": ramp_steps, "total_steps": total,
                            "t_end": res["t_end"], "F_end": res["F_end"], "final_tip": res["final_tip"]}
    # --- flexibility summary (discretisation convergence of the ramp) ------
    t30 = flex["n=30"]["final_tip"]
    for key in flex:
        flex[key]["dist_to_n30_m"] = float(np.linalg.norm(np.subtract(flex[key]["final_tip"], t30)))
        flex[key]["dist_to_thesis_target_m"] = float(
            np.linalg.norm(np.subtract(flex[key]["final_tip"], [0.0592, 0.0, 0.0783])))
    E_["flexibility_ramp_final_tips"] = flex
    print("flexibility:", json.dumps(flex))

    # --- mixed actuator run -------------------------------------------------
    cmds = mixed_commands()
    with open(os.path.join(DATA, "mixed_commands.csv"), "w") as f:
        f.write("u1,u2,u3,u4\n")
        for row in cmds:
            f.write(",".join(str(int(v)) for v in row) + "\n")
    ctrl = 1000
    sched = lambda k: cmds[(k - 1) // ctrl]
    print("exp_mixed_n30 ...")
    res = run(nsteps=cmds.shape[0] * ctrl, state=ActuatorState(commands=sched))
    Fmax_seen = np.max([r[5:9] for r in res["rows"]], axis=0).tolist()
    report("exp_mixed_n30", res,
           {"forcing": "u(step) = mixed_commands.csv row (step-1)//1000, numpy default_rng(7).integers(-1, 2, (60, 4))",
            "control_steps": int(cmds.shape[0]), "sim_steps_per_control": ctrl,
            "max_F_seen_per_actuator": Fmax_seen})

    # --- direction check: one action on each actuator, tip at 2 s ----------
    dirs = {}
    for action in ([1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1], [1, 1, 0, 1]):
        res = run(nsteps=12000, state=ActuatorState(commands=action_schedule(action, 1000)),
                  record_every=12000)
        tip_mm = [1e3 * v for v in res["final_tip"]]
        key = str(action)
        refv = R("exp4_single_action", "direction_check_thesis_convention", key, "tip_mm_at_2s")
        dirs[key] = {"F": res["F_end"], "tip_mm_at_2s": tip_mm, "dev_vs_shared_mm": dev(tip_mm, refv)}
    E_["direction_check"] = dirs
    print("direction check:", json.dumps(dirs))

    # --- damping sweep: 0.1 N constant on F3, 10 s --------------------------
    damp = {}
    for c in (0.1, 0.5, 1.0, 10.0, 1000.0):
        res = {0.1: res_c01, 1000.0: res_c1000}.get(c) or run(c=c, nsteps=60000, state=const_f3())
        refv = R("exp3_damping", "c=%g" % c, "final_tip")
        damp["c=%g" % c] = {
            "final_tip": res["final_tip"], "stable": res["stable"],
            "tip_at_steps=6000,12000,30000,60000": [tip_at(res, s) for s in (6000, 12000, 30000, 60000)],
            "shared_final_tip": refv, "dev_vs_shared_m": dev(res["final_tip"], refv)}
        # results.json's tip_x/z_at_t=1,2,5,10 are np.interp of the 100-step
        # records at exactly t (the recorded times are off by ~1e-12 s from the
        # round values); do the same to compare.
        ts = np.array([r[1] for r in res["rows"]])
        interp = [[float(np.interp(T, ts, [r[2 + i] for r in res["rows"]])) for i in range(3)]
                  for T in (1.0, 2.0, 5.0, 10.0)]
        damp["c=%g" % c]["tip_interp_at_t=1,2,5,10"] = interp
        rx = R("exp3_damping", "c=%g" % c, "tip_x_at_t=1,2,5,10")
        rz = R("exp3_damping", "c=%g" % c, "tip_z_at_t=1,2,5,10")
        if rx is not None:
            damp["c=%g" % c]["tip_interp_xz_dev_vs_shared_m"] = max(
                max(abs(o[0] - x), abs(o[2] - z)) for o, x, z in zip(interp, rx, rz))
    E_["damping_sweep"] = damp
    print("damping sweep:", json.dumps(damp))

    # --- dt sweeps, 0.1 N constant on F3, 10 s ------------------------------
    for key, c, alist, refkey in (("dt_sweep_c0.1", 0.1, (0.1, 0.12, 0.14, 0.15, 0.2), "exp11_dt_sweep_lowdamp"),
                                  ("dt_sweep_c1000", 1000.0, (0.01, 0.05, 0.10, 0.15, 0.2), "exp2_dt_sweep")):
        sweep = {}
        for a in alist:
            nsteps = round(10.0 / time_step(30, a))
            res = run(a=a, c=c, nsteps=nsteps, state=const_f3(), record_every=10**9)
            rs = R(refkey, "a=%g" % a)
            sweep["a=%g" % a] = {
                "dt": res["dt"], "nsteps": nsteps, "steps_done": res["steps_done"],
                "stable": res["stable"], "blowup": res["blowup"],
                "blowup_time": res["blowup"]["time"] if res["blowup"] else None,
                "final_tip": res["final_tip"],
                "shared": None if rs is None else {k: rs.get(k) for k in ("stable", "blowup_time", "final_tip")},
                "final_tip_dev_vs_shared_m": dev(res["final_tip"], rs.get("final_tip") if rs else None),
                "wall_s": res["wall_s"]}
            print("  %s a=%g: stable=%s blowup=%s dev=%s" % (key, a, res["stable"], res["blowup"],
                                                         sweep["a=%g" % a]["final_tip_dev_vs_shared_m"]))
        E_[key] = sweep

    # --- optional long runs -----------------------------------------------
    if args.long:
        print("long: exp1 axial c=0.1, 200 s ...")
        res = run(c=0.1, nsteps=1200000, axial=(AXIAL_45PA, "z"), record_every=1000)
        report("exp1_axial_c0.1", res, {"forcing": "0.01145 N along fixed +z, 200 s"},
               R("exp1_axial", "c=0.1", "final_tip"))
        print("long: ramp held to 60 s ...")
        res = run(nsteps=360000, state=ActuatorState(commands=ramp_schedule(2, 19800)), record_every=1000)
        report("exp9_ramp_hold_60s", res, {"forcing": "exp_ramp_n30_time held to 60 s"},
               R("exp9_long_hold", "n=30", "final_tip"))
        print("long: single action held to 60 s ...")
        res = run(nsteps=360000, state=ActuatorState(commands=ramp_schedule(2, 1000)), record_every=1000)
        report("exp10_single_action_60s", res, {"forcing": "exp4 held to 60 s"},
               R("exp10_single_action_long", "tip_at_60s"))

    summary["total_wall_s"] = time.perf_counter() - t_start
    with open(os.path.join(DATA, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    print("wrote %s (%.0f s)" % (os.path.join(DATA, "summary.json"), summary["total_wall_s"]))


# --------------------------------------------------------------------------
# Gravity (PyElastica's GravityForces): three mountings, random commands
# --------------------------------------------------------------------------
G_STANDARD = 9.80665  # m/s^2

GRAVITY_RUNS = (
    # name, rest direction d3, normal d1, command seed
    ("exp_gravity_upright", (0.0, 0.0, 1.0), (0.0, 1.0, 0.0), 11),
    ("exp_gravity_horizontal", (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), 12),
    ("exp_gravity_hanging", (0.0, 0.0, -1.0), (0.0, 1.0, 0.0), 13),
)


def write_commands(name, cmds):
    """Writes NAME_commands.csv (header u1..u4, a row per control step) and returns the schedule
    that holds row (k - 1) // 1000 during simulation step k."""
    with open(os.path.join(DATA, name + "_commands.csv"), "w") as f:
        f.write("u1,u2,u3,u4\n")
        for row in cmds:
            f.write(",".join(str(int(v)) for v in row) + "\n")
    return lambda k: cmds[(k - 1) // 1000]


def gravity_runs():
    """The thesis rod under gravity -z (9.80665 m/s^2) mounted upright, horizontal and hanging,
    each driven by 60 control steps of random commands (numpy default_rng(seed).integers(-1, 2,
    (60, 4)), written to NAME_commands.csv); the tip every 1000 steps (every control step)."""
    out = {"gravity": [0.0, 0.0, -G_STANDARD], "runs": {}}
    for name, d3, d1, seed in GRAVITY_RUNS:
        cmds = mixed_commands(seed=seed)
        sched = write_commands(name, cmds)
        print("%s ..." % name)
        res = run(nsteps=60000, state=ActuatorState(commands=sched), record_every=1000,
                  direction=d3, normal=d1, gravity=(0.0, 0.0, -G_STANDARD))
        write_traj(name, res["rows"])
        out["runs"][name] = {"direction": d3, "normal": d1, "command_seed": seed,
                             "stable": res["stable"], "blowup": res["blowup"],
                             "final_tip": res["final_tip"], "wall_s": res["wall_s"]}
        print("  %s: stable %s, tip %s (%.1f s)" % (name, res["stable"], res["final_tip"], res["wall_s"]))
    out["versions"] = {"pyelastica": PYELASTICA_VERSION, "numpy": np.__version__}
    with open(os.path.join(DATA, "gravity.json"), "w") as f:
        json.dump(out, f, indent=1)


# --------------------------------------------------------------------------
# Contact (PyElastica's RodCylinderContact, RodSphereContact, InteractionPlane)
# --------------------------------------------------------------------------
class ObstacleContact(ea.NoForces):
    """A rigid body held in space, or moved on a prescribed path (kinematic: position
    x0 + v t and velocity v at the step's time), touched through PyElastica's own contact class:
    contact.apply_contact(rod, body), called as a forcing so that it acts after gravity and
    before the actuation, as softrod orders its loads. The body is not a system of the simulator
    (nothing integrates it), which is what holding it means."""

    def __init__(self, contact, body, velocity=(0.0, 0.0, 0.0)):
        super().__init__()
        self.contact, self.body = contact, body
        self.x0 = body.position_collection[:, 0].copy()
        self.v = np.array(velocity, dtype=np.float64)

    def apply_forces(self, system, time=np.float64(0.0)):
        self.body.position_collection[:, 0] = self.x0 + self.v * time
        self.body.velocity_collection[:, 0] = self.v
        self.contact.apply_contact(system, self.body)


def obstacle_forcing(spec):
    """The PyElastica forcing of one obstacle entry of softrod's config (the same dict)."""
    law = dict(k=spec["k"], nu=spec["nu"])
    fr = dict(velocity_damping_coefficient=spec.get("velocity_damping_coefficient", 0.0),
              friction_coefficient=spec.get("friction_coefficient", 0.0))
    v = spec.get("velocity", (0.0, 0.0, 0.0))
    if spec["kind"] == "plane":
        return (ea.InteractionPlane, (), dict(law, plane_origin=np.array(spec["origin"], dtype=np.float64),
                                              plane_normal=np.array(spec["normal"], dtype=np.float64)))
    if spec["kind"] == "cylinder":
        d = np.array(spec["direction"], dtype=np.float64)
        normal = np.array([1.0, 0.0, 0.0]) if abs(d[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        normal = normal - np.dot(normal, d) * d
        normal /= np.linalg.norm(normal)
        body = ea.Cylinder(np.array(spec["start"], dtype=np.float64), d, normal, spec["length"], spec["radius"], 1000.0)
        return (ObstacleContact, (ea.RodCylinderContact(**law, **fr), body, v), {})
    body = ea.Sphere(np.array(spec["center"], dtype=np.float64), spec["radius"], 1000.0)
    return (ObstacleContact, (ea.RodSphereContact(**law, **fr), body, v), {})


# name, obstacle (softrod's config entry), press command, press and release control steps, seed
CYLINDER = dict(kind="cylinder", start=[0.06, -0.04, 0.075], direction=[0.0, 1.0, 0.0], length=0.08, radius=0.005, k=1.0e3, nu=0.1)
SPHERE = dict(kind="sphere", center=[0.075, 0.0, 0.025], radius=0.008, k=1.0e3, nu=0.1)
# c_v = 1 N s/m: the stiction term is an explicit viscous force on ~1e-3 kg nodes, stable for
# c_v dt / m < 2 (c_v = 10 is at that edge here, where round-off grows to 1e-6 m in 10 s).
FRICTION = dict(velocity_damping_coefficient=1.0, friction_coefficient=0.4)
CONTACT_RUNS = (
    ("exp_contact_cylinder", CYLINDER, [0, 0, 1, 0], 28, 20, 21),
    ("exp_contact_cylinder_friction", dict(CYLINDER, **FRICTION), [0, 0, 1, 0], 28, 20, 21),
    ("exp_contact_sphere", SPHERE, [0, 0, 1, 0], 30, 10, 22),
    ("exp_contact_sphere_friction", dict(SPHERE, **FRICTION), [0, 0, 1, 0], 30, 10, 22),
    ("exp_contact_plane", dict(kind="plane", origin=[0.05, 0.0, 0.0], normal=[-1.0, 0.0, 0.0], k=1.0e3, nu=0.1),
     [0, 0, 1, 0], 30, 20, 23),
    ("exp_contact_moving_cylinder",
     dict(CYLINDER, start=[0.08, -0.04, 0.07], velocity=[-0.01, 0.0, 0.0], friction_coefficient=0.3,
          velocity_damping_coefficient=1.0),
     [0, 0, 0, 0], 0, 0, 24),
)


def contact_commands(press, steps, release, seed):
    """60 control steps: `press` for the first `steps`, random commands (the rows of numpy
    default_rng(seed).integers(-1, 2, (60, 4))) in between, and -press for the last `release`."""
    cmds = mixed_commands(seed=seed)
    cmds[:steps] = press
    if release:
        cmds[60 - release:] = [-u for u in press]
    return cmds


def contact_runs():
    """The thesis rod driven into a cylinder, a sphere and a wall (with and without friction;
    and a cylinder moving into the rod), each 60 control steps: press, then random commands,
    so that the rod slides along the obstacle and leaves it; the tip every 1000 steps."""
    out = {"runs": {}}
    for name, spec, press, steps, release, seed in CONTACT_RUNS:
        cmds = contact_commands(press, steps, release, seed)
        sched = write_commands(name, cmds)
        print("%s ..." % name)
        res = run(nsteps=60000, state=ActuatorState(commands=sched), record_every=1000,
                  before_actuation=[obstacle_forcing(spec)])
        write_traj(name, res["rows"])
        out["runs"][name] = {"obstacle": spec, "press": press, "press_control_steps": steps,
                             "release_control_steps": release, "command_seed": seed,
                             "stable": res["stable"], "final_tip": res["final_tip"], "wall_s": res["wall_s"]}
        print("  %s: stable %s, tip %s (%.1f s)" % (name, res["stable"], res["final_tip"], res["wall_s"]))
    out["versions"] = {"pyelastica": PYELASTICA_VERSION, "numpy": np.__version__}
    with open(os.path.join(DATA, "contact.json"), "w") as f:
        json.dump(out, f, indent=1)


def _get(d, keys):
    for k in keys:
        if not isinstance(d, dict) or k not in d:
            return None
        d = d[k]
    return d


if __name__ == "__main__":
    main()
