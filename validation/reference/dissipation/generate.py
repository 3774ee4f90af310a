"""PyElastica 0.2.4 runs of the rod's internal viscous dissipation (`nu`, removed in PyElastica
0.3), the damping of the Elastica RL benchmark's original code, for softrod's
`dissipation::ViscousDissipation` (validation/src/dissipation.rs).

    python3 -m venv /tmp/pe02 && /tmp/pe02/bin/pip install pyelastica==0.2.4
    /tmp/pe02/bin/python validation/reference/dissipation/generate.py    # ~2 s
    python3 -m venv /tmp/pe03 && /tmp/pe03/bin/pip install pyelastica==0.3.3.post2
    /tmp/pe03/bin/python validation/reference/dissipation/generate.py    # the nu = 0 run only

PyElastica 0.3 has no `nu`: there the script writes only the undamped run, as
data/nu0_force_pyelastica033.csv, which shows how far PyElastica's own model moved between
0.2.4 and 0.3.3 (1.3e-6 m on this run; softrod follows 0.3.3).

The benchmark's arm (n = 20, L = 1 m, r = 0.05 m, rho = 1000, E = 1e7 Pa, G = E / 1.5: PyElastica
0.1's shear modulus for its Poisson ratio 0.5), clamped at the origin along +y, dt = 2e-4 s,
under gravity (-z) and a tip load. Writes data/<run>.csv: step, tip x, y, z every 50 steps.
"""

import os
import sys
import warnings

import numpy as np

warnings.filterwarnings("ignore")
from importlib.metadata import version  # noqa: E402

import elastica  # noqa: E402
from elastica import BaseSystemCollection, CallBacks, Constraints, CosseratRod, Forcing, GravityForces, PositionVerlet  # noqa: E402

V03 = not version("pyelastica").startswith(("0.1", "0.2"))
OneEndFixed = elastica.OneEndFixedBC if V03 else elastica.OneEndFixedRod
from elastica.external_forces import NoForces  # noqa: E402
from elastica.timestepper import extend_stepper_interface  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))


class TipLoad(NoForces):
    """A constant force on the last node (global) and torque on the last element (local)."""

    def __init__(self, force, torque):
        super().__init__()
        self.force, self.torque = np.array(force), np.array(torque)

    def apply_forces(self, system, time=0.0):
        system.external_forces[:, -1] += self.force

    def apply_torques(self, system, time=0.0):
        system.external_torques[:, -1] += self.torque


class Sim(BaseSystemCollection, Constraints, Forcing, CallBacks):
    pass


RUNS = [
    # name, nu, tip force (N), tip torque (N m, local), steps
    ("nu30_force", 30.0, [0.5, 0.0, 0.0], [0.0, 0.0, 0.0], 5000),
    ("nu10_force_twist", 10.0, [0.3, 0.0, 0.2], [0.02, 0.0, 0.05], 5000),
    ("nu0_force", 0.0, [0.5, 0.0, 0.0], [0.0, 0.0, 0.0], 2500),
]


def run(name, nu, force, torque, steps):
    sim = Sim()
    geometry = (20, np.zeros(3), np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0]), 1.0, 0.05, 1000.0)
    if V03:
        rod = CosseratRod.straight_rod(*geometry, youngs_modulus=1e7, shear_modulus=1e7 / 1.5)
    else:
        rod = CosseratRod.straight_rod(*geometry, nu, 1e7, shear_modulus=1e7 / 1.5)
    sim.append(rod)
    sim.constrain(rod).using(OneEndFixed, constrained_position_idx=(0,), constrained_director_idx=(0,))
    sim.add_forcing_to(rod).using(GravityForces, acc_gravity=np.array([0.0, 0.0, -9.81]))
    sim.add_forcing_to(rod).using(TipLoad, force=force, torque=torque)
    sim.finalize()
    stepper = PositionVerlet()
    do_step, stages = extend_stepper_interface(stepper, sim)
    dt, t = np.float64(2e-4), np.float64(0.0)
    rows = [(0, *rod.position_collection[:, -1])]
    for k in range(1, steps + 1):
        t = do_step(stepper, stages, sim, t, dt)
        if k % 50 == 0:
            rows.append((k, *rod.position_collection[:, -1]))
    os.makedirs(os.path.join(HERE, "data"), exist_ok=True)
    with open(os.path.join(HERE, "data", f"{name}{'_pyelastica033' if V03 else ''}.csv"), "w") as f:
        f.write("step,tip_x,tip_y,tip_z\n")
        for r in rows:
            f.write(f"{r[0]},{float(r[1])!r},{float(r[2])!r},{float(r[3])!r}\n")
    print(name, rows[-1], file=sys.stderr)


if __name__ == "__main__":
    for r in RUNS:
        if V03 and r[1] != 0.0:
            continue
        run(*r)
