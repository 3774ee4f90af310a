#!/usr/bin/env python3
"""MuJoCo anchor for softrod: the thesis rod as a MuJoCo elastic cable.

The rod: L = 0.1 m, r = 0.009 m, E = 5.0e4 Pa, G = E/3, rho = 1040.5979 kg/m^3,
30 segments, base clamped at the origin, rest direction +z, no gravity, and a
constant tip force F = (Fx, 0, 0) switched on at t = 0 and held.

MuJoCo version note
-------------------
The `mujoco.elasticity.cable` plugin and the `<composite type="cable">` element
were REMOVED in MuJoCo 4.x (changelog 4.1.0, "Deformables", breaking change 9:
"superseded by 1D flexcomp with elasticity"; the plugin's `bend`/`twist` map to
`<elasticity young=... shear=...>`).  Asking 4.1.0 for the plugin fails with
"plugin mujoco.elasticity.cable not found", and `<composite>` is a schema
violation.  This script therefore builds two models:

* ``flex`` -- MuJoCo's elastic cable as of 4.x: a 1D ``<flexcomp>`` with
  ``<elasticity young=E shear=G>`` (a discrete elastic rod, DER: bending
  k = E I / (l0 + l1) per interior vertex, torsion kt = G J / (l0 + l1) on
  per-edge twist hinge joints), section "circle" of the flex radius r,
  ``<edge equality="true">`` to make edges (softly) inextensible, and the base
  clamped with ``<pin id="0 1"/>`` on a clamp edge.  Its vertices are point
  masses on slide joints; the DER has no shear (the material frame follows
  the centreline tangent) and no stretching energy: extension is only
  resisted by the soft edge equality constraints.  Rod elasticity is not
  supported by the ``implicit``/``implicitfast`` integrators in 4.x (compile
  error), so the implicit integrator scanned for it is ``discrete``.
* ``chain`` -- an explicit rigid-body cable in the spirit of the removed
  composite cable (rigid segments joined at their ends), with MuJoCo joint
  springs instead of the plugin: 30 cylinder bodies of radius r, length ds
  and density rho (mass exactly rho pi r^2 L), each joined to its parent at
  its base by three hinges (two bending, k = E I / ds, one twist,
  kt = G J / ds); exactly inextensible and unshearable, and it has the
  segments' rotary inertia, which the point-mass flex lacks.  It runs under
  ``Euler``, ``implicitfast`` (and ``discrete``).  The tip load is a motor on
  a tip site with a world refsite, i.e. J_tip^T F at the end of the last
  segment (checked against mj_applyFT).

Clamp: by default (``--clamp ghost``) all 30 segments bend and the base joint
sits at the origin with the full stiffness E I / ds (flex: a clamp edge of
length ds inside the wall).  Both models then reduce, for small planar
bending, to a rigid-link chain whose tip deflection is
(1 + 3/(2N) + 1/(2N^2)) F L^3/(3 E I), i.e. +5.06 % at N = 30; ``halfcell``
gives the base joint half a Voronoi cell (+0.06 %), ``firstedge`` clamps the
first segment (-4.94 %; the first element is held
rigid, roughly what clamping its directors does in PyElastica).

Damping: flex vertex joints may not carry joint damping in 4.x, so each slide
dof gets a fixed tendon with damping alpha * m (mass-proportional; twist
hinges alpha * I_polar); the chain gets joint damping beta * k on every hinge
(stiffness-proportional).  Both default to critical damping of the first
bending mode.  The static answer does not depend on the damping, but the
scan does: implicit joint damping lets the chain pass at very large dt.

Run ``python3 benches/mujoco_cable.py --help`` for the options; ``--quick``
is a < 30 s smoke test, the full scan takes about 4 minutes on one core.
"""

import argparse
import json
import math
import os
import platform
import sys
import time

import numpy as np
import mujoco

# ----------------------------------------------------------------------------
# rod


def rod_parameters(n_seg=30):
    L = 0.1
    r = 0.009
    E = 5.0e4
    G = E / 3.0
    rho = 1040.5979
    A = math.pi * r * r
    I = math.pi * r ** 4 / 4.0
    J = 2.0 * I
    ds = L / n_seg
    # first clamped-free cantilever bending mode, Euler-Bernoulli
    beta1 = 1.8751040687119611
    omega1 = beta1 ** 2 / L ** 2 * math.sqrt(E * I / (rho * A))
    return dict(L=L, r=r, E=E, G=G, rho=rho, N=n_seg, A=A, I=I, J=J, EI=E * I,
                GJ=G * J, ds=ds, m_seg=rho * A * ds, mass=rho * A * L,
                omega1=omega1, f1_hz=omega1 / (2 * math.pi))


def analytic_tip_deflection(rod, fx):
    """Small-deflection Euler-Bernoulli cantilever, F L^3 / (3 E I)."""
    return fx * rod["L"] ** 3 / (3.0 * rod["EI"])


