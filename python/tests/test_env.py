"""ThesisEnv: Gymnasium's checker, the spaces, the info, rendering, and equality with the Rust CLI."""

import json
import subprocess

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import softrod

# The thesis target B and start: d0 = |[0.0592, 0, 0.0783] - [0, 0, 0.1]| (m).
D0_B = float(np.linalg.norm([0.0592, 0.0, 0.0783 - 0.1]))


@pytest.mark.parametrize("kwargs", [{}, {"run": "1"}, {"env__observation__forces": True, "env__observation__time": True}])
def test_check_env_passes(kwargs):
    env = softrod.ThesisEnv(render_mode="rgb_array", **kwargs)
    check_env(env, skip_render_check=False)


def test_registered_ids_make_the_thesis_runs():
    for name, run in softrod.THESIS_RUNS.items():
        env = gym.make(f"softrod/Thesis-run{name}-v0")
        _, info = env.reset(seed=0)
        assert np.array_equal(info["target"], run["target"]), name
        check_env(env.unwrapped)
    assert softrod.THESIS_RUNS["4"]["batch_size"] == 15 and softrod.THESIS_RUNS["4"]["episodes"] == 6000


def test_spaces_follow_the_config():
    env = softrod.ThesisEnv()
    assert env.observation_space.shape == (40,) and env.observation_space.dtype == np.float64
    assert list(env.action_space.nvec) == [3, 3, 3, 3]
    tuned = softrod.ThesisEnv(config=str(_repo() / "configs" / "ppo_tuned.yaml"))
    assert tuned.observation_space.shape == (45,), "the tuned recipe appends 4 forces and the time"
    assert softrod.ThesisEnv(env__observation__time=True).observation_space.shape == (41,)


def test_goal_encoding_is_observed_and_checked():
    """The goal encoding (4 values) asks, at reset, for the forces of the encoder's lattice vector."""
    env = softrod.ThesisEnv(config=str(_repo() / "configs" / "goal_reaching.yaml"))
    assert env.observation_space.shape == (52,)
    check_env(env)
    obs, info = env.reset(seed=0)
    goal = obs[48:52]
    assert np.all(goal >= 0.0) and np.all(goal <= 1.0), "from rest every step left is an increase"
    assert np.allclose(goal * 0.6 / 0.01, np.round(goal * 0.6 / 0.01)), "whole lattice steps of 0.01 N"
    with pytest.raises(ValueError, match="goal_lattice"):
        softrod.ThesisEnv(env__observation__goal_lattice=True, actuation__layout="three_chamber")


def _repo():
    import pathlib

    return pathlib.Path(__file__).resolve().parents[2]


def test_reset_and_step_info():
    env = softrod.ThesisEnv(run="4")
    obs, info = env.reset(seed=0)
    assert obs.dtype == np.float64 and obs.shape == (40,)
    assert info["tip_error"] == pytest.approx(D0_B, rel=1e-15)
    assert np.array_equal(info["tip"], [0.0, 0.0, 0.1]) and info["time"] == 0.0
    for k in range(60):
        obs, reward, terminated, truncated, info = env.step(np.array([0, 0, 1, 0]))
        assert not terminated and truncated == (k == 59)
        assert info["blow_up"] is None and info["episode_step"] == k + 1
    # F3 ramps 0.01 N per control step up to the 0.6 N clamp.
    assert info["forces"][2] == pytest.approx(0.6, abs=1e-12) and info["forces"][0] == 0.0
    assert info["sim_steps"] == 60_000 and info["time"] == pytest.approx(10.0, rel=1e-9)
    assert reward == pytest.approx(-info["tip_error"], rel=1e-12), "scenario 3 outside the bonus ball is -d"
    with pytest.raises(gym.error.ResetNeeded):
        env.step([0, 0, 0, 0])


