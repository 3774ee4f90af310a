"""Reference runs of the Elastica RL benchmark's original cases 1 and 2 (GazzolaLab/Elastica-RL-control,
`Case{1,2}/set_environment.py`, the code behind the paper's curves) for softrod's cross-check
(validation/src/elastica_original.rs).

The environment is the repository's own code, run from a clone (it is not on a package index
and is not copied here):

    git clone https://github.com/GazzolaLab/Elastica-RL-control /tmp/erl
    git -C /tmp/erl checkout 1e708f889b81c572ba4d78d2df7213688e0e7ee3
    python3 -m venv /tmp/pe01 && /tmp/pe01/bin/pip install "pyelastica==0.1.0.post5" "numpy<2"
    /tmp/pe01/bin/python validation/reference/elastica_original/generate.py --repo /tmp/erl

PyElastica 0.1.0.post5 is the version its requirements.txt pins (the code does not run on 0.2:
its boundary-condition and rod-factory interfaces changed).

Shims make the 2020 code import on today's Python, none of which changes a number: a `gym`
module with `Env` and `spaces.Box` (the env only subclasses and stores them), numpy's removed
aliases `np.float` = float and `np.infty` = np.inf, and an empty `post_processing` (plots).

The envs are built with `Case{1,2}/logging_bio_args.py`'s arguments: case 1 mode 4 (the
randomly moving target), dim 3.0, 10 s; case 2 mode 2 (a random fixed target with an
orientation), dim 3.5, 2 s; both 20 elements, E = 1e7, NU = 30, dt = 2e-4, 7 steps an action,
6 control points, alpha = beta = 75. Actions come from SplitMix64 (integer arithmetic, so
softrod makes the same ones without storing them). Writes, next to this script (data/):
- case<k>_<name>.csv.gz: a row per action: step, reward, done; every TIP_EVERY-th row the tip
  and the target, every OBS_EVERY-th row the observation (and both in the first row, the
  reset, and the last).
- episodes.json: per episode the case, the np.random seed, the action kind and seed, the
  target's draws (replayed from np.random and checked against the env's: case 1 its start and
  directions, case 2 its position and theta_y) and the row count; the package versions.
Deterministic: a second run writes the same bytes.
"""

import argparse
import contextlib
import gzip
import json
import os
import sys
import types
import warnings

import numpy as np

warnings.filterwarnings("ignore")

HERE = os.path.dirname(os.path.abspath(__file__))
TIP_EVERY = 10
OBS_EVERY = 50
MASK = (1 << 64) - 1


class SplitMix64:
    """softrod::rng::SplitMix64: the same integers, so the same actions."""

    def __init__(self, seed):
        self.state = seed & MASK

    def next_u64(self):
        self.state = (self.state + 0x9E3779B97F4A7C15) & MASK
        z = self.state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
        return z ^ (z >> 31)

    def next_f64(self):
        return float(self.next_u64() >> 11) * (1.0 / float(1 << 53))


def actions(kind, seed, dim):
    """An endless action stream; softrod's validation makes the same (elastica_original.rs)."""
    g = SplitMix64(seed)
    if kind == "uniform":
        while True:
            yield np.array([2.0 * g.next_f64() - 1.0 for _ in range(dim)])
    if kind == "walk":
        # A random walk of the control points, steps uniform in [-0.05, 0.05), kept in [-0.8, 0.8].
        cur = [0.0] * dim
        while True:
            cur = [min(0.8, max(-0.8, c + 0.1 * (g.next_f64() - 0.5))) for c in cur]
            yield np.array(cur)
    if kind == "push":
        # Toward case 3's cylinders: the control points near +0.8 (uniform in [0.6, 1.0)), so
        # the arm bends to -x into them and stays pressed on them.
        while True:
            yield np.array([0.6 + 0.4 * g.next_f64() for _ in range(dim)])
    raise ValueError(kind)