def discrete_ratio(rod, clamp):
    """Tip deflection of the discrete chain of rigid links with rotational
    springs (what both MuJoCo models reduce to for small planar bending)
    divided by the continuum F L^3 / (3 E I).

    ghost:     N joints at z = 0, ds, ..., (N-1) ds, each of stiffness E I / ds.
    halfcell:  same, but the base joint has 2 E I / ds (half Voronoi cell).
    firstedge: first segment clamped, N-1 joints at z = ds .. (N-1) ds.
    """
    n = rod["N"]
    s = sum(k * k for k in range(1, n))  # joints at z = ds .. (N-1) ds
    if clamp == "ghost":
        s += n * n
    elif clamp == "halfcell":
        s += n * n / 2.0
    return s / (n ** 3 / 3.0)


# ----------------------------------------------------------------------------
# models

HALFCELL_EPS = 1e-3  # clamp-edge length / ds for the "halfcell" flex clamp
# Edge equality constraints of the flex.  MuJoCo's default solref "0.02 1" lets this
# light, soft rod stretch by ~1% under Fx = 5 mN (tip 1.2% off the inextensible
# answer); this much stiffer setting leaves a max edge strain of ~3e-6.
EDGE_SOLREF = "0.001 1"
EDGE_SOLIMP = "0.99 0.999 0.001 0.5 2"


class Built:
    """A compiled model with the handles the runner needs."""

    def __init__(self, model, tip_fn, force_fn, info):
        self.model = model
        self.tip_fn = tip_fn        # tip_fn(data) -> xyz (after mj_kinematics)
        self.force_fn = force_fn    # force_fn(data, fx): apply the tip load
        self.info = info


def build_flex(rod, integrator, dt, alpha, clamp="ghost", edge_solref=EDGE_SOLREF,
               edge_solimp=EDGE_SOLIMP):
    """1D flexcomp with DER elasticity (MuJoCo 4.x cable)."""
    n, ds, r = rod["N"], rod["ds"], rod["r"]
    if clamp == "ghost":
        # clamp edge from z = -ds to 0 inside the wall, then N free segments.
        z = [-ds] + [i * ds for i in range(n + 1)]
    elif clamp == "halfcell":
        z = [-HALFCELL_EPS * ds] + [i * ds for i in range(n + 1)]
    elif clamp == "firstedge":
        z = [i * ds for i in range(n + 1)]
    else:
        raise ValueError(clamp)
    npt = len(z)
    pts = " ".join(f"0 0 {zi:.17g}" for zi in z)
    elem = " ".join(f"{i} {i + 1}" for i in range(npt - 1))
    xml = f"""<mujoco model="softrod_thesis_rod_flex">
  <option timestep="{dt:.17g}" gravity="0 0 0" integrator="{integrator}"/>
  <worldbody>
    <flexcomp name="rod" type="direct" dim="1" point="{pts}" element="{elem}"
              radius="{r:.17g}" mass="1">
      <edge equality="true" solref="{edge_solref}" solimp="{edge_solimp}"/>
      <elasticity young="{rod['E']:.17g}" shear="{rod['G']:.17g}" section="circle"/>
      <pin id="0 1"/>
      <contact contype="0" conaffinity="0" selfcollide="none"/>
    </flexcomp>
  </worldbody>
</mujoco>"""
    spec = mujoco.MjSpec.from_string(xml)
    # Lumped masses: every free interior vertex carries one segment mass, the
    # tip half of one; the base vertex (pinned, half a segment) does not move.
    # (flexcomp's own `mass` is split equally over all points, pinned ones
    # included, so it is overwritten here.)  Vertex joints may not carry
    # damping in 4.x, so the damping of each slide dof is a fixed tendon
    # on that joint: c = alpha * m (mass-proportional damping).
    m_seg = rod["m_seg"]
    moving_mass = 0.0
    tip_name = f"rod_{npt - 1}"
    for i in range(2, npt):
        b = spec.body(f"rod_{i}")
        mi = m_seg if i < npt - 1 else 0.5 * m_seg
        moving_mass += mi
        b.mass = mi
        b.inertia = [mi * ds * ds / 6.0] * 3  # irrelevant: slide joints only
        for ax, j in enumerate(b.joints):
            j.name = f"rod_{i}_slide{ax}"
            t = spec.add_tendon()
            t.name = f"damp_{i}_{ax}"
            t.damping = [alpha * mi, 0.0, 0.0]
            t.wrap_joint(j.name, 1.0)
    # per-edge twist bodies: polar inertia of one segment, m_seg r^2 / 2,
    # mass-proportional damping on the twist hinge with the same alpha.
    # lumped mass of the pinned rod points (not simulated): the base half-cell,
    # plus the whole next cell when the first segment is clamped
    clamped_mass = 0.5 * m_seg if clamp != "firstedge" else 1.5 * m_seg
    i_polar = 0.5 * m_seg * r * r
    ntwist = 0
    for b in spec.bodies:
        if b.name.startswith("rod_twist"):
            b.inertia = [i_polar] * 3
            for j in b.joints:
                j.damping = [alpha * i_polar, 0.0, 0.0]
            ntwist += 1
    model = spec.compile()  # raises ValueError for implicit/implicitfast
    tip_id = model.body(tip_name).id

    def tip_fn(d):
        return d.xpos[tip_id].copy()

    def force_fn(d, fx):
        # The tip vertex is the origin and centre of mass of its body (a point
        # mass), so xfrc_applied acts exactly at the tip point, no offset torque.
        d.xfrc_applied[tip_id, :] = 0.0
        d.xfrc_applied[tip_id, 0] = fx

    # the compiled DER stiffnesses, to check that young/shear are the moduli
    fb = model.flex_bending
    adr = int(model.flex_bendingadr[0])
    nrec = int(fb[adr])
    recs = fb[adr + 1: adr + 1 + 10 * nrec].reshape(nrec, 10)
    info = dict(
        kind="flex", npoints=npt, clamp=clamp, rest_z=z, nq=model.nq, nv=model.nv,
        n_twist_joints=ntwist, moving_mass=moving_mass,
        clamped_mass=clamped_mass,
        total_mass=moving_mass + clamped_mass,
        twist_polar_inertia=i_polar,
        tendon_damping_per_vertex_dof=[alpha * m_seg, alpha * 0.5 * m_seg],
        twist_joint_damping=alpha * i_polar,
        edge_equality_solref=model.eq_solref[0].tolist(),
        edge_equality_solimp=model.eq_solimp[0].tolist(),
        der_records=nrec,
        der_bend_k_compiled=[float(recs[:, 4].min()), float(recs[:, 4].max())],
        der_twist_k_compiled=[float(recs[:, 8].min()), float(recs[:, 8].max())],
        der_bend_k_expected_interior=rod["EI"] / (2 * ds),
        der_twist_k_expected_interior=rod["GJ"] / (2 * ds),
        xml=xml,
    )
    return Built(model, tip_fn, force_fn, info)


