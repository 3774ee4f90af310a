"""Obstacles from Python: the config's ``obstacles`` list as a keyword override or in a config dict."""

import numpy as np
import pytest
import softrod

WALL = {"kind": "plane", "origin": [0.05, 0.0, 0.0], "normal": [-1.0, 0.0, 0.0], "k": 1.0e3, "nu": 0.1}


def test_a_wall_stops_the_tip():
    free, walled = softrod.Simulation(), softrod.Simulation(obstacles=[WALL])
    for sim in (free, walled):
        for _ in range(30):
            sim.control_step([0, 0, 1, 0])
    # Without the wall F3 = 0.3 N carries the tip past x = 7 cm; the wall (rod radius 9 mm) holds it near 4.2 cm.
    assert free.tip[0] > 0.07
    assert 0.035 < walled.tip[0] < 0.043


def test_obstacles_in_a_config_dict():
    sim = softrod.Simulation({"obstacles": [WALL]})
    sim.run(10)
    assert np.isfinite(sim.tip).all()


@pytest.mark.parametrize(
    "entry, named",
    [
        (dict(WALL, k=-1.0), "obstacles[0].k"),
        ({"kind": "sphere", "center": [0.0, 0.0, 0.05], "radius": 0.008, "k": 1e3, "nu": 0.1}, "overlaps"),
        ({"kind": "box"}, "box"),
    ],
)
def test_a_bad_obstacle_is_refused_by_name(entry, named):
    with pytest.raises(ValueError, match=named.replace("[", r"\[").replace("]", r"\]")):
        softrod.Simulation(obstacles=[entry])


def test_the_obstacle_task_is_registered_and_passes_check_env():
    import gymnasium as gym
    from gymnasium.utils.env_checker import check_env

    env = gym.make("softrod/ObstacleReach-v0")
    check_env(env.unwrapped)
    obs, info = env.reset(seed=0)
    assert obs.shape == (40 + 4 + 1 + 4 * 12,)
    assert obs[45] in (1.0, 2.0), "the first slot holds a random cylinder or sphere"
    for _ in range(3):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    for key in ("contact_force", "penetration", "contact_steps", "touched", "vulnerable_contact"):
        assert key in info


def test_the_registered_task_is_the_config_file():
    import os

    path = os.path.join(os.path.dirname(__file__), "..", "..", "configs", "obstacle_reach.yaml")
    from_file = softrod.ThesisEnv(config=path, run="4")
    registered = softrod.ThesisEnv(**softrod.OBSTACLE_REACH)
    assert from_file.config_yaml == registered.config_yaml
