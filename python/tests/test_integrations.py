"""Stable-Baselines3 on ThesisEnv (skipped where SB3 is not installed: CI installs only what the
package needs; `pip install ./python[sb3]` adds it)."""

import numpy as np
import pytest

import softrod


def test_sb3_env_checker_and_a_short_ppo_run():
    sb3 = pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.env_checker import check_env

    check_env(softrod.ThesisEnv(run="4"))
    model = sb3.PPO("MlpPolicy", softrod.ThesisEnv(run="4", env__max_episode_steps=5), n_steps=10, batch_size=5, n_epochs=1, seed=0, device="cpu")
    model.learn(total_timesteps=20)
    action, _ = model.predict(np.zeros(40), deterministic=True)
    assert action.shape == (4,)


def test_sb3_env_checker_on_the_elastica_arm():
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.env_checker import check_env

    for case in ["tracking", "reach", "obstacle", "obstacle_random"]:
        check_env(softrod.ElasticaArmEnv(case))