def build_chain(rod, integrator, dt, beta, clamp="ghost"):
    """Explicit rigid-body cable: cylinders + 3 spring hinges per joint."""
    n, ds, r, rho = rod["N"], rod["ds"], rod["r"], rod["rho"]
    kb = rod["EI"] / ds
    kt = rod["GJ"] / ds
    parts = []
    njoint = 0
    for i in range(n):
        pos = "0 0 0" if i == 0 else f"0 0 {ds:.17g}"
        parts.append(f'<body name="seg{i}" pos="{pos}">')
        if i == 0 and clamp == "firstedge":
            pass  # first segment welded to the world
        else:
            fac = 2.0 if (i == 0 and clamp == "halfcell") else 1.0
            for nm, axis, k in (("bx", "1 0 0", fac * kb), ("by", "0 1 0", fac * kb),
                                ("tz", "0 0 1", fac * kt)):
                parts.append(
                    f'<joint name="{nm}{i}" type="hinge" axis="{axis}" '
                    f'stiffness="{k:.17g}" damping="{beta * k:.17g}"/>')
                njoint += 1
        parts.append(
            f'<geom type="cylinder" size="{r:.17g} {ds / 2:.17g}" '
            f'pos="0 0 {ds / 2:.17g}" density="{rho:.17g}" contype="0" conaffinity="0"/>')
    parts.append(f'<site name="tip" pos="0 0 {ds:.17g}"/>')
    parts.append("</body>" * n)
    body_xml = "\n".join(parts)
    xml = f"""<mujoco model="softrod_thesis_rod_chain">
  <option timestep="{dt:.17g}" gravity="0 0 0" integrator="{integrator}"/>
  <worldbody>
    <site name="world_ref"/>
    {body_xml}
  </worldbody>
  <actuator>
    <!-- site transmission with a world refsite: a force of ctrl newtons along
         world x, applied at the tip site (J_tip^T F) -->
    <motor name="tipforce" site="tip" refsite="world_ref" gear="1 0 0 0 0 0"
           ctrllimited="false"/>
  </actuator>
</mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    site_id = model.site("tip").id
    last_body = model.body(f"seg{n - 1}").id

    def tip_fn(d):
        return d.site_xpos[site_id].copy()

    def force_fn(d, fx):
        d.ctrl[0] = fx

    # check the actuator against mj_applyFT at a random pose
    d = mujoco.MjData(model)
    rng = np.random.default_rng(1)
    d.qpos[:] = 0.05 * rng.standard_normal(model.nq)
    d.ctrl[0] = 0.3
    mujoco.mj_forward(model, d)
    q = np.zeros(model.nv)
    mujoco.mj_applyFT(model, d, np.array([0.3, 0.0, 0.0]), np.zeros(3),
                      d.site_xpos[site_id].copy(), last_body, q)
    act_err = float(np.abs(d.qfrc_actuator - q).max() / np.abs(q).max())
    info = dict(
        kind="chain", clamp=clamp, nq=model.nq, nv=model.nv, n_hinges=njoint,
        total_mass=float(model.body_mass.sum()),
        bend_joint_stiffness=kb, twist_joint_stiffness=kt,
        bend_joint_damping=beta * kb, twist_joint_damping=beta * kt,
        tip_actuator_vs_applyFT_relerr=act_err,
        xml=xml,
    )
    return Built(model, tip_fn, force_fn, info)


def build(kind, rod, integrator, dt, damp, clamp):
    if kind == "flex":
        return build_flex(rod, integrator, dt, damp["flex_alpha"], clamp,
                          damp["edge_solref"], damp["edge_solimp"])
    return build_chain(rod, integrator, dt, damp["chain_beta"], clamp)


# ----------------------------------------------------------------------------
# running

_MJ_MESSAGES = []


def _capture_mujoco_warning(msg):
    """mju_user_warning handler: keep MuJoCo's warning text instead of printing it."""
    _MJ_MESSAGES.append(str(msg).strip())