def test_same_seed_same_numbers_and_float_actions():
    a, b = softrod.ThesisEnv(), softrod.ThesisEnv()
    a.reset(seed=3)
    b.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(5):
        act = rng.integers(0, 3, size=4)
        ra, rb = a.step(act), b.step(act.astype(np.float64))
        assert np.array_equal(ra[0], rb[0]) and ra[1] == rb[1]


def test_render_shows_the_rod_bending():
    env = softrod.ThesisEnv(render_mode="rgb_array")
    env.reset(seed=0)
    straight = env.render()
    assert straight.shape == (256, 512, 3) and straight.dtype == np.uint8
    assert (straight != 255).any(), "not blank"
    for _ in range(20):
        env.step([0, 0, 1, 0])
    bent = env.render()
    assert (bent != straight).mean() > 0.005, "the rod moved in the picture"
    assert softrod.ThesisEnv().render() is None


def test_node_positions_and_directors():
    env = softrod.ThesisEnv()
    env.reset(seed=0)
    x = env.node_positions()
    q = env.directors()
    assert x.shape == (31, 3) and q.shape == (30, 3, 3)
    assert np.allclose(x[:, 2], np.linspace(0, 0.1, 31), atol=1e-15)
    for k in range(30):
        assert np.allclose(q[k] @ q[k].T, np.eye(3), atol=1e-14), "directors are orthonormal"


def test_matches_the_rust_cli_rollout_bit_for_bit(tmp_path, softrod_bin, repo):
    """The same actions through `softrod rollout` (the Rust binary, JSON lines with round-trip
    floats) and through ThesisEnv give the same observations and rewards, bit for bit."""
    rng = np.random.default_rng(1)
    actions = rng.integers(0, 3, size=(12, 4))
    csv = tmp_path / "actions.csv"
    csv.write_text("a1,a2,a3,a4\n" + "\n".join(",".join(map(str, a)) for a in actions) + "\n")
    out = tmp_path / "run.jsonl"
    subprocess.run(
        [str(softrod_bin), "rollout", "--config", str(repo / "configs" / "thesis.yaml"), "--actions", str(csv), "--out", str(out)],
        check=True,
        capture_output=True,
    )
    rows = [json.loads(line) for line in out.read_text().splitlines()]
    env = softrod.ThesisEnv(config=repo / "configs" / "thesis.yaml")
    obs, _ = env.reset(seed=0)
    steps = [r for r in rows if r.get("action") is not None]
    assert len(steps) == 12
    for a, r in zip(actions, steps):
        obs, reward, *_ = env.step(a)
        assert obs.tolist() == r["obs"] and reward == r["reward"]


def test_the_recipe_observation_id_is_the_fast_recipes_env(repo):
    # softrod/Thesis-run4-recipe-v0 (python/rl_zoo3/ppo.yml's env) is the env configs/ppo_fast.yaml
    # trains on: run 4 with the actuator forces and the episode progress observed.
    import yaml

    env = gym.make("softrod/Thesis-run4-recipe-v0")
    check_env(env.unwrapped)
    assert env.observation_space.shape == (40 + 4 + 1,)
    fast = yaml.safe_load((repo / "configs" / "ppo_fast.yaml").read_text())
    recipe = softrod.ThesisEnv(config={"env": fast["env"]})
    assert env.unwrapped.config_yaml == recipe.config_yaml
    zoo = yaml.safe_load((repo / "python" / "rl_zoo3" / "ppo.yml").read_text())["softrod/Thesis-run4-recipe-v0"]
    ppo = fast["ppo"]
    for key in ("gamma", "gae_lambda", "n_epochs", "batch_size", "ent_coef", "max_grad_norm"):
        assert zoo[key] == ppo[key], key
    assert zoo["n_envs"] == fast["train"]["n_envs"] and zoo["n_timesteps"] == ppo["total_timesteps"]
    assert zoo["learning_rate"] == f"lin_{ppo['learning_rate']['linear']}" and zoo["clip_range"] == f"lin_{ppo['clip_range']['linear']}"
