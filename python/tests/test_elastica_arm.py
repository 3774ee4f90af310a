"""The Elastica RL benchmark's arm through the Python package: Gymnasium's checker, the
registered ids, and an episode of gym-softrobot 0.3.0 (the committed reference of the Rust
cross-check, validation/reference/elastica_arm/) replayed through ``softrod.ElasticaArmEnv``."""

import csv
import gzip
import json

import gymnasium as gym
import numpy as np
import pytest

import softrod

DATA = "validation/reference/elastica_arm/data"


@pytest.mark.parametrize("case", ["tracking", "reach", "obstacle", "obstacle_random", "tracking_original", "reach_original", "obstacle_original", "obstacle_random_original"])
def test_gymnasium_env_checker(case):
    from gymnasium.utils.env_checker import check_env

    check_env(softrod.ElasticaArmEnv(case), skip_render_check=True)


def test_registered_ids_and_episode_length():
    env = gym.make("softrod/ElasticaArmTracking-v0")
    assert env.action_space.shape == (12,) and env.observation_space.shape == (18,)
    env.reset(seed=0)
    n = 0
    while True:
        _, reward, terminated, truncated, info = env.step(np.zeros(12))
        n += 1
        assert not terminated and reward < 0 and info["tip_target_distance"] > 0
        if truncated:
            break
    assert n == 500
    for env_id, na, no in [("Reach", 18, 26), ("Obstacle", 2, 130), ("ObstacleRandom", 4, 190), ("TrackingOriginal", 12, 44), ("ReachOriginal", 18, 52), ("ObstacleOriginal", 2, 160), ("ObstacleRandomOriginal", 4, 220)]:
        e = gym.make(f"softrod/ElasticaArm{env_id}-v0")
        assert e.action_space.shape == (na,) and e.observation_space.shape == (no,)


def test_bad_actions_raise_value_error():
    env = softrod.ElasticaArmEnv("tracking")
    env.reset(seed=1)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(11))
    with pytest.raises(ValueError, match=r"\[-1, 1\]"):
        env.step(np.full(12, 1.5))
    with pytest.raises(ValueError, match="case"):
        softrod.ElasticaArmEnv("walls")


@pytest.mark.parametrize("name", ["tracking_walk", "reach_uniform", "obstacle_push", "obstacle_random_push_unpruned"])
def test_replays_the_ports_episode(repo, name):
    meta = json.loads((repo / DATA / "episodes.json").read_text())[name]
    case = {"ElasticaArmTracking-v0": "tracking", "ElasticaArmReach-v0": "reach", "ElasticaArmObstacle-v0": "obstacle", "ElasticaArmObstacleRandom-v0": "obstacle_random"}[meta["env"]]
    env = softrod.ElasticaArmEnv(case)
    if "cylinders" in meta:
        cs = [([float(v) for v in c["start"]], [float(v) for v in c["direction"]], float(c["length"]), float(c["radius"])) for c in meta["cylinders"]]
        obs, _ = env.reset(options={"cylinders": cs})
    elif case == "tracking":
        p = meta["path"]
        obs, _ = env.reset(options={"path": (float(p["offset"]), [[float(f) for f in r] for r in p["frequencies"]], p["signs"])})
    else:
        obs, _ = env.reset(seed=meta["seed"])
    rows = list(csv.DictReader(gzip.open(repo / DATA / f"{name}.csv.gz", "rt")))
    n_obs = len(obs)
    want = lambda row: np.array([float(row[f"o{i}"]) for i in range(n_obs)])  # noqa: E731
    # The tolerances of validation/src/elastica_arm.rs: 1e-8 of observation, 5e-8 m^2 of reward.
    assert np.max(np.abs(obs - want(rows[0]))) <= 1e-8
    contact = 0
    for row in rows[1:]:
        a = np.array([float(row[f"a{i}"]) for i in range(env.action_space.shape[0])])
        obs, reward, terminated, truncated, info = env.step(a)
        contact += info.get("contact_steps", 0)
        assert np.max(np.abs(obs - want(row))) <= 1e-8
        assert abs(reward - float(row["reward"])) <= 5e-8
        assert (terminated, truncated) == (row["terminated"] == "1", row["truncated"] == "1")
    if meta.get("touched"):
        assert contact > 0


@pytest.mark.parametrize("costly", [False, True])
def test_a_blow_up_terminates_with_the_port_or_the_costly_penalty(costly):
    # Full-scale random control points switched every action blow the port's arm up.
    env = softrod.ElasticaArmEnv("tracking", costly_blowup=costly)
    env.reset(seed=0)
    rng = np.random.default_rng(102)
    for k in range(1, 501):
        obs, reward, terminated, truncated, _ = env.step(rng.uniform(-1, 1, 12))
        if terminated or truncated:
            break
    assert terminated and k < 500
    assert reward == -100.0 - (4.5 * (500 - k) if costly else 0.0)
    assert np.all(np.isfinite(obs))