def warnings_of(d):
    out = {}
    for k in range(len(d.warning)):
        if d.warning[k].number:
            out[mujoco.mjtWarning(k).name] = int(d.warning[k].number)
    return out


SAMPLE_EVERY = 0.1  # s, tip samples for the trajectory error


def run_once(b, d, fx, dt, nstep):
    """Reset, load, step nstep times; only mj_step is timed.

    Steps in chunks of SAMPLE_EVERY when that is a whole number of steps and
    records the tip after each chunk.  Returns (wall, final tip, samples)."""
    m = b.model
    mujoco.mj_resetData(m, d)
    b.force_fn(d, fx)
    k = SAMPLE_EVERY / dt
    chunk = int(round(k))
    if abs(k - chunk) > 1e-6 * k or nstep % chunk:
        chunk = nstep
    wall = 0.0
    samples = []
    done = 0
    while done < nstep:
        n = min(chunk, nstep - done)
        t0 = time.perf_counter()
        mujoco.mj_step(m, d, n)
        wall += time.perf_counter() - t0
        done += n
        mujoco.mj_kinematics(m, d)  # outside the timed region; no effect on the state
        samples.append([done * dt] + b.tip_fn(d).tolist())
    return wall, np.array(samples[-1][1:]), samples


def max_edge_strain(b, d, rod):
    """Largest |l/l0 - 1| over the free edges of the flex (0 for the chain)."""
    if b.info["kind"] != "flex":
        return 0.0
    m = b.model
    mujoco.mj_kinematics(m, d)
    z0 = np.array(b.info["rest_z"])
    vb = m.flex_vertbodyid[m.flex_vertadr[0]: m.flex_vertadr[0] + m.flex_vertnum[0]]
    p = np.array([[0.0, 0.0, z0[k]] if bid == 0 else d.xpos[bid] for k, bid in enumerate(vb)])
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    rest = np.diff(z0)
    free = rest > 0.5 * rod["ds"]
    return float(np.max(np.abs(seg[free] / rest[free] - 1.0)))


def simulate(kind, rod, integrator, dt, T, fx, damp, clamp, repeats,
             repeat_budget):
    nstep = int(round(T / dt))
    row = dict(model=kind, integrator=integrator, dt=dt, nsteps=nstep,
               T=nstep * dt)
    try:
        b = build(kind, rod, integrator, dt, damp, clamp)
    except ValueError as e:
        row.update(status="unsupported", stable=False, error=str(e).strip(),
                   tip=None, wall_best_s=None, wall_per_sim_s=None, repeats=0)
        return row
    m = b.model
    d = mujoco.MjData(m)
    walls = []
    tip = None
    warn = {}
    for rep in range(max(1, repeats)):
        del _MJ_MESSAGES[:]
        wall, tip_r, samples_r = run_once(b, d, fx, dt, nstep)
        walls.append(wall)
        if rep == 0:
            tip = tip_r
            samples = samples_r
            messages = sorted(set(_MJ_MESSAGES))
            warn = warnings_of(d)
            strain = max_edge_strain(b, d, rod) if np.all(np.isfinite(tip)) else float("nan")
            finite = bool(np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel)))
        elif not np.array_equal(tip_r, tip):
            row["repeat_mismatch"] = True
        if wall > repeat_budget:
            break
    reasons = []
    if not finite or not np.all(np.isfinite(tip)):
        reasons.append("nan/inf")
    if warn:
        reasons.append("warning:" + ",".join(f"{k}x{v}" for k, v in warn.items()))
    if np.all(np.isfinite(tip)) and np.linalg.norm(tip) >= 2 * rod["L"]:
        reasons.append("|tip|>=2L")
    best = min(walls)
    row.update(status="ok" if not reasons else "unstable", stable=not reasons,
               reasons=reasons, warnings=warn, mujoco_messages=messages,
               tip=[float(v) for v in tip], max_edge_strain=strain, samples=samples,
               wall_best_s=best, wall_all_s=walls, repeats=len(walls),
               wall_per_sim_s=best / (nstep * dt), us_per_step=1e6 * best / nstep)
    return row