EPISODES = [
    # (case, file name, np.random seed, action kind, action seed[, the inner control points'
    # places as fractions of the arm: cases 3-4's code before 2020-11-02, see knots_at])
    (1, "case1_uniform", 0, "uniform", 100),
    (1, "case1_walk", 1, "walk", 101),
    (2, "case2_uniform", 2, "uniform", 200),
    (2, "case2_walk", 3, "walk", 201),
    (3, "case3_walk", 0, "walk", 300),
    (3, "case3_push", 0, "push", 301),
    (4, "case4_walk", 4, "walk", 400),
    (4, "case4_push", 5, "push", 401),
    (3, "case3_walk_knots", 0, "walk", 302, (0.4, 0.9)),
]

FOLDERS = {1: "Case1", 2: "Case2", 3: os.path.join("Case3", "ReacherSoft_Case3_main-text"), 4: "Case4"}


def shims():
    np.float = float
    np.infty = np.inf
    gym = types.ModuleType("gym")
    spaces = types.ModuleType("gym.spaces")

    class Env:
        pass

    class Box:
        def __init__(self, low, high, shape, dtype):
            self.low, self.high, self.shape, self.dtype = low, high, shape, dtype

    gym.Env, spaces.Box, gym.spaces = Env, Box, spaces
    sys.modules["gym"], sys.modules["gym.spaces"] = gym, spaces
    post = types.ModuleType("post_processing")
    post.__getattr__ = lambda name: None  # the plotting functions, never called
    sys.modules["post_processing"] = post


# Every case's common arguments, then each case's own, as its logging script passes them.
COMMON = dict(alpha=75, beta=75, COLLECT_DATA_FOR_POSTPROCESSING=False, target_v=0.5, boundary=[-0.6, 0.6, 0.3, 0.9, -0.6, 0.6], E=1e7, NU=30)
ARGS = {
    # Case1/logging_bio_args.py
    1: dict(final_time=10, num_steps_per_update=7, number_of_control_points=6, mode=4, target_position=[-0.4, 0.6, 0.2], sim_dt=2.0e-4, n_elem=20, dim=3.0, max_rate_of_change_of_activation=np.inf),
    # Case2/logging_bio_args.py
    2: dict(final_time=2, num_steps_per_update=7, number_of_control_points=6, mode=2, target_position=[-0.4, 0.6, 0.2], sim_dt=2.0e-4, n_elem=20, dim=3.5, max_rate_of_change_of_activation=np.inf),
    # Case3/ReacherSoft_Case3_main-text/logging_bio_args_OnPolicy.py
    3: dict(final_time=5.0, num_steps_per_update=14, number_of_control_points=2, mode=1, target_position=[-0.8, 0.5, 0.15], sim_dt=1e-4, n_elem=50, num_obstacles=8, COLLECT_CONTROL_POINTS_DATA=False),
    # Case4/logging_bio_args.py
    4: dict(final_time=5, num_steps_per_update=14, number_of_control_points=2, mode=1, target_position=[-0.8, 0.5, 0.35], sim_dt=1e-4, n_elem=50, num_obstacles=12, GENERATE_NEW_OBSTACLES=True),
}


@contextlib.contextmanager
def knots_at(Environment, fractions):
    """The case's muscle class with its inner control points at `fractions` of the arm's
    length instead of evenly spaced, while the block runs. Cases 3 and 4's muscle code placed
    its two at 0.4 and 0.9 until commit 9be72db (2020-11-02) made them even; the paper's logs
    are of July 2020. Only the places change: the rest is the code at 1e708f8."""
    if fractions is None:
        yield
        return
    module = Environment.step.__globals__  # set_environment's namespace (reset is wrapped here)
    muscles = module["MuscleTorquesWithVaryingBetaSplines"]
    init = muscles.__init__

    def placed(self, *a, **k):
        init(self, *a, **k)
        assert len(fractions) == self.number_of_control_points
        self.points_cached[0, :] = np.array([0.0, *fractions, 1.0]) * self.base_length

    muscles.__init__ = placed
    try:
        yield
    finally:
        muscles.__init__ = init


def make_env(Environment, case):
    # Case 4 draws its nest here, from np.random, and saves it to ./data/new_obstacles.npz: the
    # env is built in a scratch directory.
    import tempfile

    here = os.getcwd()
    with tempfile.TemporaryDirectory() as scratch:
        os.chdir(scratch)
        try:
            return Environment(**COMMON, **ARGS[case])
        finally:
            os.chdir(here)


def r(x):
    return repr(float(x))