def walks(seed, dim):
    """generate.py's "walk" actions: SplitMix64 steps uniform in [-0.05, 0.05), kept in [-0.8, 0.8]."""
    mask = (1 << 64) - 1
    state = seed

    def next_f64():
        nonlocal state
        state = (state + 0x9E3779B97F4A7C15) & mask
        z = state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & mask
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & mask
        return float((z ^ (z >> 31)) >> 11) * (1.0 / float(1 << 53))

    walk = [0.0] * dim
    while True:
        walk = [min(0.8, max(-0.8, c + 0.1 * (next_f64() - 0.5))) for c in walk]
        yield np.array(walk)


@pytest.mark.parametrize("case", [1, 2])
def test_replays_the_original_codes_episode(repo, case):
    # Elastica-RL-control's cases 1-2 on PyElastica 0.1.0.post5 (validation/reference/elastica_original/),
    # the first 1000 actions with the generator's SplitMix64 walk, to the Rust check's tolerances:
    # 1e-8 m (tip, observation), 4e-8 (reward).
    data = "validation/reference/elastica_original/data"
    meta = json.loads((repo / data / "episodes.json").read_text())[f"case{case}_walk"]
    start = [float(v) for v in meta["target_start"]]
    if case == 1:
        env = softrod.ElasticaArmEnv("tracking_original")
        directions = [(float(a), float(b)) for a, b in meta["target_directions"]]
        obs, info = env.reset(options={"draws": (start, directions)})
    else:
        env = softrod.ElasticaArmEnv("reach_original")
        obs, info = env.reset(options={"target": (start, float(meta["target_theta_y"]))})
    dim = env.action_space.shape[0]
    rows = list(csv.reader(gzip.open(repo / data / f"case{case}_walk.csv.gz", "rt")))[1:]
    assert np.max(np.abs(obs - np.array([float(v) for v in rows[0][9:]]))) <= 1e-8

    walk = walks(meta["action_seed"], dim)
    for row in rows[1:1001]:
        obs, reward, terminated, truncated, info = env.step(next(walk))
        assert not terminated and not truncated
        assert abs(reward - float(row[1])) <= 4e-8
        if len(row) > 3 and row[3]:
            assert np.max(np.abs(env.node_positions()[-1] - np.array([float(v) for v in row[3:6]]))) <= 1e-8
            assert np.max(np.abs(info["target"] - np.array([float(v) for v in row[6:9]]))) <= 1e-8
        if len(row) > 9 and row[9]:
            assert np.max(np.abs(obs - np.array([float(v) for v in row[9:]]))) <= 1e-8


def test_control_points_placed_as_the_2020_code_replay_its_episode(repo):
    # The original case 3 with its control points at 0.4 and 0.9 of the arm (generate.py's
    # case3_walk_knots): the first 150 actions (the Rust check's predictability horizon is 161)
    # to the same tolerances.
    data = "validation/reference/elastica_original/data"
    meta = json.loads((repo / data / "episodes.json").read_text())["case3_walk_knots"]
    env = softrod.ElasticaArmEnv("obstacle_original", control_point_fractions=meta["control_point_fractions"])
    env.reset()
    rows = list(csv.reader(gzip.open(repo / data / "case3_walk_knots.csv.gz", "rt")))[1:]
    walk = walks(meta["action_seed"], env.action_space.shape[0])
    for row in rows[1:151]:
        _, reward, terminated, _, _ = env.step(next(walk))
        assert not terminated and abs(reward - float(row[1])) <= 4e-8
        if len(row) > 3 and row[3]:
            assert np.max(np.abs(env.node_positions()[-1] - np.array([float(v) for v in row[3:6]]))) <= 1e-8
    # Evenly spaced, the same actions end elsewhere: the places reached the native env.
    even = softrod.ElasticaArmEnv("obstacle_original")
    even.reset()
    walk = walks(meta["action_seed"], 2)
    for _ in range(150):
        even.step(next(walk))
    assert np.max(np.abs(even.node_positions()[-1] - np.array([float(v) for v in rows[150][3:6]]))) > 1e-6
    for bad in [(0.9, 0.4), (0.4,), (0.0, 0.9)]:
        with pytest.raises(ValueError, match="control_point_fractions"):
            softrod.ElasticaArmEnv("obstacle_original", control_point_fractions=bad)
    with pytest.raises(ValueError, match="control_point_fractions"):
        softrod.ElasticaArmEnv("obstacle", control_point_fractions=(0.4, 0.9))