# ----------------------------------------------------------------------------
# checks

def run_loaded(kind, rod, fx, T, dt, damp, clamp):
    """Build the model (Euler), apply the tip force and step to T: (build, data, steps, tip)."""
    b = build(kind, rod, "Euler", dt, damp, clamp)
    d = mujoco.MjData(b.model)
    n = int(round(T / dt))
    mujoco.mj_resetData(b.model, d)
    b.force_fn(d, fx)
    mujoco.mj_step(b.model, d, n)
    mujoco.mj_kinematics(b.model, d)
    return b, d, n, b.tip_fn(d)


def settle_check(kind, rod, fx, T, dt, damp, clamp, factor):
    """Tip at T vs. the static equilibrium, taken as the tip after factor*T."""
    b, d, n1, tip_T = run_loaded(kind, rod, fx, T, dt, damp, clamp)
    m = b.model
    n2 = int(round((factor - 1.0) * T / dt))
    mujoco.mj_step(m, d, n2)
    mujoco.mj_kinematics(m, d)
    tip_inf = b.tip_fn(d)
    rest = np.array([0.0, 0.0, rod["L"]])
    rel = float(np.linalg.norm(tip_T - tip_inf) / np.linalg.norm(tip_inf - rest))
    return dict(model=kind, integrator="Euler", dt=dt, fx=fx, T=n1 * dt,
                T_static=(n1 + n2) * dt, tip_T=tip_T.tolist(),
                tip_static=tip_inf.tolist(), rel_diff=rel, passed=rel <= 1e-4,
                warnings=warnings_of(d)), b.info


def analytic_check(kind, rod, fx, T, dt, damp, clamp):
    b, d, n, tip = run_loaded(kind, rod, fx, T, dt, damp, clamp)
    delta = analytic_tip_deflection(rod, fx)
    ratio = float(tip[0] / delta)
    disc = discrete_ratio(rod, clamp)
    return dict(model=kind, integrator="Euler", dt=dt, fx=fx, T=n * dt,
                tip=tip.tolist(), tip_dx=float(tip[0]), analytic=delta,
                ratio=ratio, rel_err_vs_continuum=ratio - 1.0,
                discrete_chain_ratio=disc, rel_err_vs_discrete_chain=ratio / disc - 1.0,
                warnings=warnings_of(d))


def _finite_or_none(x):
    """JSON-safe copy: non-finite floats become null."""
    if isinstance(x, dict):
        return {k: _finite_or_none(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_finite_or_none(v) for v in x]
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, np.integer):
        return int(x)
    return x


NOTES = [
    "mujoco.elasticity.cable and <composite> were removed in MuJoCo 4.x (4.1.0 changelog, "
    "Deformables, breaking change 9); 'flex' is their replacement, a 1D flexcomp with "
    "<elasticity young shear> (discrete elastic rod), 'chain' an explicit rigid-body cable.",
    "flex: bending k = E I/(l0+l1), torsion kt = G J/(l0+l1) per interior vertex; no shear "
    "(unshearable by construction); no stretching energy, extension only resisted by the soft "
    "edge equality constraints (see max_edge_strain).",
    "flex: rod elasticity is not supported under implicit/implicitfast (compile error); its "
    "implicit integrator is 'discrete'.",
    "chain: exactly inextensible and unshearable; stiffness-proportional joint damping is "
    "implicit under Euler/implicitfast, which keeps it stable far beyond the explicit "
    "stiffness limit.",
    "the pass criterion tests only the settled tip at T; traj_err measures the transient.",
]


def traj_error(samples, ref_samples, scale):
    """Max over common sample times of |tip - tip_ref| / scale (None if unsampled)."""
    ref = {round(s[0], 9): np.array(s[1:]) for s in ref_samples}
    errs = [np.linalg.norm(np.array(s[1:]) - ref[round(s[0], 9)]) for s in samples
            if round(s[0], 9) in ref]
    if len(errs) < 2 or not np.all(np.isfinite(errs)):
        return None if len(errs) < 2 else float("inf")
    return float(max(errs) / scale)


# ----------------------------------------------------------------------------
# main

FULL_DTS = [1e-5, 2e-5, 5e-5, 1e-4, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2, 2e-2]
QUICK_DTS = [1e-4, 2e-3, 2e-2]
DEFAULT_INTEGRATORS = {"flex": ["Euler", "implicitfast", "discrete"],
                       "chain": ["Euler", "implicitfast"]}


