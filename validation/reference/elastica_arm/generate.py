"""Reference runs of the Elastica RL benchmark's Gymnasium port (gym-softrobot 0.3.0 on
PyElastica 1.0) for softrod's cross-check (validation/tests/suite/elastica_arm.rs).

    python3 -m venv /tmp/gsr && /tmp/gsr/bin/pip install gym-softrobot==0.3.0
    /tmp/gsr/bin/python validation/reference/elastica_arm/generate.py

Writes, next to this script (data/):
- muscle_torques.json: the port's MuscleTorquesWithVaryingBetaSplines applied to a stand-in rod
  (given element lengths, so the cumulative arc lengths pass the rod's end), per direction;
- <case>_<name>.csv.gz: one episode of the port's env under a given action sequence, a row per
  action: the action, then what the env returned (reward, terminated, truncated, observation),
  the tip and, for tracking, the target. The first row (step 0) is the reset observation.
- episodes.json: each episode's seed, the tracking path's draws (replayed from the env's own
  generator and checked against the path it built) and its row count.
Deterministic: a second run writes the same bytes.
"""

import gzip
import json
import os
import sys
import warnings

import numpy as np

warnings.filterwarnings("ignore")
import gymnasium as gym  # noqa: E402
import gym_softrobot  # noqa: E402,F401
from gym_softrobot.utils.custom_elastica.muscle_torque import (  # noqa: E402
    MuscleTorquesWithVaryingBetaSplines,
)

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "data")


def r(x):
    return repr(float(x))


def muscle_torques():
    """The port's torque field on given lengths, for p = 2, 4, 6 control points."""
    cases = []
    rng = np.random.default_rng(20261224)
    for p, n in [(2, 20), (4, 40), (6, 40), (6, 50)]:
        points = rng.uniform(-1.0, 1.0, size=p)
        # Stretched and uneven elements: their sum passes L = 1000 (the spline extrapolates).
        lengths = 1000.0 / n * (1.0 + 0.05 * rng.uniform(-1.0, 1.0, size=n) + 0.02)

        class Rod:
            pass

        rod = Rod()
        rod.lengths = lengths
        out = {}
        for direction, row in [("normal", 0), ("binormal", 1), ("tangent", 2)]:
            rod.external_torques = np.zeros((3, n))
            m = MuscleTorquesWithVaryingBetaSplines(
                base_length=1000.0,
                number_of_control_points=p,
                points_func_array=list(points),
                muscle_torque_scale=1e9,
                direction=direction,
                step_skip=1,
                max_rate_of_change_of_activation=np.inf,
            )
            m.apply_torques(rod, 0.0)
            assert np.all(rod.external_torques[[i for i in range(3) if i != row]] == 0.0)
            out[direction] = [r(t) for t in rod.external_torques[row]]
        cases.append({"points": [r(v) for v in points], "lengths": [r(v) for v in lengths], "scale": r(1e9), "torques": out})
    return cases


def replay_path(seed, env):
    """The tracking path's draws, made again from a generator seeded as gymnasium seeds the env's."""
    g = np.random.default_rng(seed)
    offset = g.random() * 3600
    freqs, signs = [], []
    for _ in range(3):
        freqs.append([g.uniform(2, 5) * 0.025 * env.target_v_scale for _ in range(3)])
        signs.append(float(g.integers(0, 2) * 2 - 1))
    # The same path as the env's (its formula, our draws): checked exactly.
    end_time = env.max_episode_final_time * 1.1
    numpoints = np.rint(1 / env.sim_dt * end_time).astype(int)
    t = np.array([end_time * float(i) / (numpoints - 1) for i in range(numpoints)]) + offset
    amp = [0.8, 0.4, 0.8]
    for a in range(3):
        f = freqs[a]
        x = signs[a] * amp[a] * np.sin(2 * np.pi * f[0] * t) * np.sin(2 * np.pi * f[1] * t) * np.sin(2 * np.pi * f[2] * t) * 1000
        if a == 1:
            x += 0.4
        assert np.array_equal(x, env.wsol[:, a]), "the replayed draws do not make the env's path"
    return {"offset": r(offset), "frequencies": [[r(v) for v in f] for f in freqs], "signs": signs}


