#!/usr/bin/env python3
"""Time one thesis episode in PyElastica (the baseline softrod is compared with).

Episode: n = 30, dt = 0.05 L/n, c = 0.1, thesis actuation (generate.py),
60 control calls x 1000 simulation steps plus one call of 60 steps = 60060
steps (10.01 s, as results.json exp8_timing of the shared runs).  The command
is [0, 0, 1, 0] (raise F3) during the first control call, then hold.  After
every call the observation is copied out (positions of 11 equidistant nodes,
tip velocity), as an RL environment would.

Only the stepping loop is timed (rod construction and finalize are not), after
a numba warm-up; the best of 3 runs is reported.

    python3 validation/reference/time_pyelastica.py [--reps 3] [--obstacle cylinder|sphere|plane]

With --obstacle, a contact episode: the obstacle of generate.py's reference contact
run of that kind (CYLINDER, SPHERE, the wall), touched through PyElastica's own
contact class as in those runs, and F3 raised for the first 28 control calls instead
of one, so the rod presses on it (softrod: examples/time_episode --obstacle).

Prints, one per line:
    pyelastica_episode_s=<float>
    pyelastica_steps_per_s=<float>
    final_tip=<x>,<y>,<z>          (sanity: equals exp4_single_action_thesis)
"""

import argparse
import os
import sys
import time

import numpy as np
import elastica as ea
from elastica.timestepper import extend_stepper_interface

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import generate as g  # noqa: E402  (rod constants and the actuation class)

N = 30
CONTROL_CALLS = 60
STEPS_PER_CALL = 1000
EXTRA_STEPS = 60  # 60 * 1000 + 60 = 60060 steps
OBS_NODES = [round(i * N / 10) for i in range(11)]


OBSTACLES = {
    "cylinder": g.CYLINDER,
    "sphere": g.SPHERE,
    "plane": dict(kind="plane", origin=[0.05, 0.0, 0.0], normal=[-1.0, 0.0, 0.0], k=1.0e3, nu=0.1),
}


def build(c=0.1, a=0.05, obstacle=None):
    dt = g.time_step(N, a)
    sim = g.Simulator()
    rod = ea.CosseratRod.straight_rod(
        N, np.zeros(3), np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0]),
        g.LENGTH, g.RADIUS, g.DENSITY,
        youngs_modulus=g.YOUNGS_MODULUS, shear_modulus=g.SHEAR_MODULUS)
    sim.append(rod)
    sim.constrain(rod).using(ea.OneEndFixedBC, constrained_position_idx=(0,),
                             constrained_director_idx=(0,))
    # the environment sets the command for the whole control call
    command = [[0, 0, 0, 0]]
    state = g.ActuatorState(commands=lambda k: command[0])
    # the obstacle before the actuation, as softrod orders its loads (and generate.py)
    if obstacle is not None:
        cls, args, kwargs = g.obstacle_forcing(OBSTACLES[obstacle])
        sim.add_forcing_to(rod).using(cls, *args, **kwargs)
    sim.add_forcing_to(rod).using(g.ThesisActuation, state)
    sim.dampen(rod).using(ea.AnalyticalLinearDamper, damping_constant=c, time_step=dt)
    sim.finalize()
    stepper = ea.PositionVerlet()
    do_step, stages = extend_stepper_interface(stepper, sim)
    return sim, rod, stepper, do_step, stages, dt, command


def episode(obstacle=None):
    sim, rod, stepper, do_step, stages, dt, command = build(obstacle=obstacle)
    press = 1 if obstacle is None else 28
    t = np.float64(0.0)
    calls = [STEPS_PER_CALL] * CONTROL_CALLS + [EXTRA_STEPS]
    t0 = time.perf_counter()
    for i, nsteps in enumerate(calls):
        command[0] = [0, 0, 1, 0] if i < press else [0, 0, 0, 0]
        for _ in range(nsteps):
            t = do_step(stepper, stages, sim, t, dt)
        obs = np.concatenate([rod.position_collection[:, OBS_NODES].T.ravel(),
                              rod.velocity_collection[:, -1].copy()])
    wall = time.perf_counter() - t0
    assert np.isfinite(obs).all()
    return wall, sum(calls), rod.position_collection[:, -1].copy()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--obstacle", choices=sorted(OBSTACLES))
    args = ap.parse_args()
    # numba warm-up: compile every kernel once (not timed)
    sim, rod, stepper, do_step, stages, dt, command = build(obstacle=args.obstacle)
    t = np.float64(0.0)
    for _ in range(200):
        t = do_step(stepper, stages, sim, t, dt)

    runs = [episode(args.obstacle) for _ in range(args.reps)]
    best = min(runs, key=lambda r: r[0])
    wall, steps, tip = best
    print("runs_s=" + ",".join("%.4f" % r[0] for r in runs))
    print("pyelastica_episode_s=%.6f" % wall)
    print("pyelastica_steps_per_s=%.1f" % (steps / wall))
    print("final_tip=%.17g,%.17g,%.17g" % tuple(tip))


if __name__ == "__main__":
    main()