def fmt_xyz(v, digits=12):
    return "(" + ", ".join(f"{x:.{digits}f}" for x in v) + ")"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fx", type=float, default=0.005, help="tip force along x, N (default 0.005)")
    ap.add_argument("--T", type=float, default=3.0, help="simulated time, s (default 3)")
    ap.add_argument("--json", default=None, help="write everything to this JSON file")
    ap.add_argument("--quick", action="store_true",
                    help=f"smoke test: dts {QUICK_DTS}, 1 repeat, shorter checks")
    ap.add_argument("--models", default="flex,chain",
                    help="comma list of flex,chain (default both)")
    ap.add_argument("--integrators", default=None,
                    help="comma list applied to every model (default: flex Euler,implicitfast,"
                         "discrete; chain Euler,implicitfast)")
    ap.add_argument("--dts", default=None, help="comma list of time steps overriding the grid")
    ap.add_argument("--clamp", default="ghost", choices=["ghost", "halfcell", "firstedge"],
                    help="base clamp discretisation (default ghost: N free segments, base joint "
                         "at the origin with a full-segment stiffness)")
    ap.add_argument("--repeats", type=int, default=3, help="timing repeats, best taken (default 3)")
    ap.add_argument("--repeat-budget", type=float, default=3.0,
                    help="skip further repeats of a run whose single wall time exceeds this, s "
                         "(default 3; keeps the small-dt rows affordable)")
    ap.add_argument("--alpha", type=float, default=None,
                    help="flex mass-proportional damping rate, 1/s (default 2*omega1)")
    ap.add_argument("--beta", type=float, default=None,
                    help="chain stiffness-proportional joint damping time, s (default 2/omega1)")
    ap.add_argument("--edge-solref", default=EDGE_SOLREF,
                    help=f'flex edge-equality solref (default "{EDGE_SOLREF}"; MuJoCo default "0.02 1")')
    ap.add_argument("--edge-solimp", default=EDGE_SOLIMP,
                    help=f'flex edge-equality solimp (default "{EDGE_SOLIMP}")')
    ap.add_argument("--check-fx", type=float, default=1e-5, help="load of the analytical check, N")
    args = ap.parse_args(argv)
    previous_handler = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(_capture_mujoco_warning)
    try:
        return _main(args, ap)
    finally:
        mujoco.set_mju_user_warning(previous_handler)