def actions(kind, n, dim, seed):
    g = np.random.default_rng(seed)
    if kind == "uniform0.2":
        return 0.2 * g.uniform(-1.0, 1.0, size=(n, dim))
    if kind == "uniform1":
        return g.uniform(-1.0, 1.0, size=(n, dim))
    if kind == "walk":
        # A random walk of the control points, each step N(0, 0.05^2), kept in [-0.7, 0.7].
        a = np.zeros((n, dim))
        cur = np.zeros(dim)
        for k in range(n):
            cur = np.clip(cur + 0.05 * g.standard_normal(dim), -0.7, 0.7)
            a[k] = cur
        return a
    if kind == "push":
        # Toward the obstacles: the control points held at +0.6 (+ small noise), so the arm
        # bends to -x into the cylinders and stays pressed on them.
        return np.clip(0.6 + 0.05 * g.standard_normal((n, dim)), -1.0, 1.0)
    raise ValueError(kind)


def overlaps(env):
    """Whether a node of the arm is closer to a cylinder's axis than the two radii."""
    x = env.shearable_rod.position_collection.T
    for c in env.obstacles[-env.number_of_obstacles:]:
        d = c.director_collection[2, :, 0]
        start = c.position_collection[:, 0] - 0.5 * c.length * d
        s = np.clip((x - start) @ d, 0.0, c.length)
        dist = np.linalg.norm(x - (start + s[:, None] * d), axis=1)
        if np.any(dist < env.radius + c.radius):
            return True
    return False


def replay_cylinders(seed, env):
    """Case 4's cylinders, drawn again from a generator seeded as the env's; checked against the
    axis samples the env observes."""
    g = np.random.default_rng(seed)
    out = []
    for i in range(env.number_of_obstacles):
        alpha = g.uniform(np.pi / 3.0, 2.0 * np.pi / 3.0)
        beta = g.uniform(np.pi / 3.0, 2.0 * np.pi / 3.0)
        direction = np.array([np.cos(alpha) * np.cos(beta), -np.sin(alpha), np.cos(alpha) * np.sin(beta)])
        direction /= np.linalg.norm(direction)
        midpoint = np.array([g.uniform(-550.0, -400.0), env.target_location[1], g.uniform(0.0, 1000.0)])
        start = midpoint - 500.0 * direction
        assert np.array_equal(start, env.obstacle_state[i, 0]), "the replayed draws do not make the env's cylinders"
        out.append({"start": [r(v) for v in start], "direction": [r(v) for v in direction], "length": r(1000.0), "radius": r(30.0)})
    return out


EPISODES = [
    # (env id, file name, seed, action kind, action seed)
    ("ElasticaArmTracking-v0", "tracking_uniform", 0, "uniform0.2", 100),
    ("ElasticaArmTracking-v0", "tracking_walk", 1, "walk", 101),
    ("ElasticaArmTracking-v0", "tracking_blowup", 2, "uniform1", 102),
    ("ElasticaArmReach-v0", "reach_uniform", 0, "uniform0.2", 200),
    ("ElasticaArmReach-v0", "reach_walk", 3, "walk", 201),
    ("ElasticaArmObstacle-v0", "obstacle_walk", 0, "walk", 300),
    ("ElasticaArmObstacle-v0", "obstacle_push", 0, "push", 301),
    ("ElasticaArmObstacleRandom-v0", "obstacle_random_walk", 4, "walk", 400),
    ("ElasticaArmObstacleRandom-v0", "obstacle_random_push", 5, "push", 401),
    # The same with PyElastica's rod-cylinder AABB pruning off (see unpruned()).
    ("ElasticaArmObstacleRandom-v0", "obstacle_random_push_unpruned", 5, "push", 401),
]


