"""``ThesisEnv``: the thesis MDP as a Gymnasium environment (one robot, one Rust ``softrod::Env``).

Spaces are those of the Rust env: ``MultiDiscrete([3, 3, 3, 3])`` actions (0 keep, 1 increase,
2 decrease each actuator's force by 1e-5 N per simulation step for one control step) and a
``Box`` of float64 observations (40 values, 44 or 45 with ``env.observation.forces`` / ``time``).
float64 because the Rust env computes in float64: the observation reaches Python bit for bit
(tip offsets of 1e-5 m on a 0.1 m rod are 7 significant digits, at float32's limit);
Stable-Baselines3 and RLlib cast to float32 at the network anyway.
"""

from __future__ import annotations

from typing import Any, Optional

import gymnasium as gym
import numpy as np

from . import _native
from ._config import check_actions, check_seed, resolve
from .render import render_rod


class ThesisEnv(gym.Env):
    """The thesis environment.

    ``ThesisEnv(config=None, run=None, render_mode=None, **overrides)``: ``config`` is None (the
    thesis model), a YAML path or a dict; ``run`` one of the thesis' PPO runs ("1", "2", "3",
    "1B", "2B", "3B", "4") sets its reward scenario and target; ``overrides`` set dotted keys with
    ``__`` for the dots, e.g. ``ThesisEnv(env__observation__forces=True)``. A bad value raises
    ``ValueError`` naming the field and its allowed range.

    ``info``: tip_error (m), tip, target, tip_acceleration, forces (N), time (s), sim_steps,
    episode_step, bonus (scenario 3's bonus paid), blow_up (None, or why the simulation left its
    valid range: the episode is then ``terminated`` with the blow-up penalty).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 6}

    def __init__(self, config: Any = None, run: Optional[str] = None, render_mode: Optional[str] = None, **overrides: Any):
        super().__init__()
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode = {render_mode!r}: allowed None or 'rgb_array'")
        self.render_mode = render_mode
        text, source, sets = resolve(config, run, overrides)
        self._env = _native.Env(text, source, sets)
        self.config_yaml = _native.resolve_config(text, source, sets)
        self.action_space = gym.spaces.MultiDiscrete(np.asarray(self._env.nvec, dtype=np.int64))
        self.observation_space = gym.spaces.Box(self._env.obs_low, self._env.obs_high, dtype=np.float64)
        self._nvec = list(self._env.nvec)
        self._last_info: dict = {}

    @property
    def max_episode_steps(self) -> int:
        return self._env.max_episode_steps

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        """A new episode. ``seed`` reseeds the env's generator (the target draw and the model
        randomisation, when configured); without it the generator continues."""
        super().reset(seed=check_seed(seed))
        if options:
            raise ValueError(f"options: {sorted(options)} not supported (the target and the model come from the config)")
        obs, info = self._env.reset(seed)
        self._last_info = info
        return obs, info

    def step(self, action):
        a = check_actions(action, self._nvec)
        if self._env.needs_reset:
            raise gym.error.ResetNeeded("call reset() first: the episode has ended or has not started")
        obs, reward, terminated, truncated, info = self._env.step(a.tolist())
        self._last_info = info
        return obs, reward, terminated, truncated, info

    def node_positions(self) -> np.ndarray:
        """(n + 1, 3) node positions (m)."""
        return self._env.positions()

    def directors(self) -> np.ndarray:
        """(n, 3, 3) element frames; row i of frame k is director d_(i+1) in global axes."""
        return self._env.directors()

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        return render_rod(self._env.positions(), self._env.target(), self._env.rod_length, self._last_info)