def _main(args, ap):

    rod = rod_parameters(30)
    damp = dict(flex_alpha=args.alpha if args.alpha is not None else 2.0 * rod["omega1"],
                chain_beta=args.beta if args.beta is not None else 2.0 / rod["omega1"],
                edge_solref=args.edge_solref, edge_solimp=args.edge_solimp)
    models = [s.strip() for s in args.models.split(",") if s.strip()]
    for k in models:
        if k not in ("flex", "chain"):
            ap.error(f"unknown model {k}")
    if args.dts:
        dts = sorted(float(x) for x in args.dts.split(","))
    else:
        dts = QUICK_DTS if args.quick else FULL_DTS
    repeats = 1 if args.quick else args.repeats
    dt_check = 1e-4
    settle_factor = 2.0 if args.quick else 4.0
    T, fx = args.T, args.fx
    rest = np.array([0.0, 0.0, rod["L"]])
    t_start = time.perf_counter()
    load0 = os.getloadavg()

    print(f"MuJoCo {mujoco.__version__} ({mujoco.__file__})")
    print(f"machine: {platform.machine()}, {os.cpu_count()} cpus, load average at start "
          f"{load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}; MuJoCo steps on one thread")
    print("rod: L=%.4g m r=%.4g m E=%.6g Pa G=E/3=%.6g Pa rho=%.8g kg/m^3 N=%d ds=%.6g m"
          % (rod["L"], rod["r"], rod["E"], rod["G"], rod["rho"], rod["N"], rod["ds"]))
    print("     EI=%.6e N m^2  GJ=%.6e N m^2  rho*A*L=%.9e kg  omega1=%.4f rad/s (f1=%.4f Hz)"
          % (rod["EI"], rod["GJ"], rod["mass"], rod["omega1"], rod["f1_hz"]))
    print(f"load: Fx={fx:g} N at the tip, held from t=0; T={T:g} s; "
          f"small-deflection estimate F L^3/(3EI) = {analytic_tip_deflection(rod, fx) * 1e3:.4f} mm")
    print(f"clamp discretisation: {args.clamp}")
    print("damping: flex: mass-proportional, alpha=%.6g 1/s (fixed tendon per vertex slide dof, "
          "c = alpha*m; twist hinges c = alpha*I_polar)" % damp["flex_alpha"])
    print("         chain: stiffness-proportional joint damping, beta=%.6g s (c = beta*k per hinge)"
          % damp["chain_beta"])
    print("         (both = critical damping of the first bending mode)")
    print("note: mujoco.elasticity.cable and <composite> were removed in MuJoCo 4.x; "
          "'flex' is the 4.x cable (1D flexcomp DER), 'chain' the explicit-body cable")

    result = dict(mujoco_version=mujoco.__version__, python=sys.version.split()[0],
                  machine=dict(arch=platform.machine(), cpus=os.cpu_count(),
                               loadavg_start=list(load0)),
                  rod=rod, load=dict(fx=fx, T=T), clamp=args.clamp, damping=damp,
                  dts=dts, repeats=repeats, repeat_budget_s=args.repeat_budget,
                  quick=args.quick, models={}, checks={}, rows=[], chosen={}, converged={})

    # ---- model construction and checks
    for kind in models:
        sc, info = settle_check(kind, rod, fx, T, dt_check, damp, args.clamp, settle_factor)
        ac = analytic_check(kind, rod, args.check_fx, T, dt_check, damp, args.clamp)
        result["models"][kind] = info
        result["checks"][kind] = dict(settle=sc, analytic=ac)
        print(f"\n[{kind}] nq={info['nq']} nv={info['nv']}")
        if kind == "flex":
            print("  built as 1D <flexcomp type=direct> %d points, <elasticity young=%g shear=%g "
                  "section=circle>, radius=%g, <edge equality=true solref=%s solimp=%s>, "
                  "<pin id='0 1'/>, %d twist hinges"
                  % (info["npoints"], rod["E"], rod["G"], rod["r"], info["edge_equality_solref"],
                     info["edge_equality_solimp"], info["n_twist_joints"]))
            print("  compiled DER stiffness: bend k in [%.6e, %.6e] (E I/(l0+l1) interior = %.6e), "
                  "twist kt in [%.6e, %.6e] (G J/(l0+l1) = %.6e)"
                  % (*info["der_bend_k_compiled"], info["der_bend_k_expected_interior"],
                     *info["der_twist_k_compiled"], info["der_twist_k_expected_interior"]))
            print("  mass: moving vertices %.9e + pinned (clamped) lumped mass %.9e = %.9e kg vs "
                  "rho*pi*r^2*L = %.9e kg (rel %.1e)"
                  % (info["moving_mass"], info["clamped_mass"], info["total_mass"],
                     rod["mass"], info["total_mass"] / rod["mass"] - 1))
        else:
            print("  built as %d cylinder bodies (r=%g, length ds, density rho), %d spring hinges "
                  "(bend k=EI/ds=%.6e, twist kt=GJ/ds=%.6e), tip force = motor on tip site with "
                  "world refsite (vs mj_applyFT rel err %.1e)"
                  % (rod["N"], rod["r"], info["n_hinges"], info["bend_joint_stiffness"],
                     info["twist_joint_stiffness"], info["tip_actuator_vs_applyFT_relerr"]))
            print("  mass: sum of bodies %.9e kg vs rho*pi*r^2*L = %.9e kg (rel %.1e)"
                  % (info["total_mass"], rod["mass"], info["total_mass"] / rod["mass"] - 1))
        print("  analytic check (Fx=%g N, Euler dt=%g, T=%g): tip dx=%.6e m vs F L^3/(3EI)=%.6e m:"
              " ratio %.6f, rel err %+.3f%%; discrete rigid-link theory ratio %.6f "
              "(MuJoCo vs it: %+.2e)"
              % (ac["fx"], ac["dt"], ac["T"], ac["tip_dx"], ac["analytic"], ac["ratio"],
                 100 * ac["rel_err_vs_continuum"], ac["discrete_chain_ratio"],
                 ac["rel_err_vs_discrete_chain"]))
        print("  settle check (Fx=%g, Euler dt=%g): |tip(%g s) - tip(%g s)| / |tip - rest| = %.2e "
              "-> %s (limit 1e-4)" % (sc["fx"], sc["dt"], sc["T"], sc["T_static"], sc["rel_diff"],
                                       "PASS" if sc["passed"] else "FAIL"))

    # ---- time-step scan
    print(f"\ntime-step scan to T={T:g} s, Fx={fx:g} N, best of {repeats} "
          f"(fewer if one run > {args.repeat_budget:g} s)")
    print("rel err = |tip(T) - tip_conv| / |tip_conv - tip_rest| (pass: stable and <= 1%%); "
          "traj err = the same, max over samples every %g s (not a pass criterion); "
          "strain = max |edge length / rest - 1| (flex)" % SAMPLE_EVERY)
    hdr = ("model", "integrator", "dt", "status", "tip x", "tip z", "rel err", "pass",
           "traj err", "strain", "wall/sim s", "us/step", "rep")
    line = "%-5s %-12s %8s %-10s %16s %16s %9s %4s %9s %8s %11s %9s %3s"
    for kind in models:
        integs = ([s.strip() for s in args.integrators.split(",")] if args.integrators
                  else DEFAULT_INTEGRATORS[kind])
        for integ in integs:
            rows = []
            for dt in dts:
                row = simulate(kind, rod, integ, dt, T, fx, damp, args.clamp, repeats,
                               args.repeat_budget)
                rows.append(row)
                if row["status"] == "unsupported":
                    break  # the same compile error for every dt
            ok = [r for r in rows if r["stable"]]
            conv = None
            if ok:
                ref = min(ok, key=lambda r: r["dt"])
                conv = np.array(ref["tip"])
                scale = float(np.linalg.norm(conv - rest))
                for r in rows:
                    if r["tip"] is not None and np.all(np.isfinite(r["tip"])):
                        err = float(np.linalg.norm(np.array(r["tip"]) - conv))
                        r["abs_err"] = err
                        r["rel_err"] = err / scale
                        r["passes"] = bool(r["stable"] and r["rel_err"] <= 0.01)
                        r["traj_err"] = traj_error(r["samples"], ref["samples"], scale)
                    else:
                        r["abs_err"] = r["rel_err"] = r["traj_err"] = None
                        r["passes"] = False
                result["converged"][f"{kind}/{integ}"] = dict(
                    dt=ref["dt"], tip=conv.tolist(), tip_str=[f"{v:.12f}" for v in conv],
                    deflection=scale)
            else:
                for r in rows:
                    r["passes"] = False
            print()
            print(line % hdr)
            for r in rows:
                if r["status"] == "unsupported":
                    print(f"{kind:5s} {integ:12s} {'all':>8s} unsupported: {r['error']}")
                    continue
                tx = "%16.12f" % r["tip"][0] if np.isfinite(r["tip"][0]) else "%16s" % "nan"
                tz = "%16.12f" % r["tip"][2] if np.isfinite(r["tip"][2]) else "%16s" % "nan"
                re = "%9.2e" % r["rel_err"] if r.get("rel_err") is not None else "%9s" % "-"
                te = "%9.2e" % r["traj_err"] if r.get("traj_err") is not None else "%9s" % "-"
                st = "%8.1e" % r["max_edge_strain"] if np.isfinite(r["max_edge_strain"]) else "nan"
                print(line % (kind, integ, "%g" % r["dt"], r["status"], tx, tz, re,
                              "yes" if r["passes"] else "no", te, st, "%.4g" % r["wall_per_sim_s"],
                              "%.2f" % r["us_per_step"], r["repeats"]))
                if r["reasons"]:
                    print("      ", "; ".join(r["reasons"] + r["mujoco_messages"][:1]))
                elif r["max_edge_strain"] > 0.01:
                    print("       no MuJoCo warning, but the edges stretched by %.0f%%: an unstable "
                          "step bounded by the edge constraints" % (100 * r["max_edge_strain"]))
            passing = [r for r in rows if r.get("passes")]
            key = f"{kind}/{integ}"
            if passing:
                best = max(passing, key=lambda r: r["dt"])
                smaller_fail = [r["dt"] for r in rows if r["dt"] < best["dt"] and not r["passes"]]
                result["chosen"][key] = dict(best, non_monotone_failures_below=smaller_fail)
                print(f"  -> {key}: largest passing dt = {best['dt']:g} s, wall {best['wall_per_sim_s']:.4g}"
                      f" s per simulated s ({best['us_per_step']:.2f} us/step), rel err "
                      f"{best['rel_err']:.2e}" + (f"; NOTE smaller dts failing: {smaller_fail}"
                                                   if smaller_fail else ""))
            else:
                result["chosen"][key] = None
                print(f"  -> {key}: no passing dt")
            if conv is not None:
                print(f"  converged tip ({key}, dt={result['converged'][key]['dt']:g}) = {fmt_xyz(conv)}")
            result["rows"].extend(rows)

    # ---- summary
    print("\nsummary: largest passing dt (|tip - tip_conv| <= 1% of the deflection)")
    for key, best in result["chosen"].items():
        if best:
            print(f"  {key:20s} dt={best['dt']:<8g} wall/sim={best['wall_per_sim_s']:.4g} s/s "
                  f"tip={fmt_xyz(best['tip'])}")
        else:
            print(f"  {key:20s} none")
    keys = list(result["converged"])
    if len(keys) > 1:
        print("converged tips:")
        c0 = np.array(result["converged"][keys[0]]["tip"])
        for k in keys:
            c = np.array(result["converged"][k]["tip"])
            print(f"  {k:20s} {fmt_xyz(c)}  |diff to {keys[0]}| = {np.linalg.norm(c - c0):.3e} m")
    load1 = os.getloadavg()
    result["machine"]["loadavg_end"] = list(load1)
    result["elapsed_s"] = time.perf_counter() - t_start
    print(f"elapsed {result['elapsed_s']:.1f} s; load average at end {load1[0]:.2f}")
    if args.json:
        for info in result["models"].values():
            info.pop("xml", None)
        # keep one XML per model (at the first dt) for reproducibility
        for kind in models:
            b = build(kind, rod, "Euler", dts[0], damp, args.clamp)
            result["models"][kind]["xml_example"] = b.info["xml"]
        result["notes"] = NOTES
        with open(args.json, "w") as f:
            json.dump(_finite_or_none(result), f, indent=1, allow_nan=False)
        print(f"wrote {args.json}")
    return result


if __name__ == "__main__":
    main()