class unpruned:
    """PyElastica's broad phase for rod-cylinder contact off, inside the block.

    `_prune_using_aabbs_rod_cylinder` bounds the cylinder by |Q^T (r, r, L/2)| per axis, the
    absolute value of a signed sum, where a box containing the cylinder needs sum_j |Q_ji| dims_j:
    for a tilted cylinder the signed terms cancel and the box is too small, so contacts that
    overlap are skipped. The narrow phase (`_calculate_contact_forces_rod_cylinder`) acts only
    on overlapping elements, so without the prune the contact is the model's, everywhere."""

    def __enter__(self):
        import elastica.contact_forces as cf

        self.cf, self.saved = cf, cf._prune_using_aabbs_rod_cylinder
        cf._prune_using_aabbs_rod_cylinder = lambda *args: 0

    def __exit__(self, *exc):
        self.cf._prune_using_aabbs_rod_cylinder = self.saved


def episode(env_id, name, seed, kind, action_seed):
    env = gym.make(env_id)
    u = env.unwrapped
    obs, _ = env.reset(seed=seed)
    dim = env.action_space.shape[0]
    acts = actions(kind, 500, dim, action_seed)
    meta = {"env": env_id, "seed": seed, "actions": kind, "action_seed": action_seed}
    if env_id == "ElasticaArmTracking-v0":
        meta["path"] = replay_path(seed, u)
    if env_id == "ElasticaArmObstacleRandom-v0":
        meta["cylinders"] = replay_cylinders(seed, u)
    rows = []
    header = ["step"] + [f"a{i}" for i in range(dim)] + ["reward", "terminated", "truncated"] + [f"o{i}" for i in range(len(obs))] + ["tip_x", "tip_y", "tip_z"]
    tip = u.shearable_rod.position_collection[:, -1]
    rows.append([0] + [""] * dim + ["", "", ""] + [r(v) for v in obs] + [r(v) for v in tip])
    touched = False
    for k in range(500):
        obs, reward, term, trunc, _ = env.step(acts[k])
        if env_id.startswith("ElasticaArmObstacle"):
            touched |= overlaps(u)
        tip = u.shearable_rod.position_collection[:, -1]
        rows.append([k + 1] + [r(v) for v in acts[k]] + [r(reward), int(term), int(trunc)] + [r(v) for v in obs] + [r(v) for v in tip])
        if term or trunc:
            break
    text = ",".join(header) + "\n" + "".join(",".join(str(v) for v in row) + "\n" for row in rows)
    # gzip without a timestamp, so a second run writes the same bytes.
    with open(os.path.join(OUT, f"{name}.csv.gz"), "wb") as raw, gzip.GzipFile(fileobj=raw, mode="wb", mtime=0, filename="") as f:
        f.write(text.encode())
    meta["rows"] = len(rows)
    if env_id.startswith("ElasticaArmObstacle"):
        # Whether the episode touched a cylinder: the port's contact forces on them.
        meta["touched"] = bool(touched)
    print(f"{name}: {len(rows) - 1} steps, terminated {bool(term)}, truncated {bool(trunc)}", file=sys.stderr)
    return name, meta


def main():
    os.makedirs(OUT, exist_ok=True)
    with open(os.path.join(OUT, "muscle_torques.json"), "w") as f:
        json.dump(muscle_torques(), f, indent=1)
    meta = {}
    for e in EPISODES:
        if e[1].endswith("_unpruned"):
            with unpruned():
                name, m = episode(*e)
            m["pyelastica_pruning"] = False
        else:
            name, m = episode(*e)
        meta[name] = m
    from importlib.metadata import version

    meta["versions"] = {p: version(p) for p in ["gym-softrobot", "pyelastica", "numpy", "scipy", "numba"]}
    with open(os.path.join(OUT, "episodes.json"), "w") as f:
        json.dump(meta, f, indent=1, sort_keys=True)


if __name__ == "__main__":
    main()