class Draws:
    """The target's draws, made again from np.random seeded as the env's: the start
    (U(box) per axis), then (case 1) two angles per direction, at reset and every 500 actions,
    or (case 2) the orientation's theta_y = U(-pi/2, pi/2)."""

    def __init__(self, seed, boundary, case):
        self.g = np.random.RandomState(seed)
        b = boundary
        self.start = [self.g.uniform(b[0], b[1]), self.g.uniform(b[2], b[3]), self.g.uniform(b[4], b[5])]
        self.directions = []
        if case == 1:
            self.draw()
        elif case == 2:
            self.theta_y = self.g.uniform(-np.pi / 2, np.pi / 2)

    def draw(self):
        self.directions.append([np.pi * self.g.uniform(0, 2), np.pi * self.g.uniform(0, 2)])

    def velocity(self, v):
        d1, d2 = self.directions[-1]
        return [v * np.cos(d1) * np.sin(d2), v * np.sin(d1) * np.sin(d2), v * np.cos(d2)]


def episode(Environment, case, name, seed, kind, action_seed, knots=None):
    with knots_at(Environment, knots):
        return episode_run(Environment, case, name, seed, kind, action_seed)


def episode_run(Environment, case, name, seed, kind, action_seed):
    np.random.seed(seed)
    env = make_env(Environment, case)
    np.random.seed(seed)
    stdout, sys.stdout = sys.stdout, open(os.devnull, "w")
    try:
        obs = env.reset()
        if case in (3, 4):
            # The target is given (mode 1): nothing drawn.
            draws = types.SimpleNamespace(start=list(env.sphere.position_collection[:, 0]), directions=[])
            if case == 4:
                draws.cylinders = replay_nest(seed, env)
        else:
            draws = Draws(seed, env.boundary, case)
            assert np.array_equal(draws.start, env.target_position_initial), "the replayed start is not the env's"
        if case == 1:
            # The velocity up to the walls' flips: finalize() applies the constraints once, so
            # a start within a radius of a wall turns that component around.
            assert np.array_equal(np.abs(draws.velocity(env.target_v)), np.abs(env.sphere.velocity_collection[:, 0]))
        elif case == 2:
            s, c = np.sin(draws.theta_y), np.cos(draws.theta_y)
            assert np.allclose(env.sphere.director_collection[..., 0], [[-s, 0, c], [c, 0, s], [0, 1, 0]], rtol=0, atol=1e-15), "the replayed theta_y is not the env's"
        header = ["step", "reward", "done", "tip_x", "tip_y", "tip_z", "target_x", "target_y", "target_z"] + [f"o{i}" for i in range(len(obs))]
        tip = env.shearable_rod.position_collection[:, -1]
        target = env.sphere.position_collection[:, 0]
        rows = [[0, "", ""] + [r(v) for v in tip] + [r(v) for v in target] + [r(v) for v in obs]]
        stream = actions(kind, action_seed, env.action_space.shape[0])
        k = 0
        touched = False
        while True:
            obs, reward, done, _ = env.step(next(stream))
            k += 1
            if case in (3, 4):
                touched |= overlaps(env)
            if case == 1 and env.trajectory_iteration == 0:
                draws.draw()
                assert np.array_equal(draws.velocity(env.target_v), env.sphere.velocity_collection[:, 0]), "the replayed direction is not the env's"
            tip = env.shearable_rod.position_collection[:, -1]
            target = env.sphere.position_collection[:, 0]
            row = [k, r(reward), int(done)]
            if k % TIP_EVERY == 0 or done:
                row += [r(v) for v in tip] + [r(v) for v in target]
            if k % OBS_EVERY == 0 or done:
                row += [""] * (9 - len(row)) + [r(v) for v in obs]
            rows.append(row)
            if done:
                break
    finally:
        sys.stdout.close()
        sys.stdout = stdout
    return header, rows, draws, k, touched


def replay_nest(seed, env):
    """Case 4's nest, drawn again from np.random seeded as the env was (per cylinder alpha, beta
    in U(pi/3, 2 pi/3), x in U(-0.40, -0.55), z in U(t_z - 0.5, t_z + 0.5)); checked against the
    env's."""
    g = np.random.RandomState(seed)
    out = []
    for i in range(env.N_OBSTACLE):
        alpha = g.uniform(np.pi / 3, np.pi * 2 / 3)
        beta = g.uniform(np.pi / 3, np.pi * 2 / 3)
        x = g.uniform(-0.40, -0.55)
        z = g.uniform(env.target_position[2] - 0.5, env.target_position[2] + 0.5)
        assert np.array_equal([x, z], env.obstacle_start[i][[0, 2]]), "the replayed nest is not the env's"
        out.append({"alpha": r(alpha), "beta": r(beta), "start": [r(v) for v in env.obstacle_start[i]], "direction": [r(v) for v in env.obstacle_direction[i]], "normal": [r(v) for v in env.obstacle_normal[i]]})
    return out


def overlaps(env):
    """Whether a node of the arm is closer to a cylinder's axis than the two radii."""
    x = env.shearable_rod.position_collection.T
    for c in env.obstacle:
        d = c.director_collection[2, :, 0]
        start = c.position_collection[:, 0] - 0.5 * c.length * d
        t = np.clip((x - start) @ d, 0.0, c.length)
        if np.any(np.linalg.norm(x - (start + t[:, None] * d), axis=1) < 0.05 + c.radius):
            return True
    return False


def environment(repo, case):
    """Case<k>/set_environment.py's Environment, its reset keeping the start it draws (it places
    the sphere there and forgets it). Each case's modules are imported fresh from its folder."""
    for m in [m for m in sys.modules if m == "set_environment" or m.startswith("MuscleTorquesWithBspline")]:
        del sys.modules[m]
    sys.path.insert(0, os.path.join(repo, FOLDERS[case]))
    try:
        import set_environment
    finally:
        sys.path.pop(0)
    Environment = set_environment.Environment
    original_reset = Environment.reset

    def reset(self):
        if self.mode in (2, 4):
            state = np.random.get_state()
            b = self.boundary
            self.target_position_initial = [np.random.uniform(b[0], b[1]), np.random.uniform(b[2], b[3]), np.random.uniform(b[4], b[5])]
            np.random.set_state(state)
        return original_reset(self)

    Environment.reset = reset
    return Environment


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repo", required=True, help="a clone of GazzolaLab/Elastica-RL-control")
    ap.add_argument("--out", default=os.path.join(HERE, "data"))
    args = ap.parse_args()
    shims()
    os.makedirs(args.out, exist_ok=True)
    meta = {}
    envs = {c: environment(args.repo, c) for c in (1, 2, 3, 4)}
    for case, name, seed, kind, action_seed, *knots in EPISODES:
        knots = knots[0] if knots else None
        header, rows, draws, k, touched = episode(envs[case], case, name, seed, kind, action_seed, knots)
        text = ",".join(header) + "\n" + "".join(",".join(str(v) for v in row) + "\n" for row in rows)
        with open(os.path.join(args.out, f"{name}.csv.gz"), "wb") as raw, gzip.GzipFile(fileobj=raw, mode="wb", mtime=0, filename="") as f:
            f.write(text.encode())
        meta[name] = {
            "case": case,
            "seed": seed,
            "actions": kind,
            "action_seed": action_seed,
            "rows": len(rows),
            "control_point_fractions": list(knots) if knots else None,
            "obs_every": OBS_EVERY,
            "tip_every": TIP_EVERY,
            "target_start": [r(v) for v in draws.start],
            "target_directions": [[r(a), r(b)] for a, b in draws.directions],
        }
        if case == 2:
            meta[name]["target_theta_y"] = r(draws.theta_y)
        if case in (3, 4):
            meta[name]["touched"] = bool(touched)
        if case == 4:
            meta[name]["cylinders"] = draws.cylinders
        print(f"{name}: {k} actions", file=sys.stderr)
    from importlib.metadata import version

    meta["versions"] = {p: version(p) for p in ["pyelastica", "numpy", "scipy", "numba"]}
    meta["repository"] = "GazzolaLab/Elastica-RL-control 1e708f889b81c572ba4d78d2df7213688e0e7ee3, Case1/ and Case2/set_environment.py"
    with open(os.path.join(args.out, "episodes.json"), "w") as f:
        json.dump(meta, f, indent=1, sort_keys=True)


if __name__ == "__main__":
    main()
