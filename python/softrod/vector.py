"""``ThesisVectorEnv``: N thesis environments stepped together on Rust threads (``softrod::VecEnv``)
with the GIL released, as a ``gymnasium.vector.VectorEnv``.

Auto-reset: ``autoreset_mode`` is ``AutoresetMode.SAME_STEP`` by default (Stable-Baselines3's
convention and the Rust ``VecEnv``'s): the step that ends an episode returns the first
observation of the next one, the last observation in ``info["final_obs"]`` (mask
``info["_final_obs"]``), and the step's own info (it describes the final state) in ``info`` and
in ``info["final_info"]``. ``AutoresetMode.NEXT_STEP`` (Gymnasium's default, which RLlib uses)
returns the last observation itself and resets that env on the following step, whose action
for it is ignored (reward 0, flags false).

Env i is seeded with ``seed + i`` by ``reset(seed=seed)``; every number is the same whatever
``num_threads`` is.
"""

from __future__ import annotations

from typing import Any, Optional

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from . import _native
from ._config import check_actions, check_seed, resolve

# The Rust side's bound (softrod::rl::MAX_ENVS, the train config's n_envs: 1..=1024).
MAX_ENVS = 1024

_INFO_KEYS = ("tip_error", "tip", "target", "tip_acceleration", "forces", "time", "episode_step", "bonus", "blow_up", "contact_force", "penetration", "vulnerable_contact")


class ThesisVectorEnv(gym.vector.VectorEnv):
    """``ThesisVectorEnv(num_envs, config=None, run=None, num_threads=0, autoreset_mode=SAME_STEP,
    **overrides)``; ``config``, ``run`` and ``overrides`` as for :class:`softrod.ThesisEnv`;
    ``num_threads`` = 0 uses one thread per core."""

    def __init__(
        self,
        num_envs: int,
        config: Any = None,
        run: Optional[str] = None,
        num_threads: int = 0,
        autoreset_mode: AutoresetMode = AutoresetMode.SAME_STEP,
        **overrides: Any,
    ):
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)):
            raise TypeError(f"num_envs: expected an int, got {type(num_envs).__name__}")
        num_envs = int(num_envs)
        if not 1 <= num_envs <= MAX_ENVS:
            raise ValueError(f"num_envs = {num_envs}: allowed an integer in 1..={MAX_ENVS}")
        if isinstance(num_threads, bool) or not isinstance(num_threads, int) or not 0 <= num_threads <= 1024:
            raise ValueError(f"num_threads = {num_threads!r}: allowed an integer in 0..=1024 (0: one per core)")
        mode = AutoresetMode(autoreset_mode)
        if mode == AutoresetMode.DISABLED:
            raise ValueError("autoreset_mode: allowed SAME_STEP or NEXT_STEP")
        text, source, sets = resolve(config, run, overrides)
        native_mode = "same_step" if mode == AutoresetMode.SAME_STEP else "next_step"
        self._venv = _native.VecEnv(text, source, sets, num_envs, num_threads, native_mode)
        self.num_envs = num_envs
        self.metadata = {"autoreset_mode": mode, "render_modes": []}
        self.single_action_space = gym.spaces.MultiDiscrete(np.asarray(self._venv.nvec, dtype=np.int64))
        self.single_observation_space = gym.spaces.Box(self._venv.obs_low, self._venv.obs_high, dtype=np.float64)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self._nvec = list(self._venv.nvec)
        self.config_yaml = _native.resolve_config(text, source, sets)

    @property
    def num_threads(self) -> int:
        return self._venv.num_threads

    def _infos(self, b: dict) -> dict:
        n = self.num_envs
        mask = np.ones(n, dtype=bool)
        info: dict = {}
        for k in _INFO_KEYS:
            v = b[k]
            info[k] = np.array(v, dtype=object) if k == "blow_up" else v
            info["_" + k] = mask
        if self.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP:
            done = b["has_final"]
            final_obs = np.full(n, None, dtype=object)
            for i in np.flatnonzero(done):
                final_obs[i] = b["final_obs"][i]
            info["final_obs"] = final_obs
            info["_final_obs"] = done
            info["final_info"] = {k: info[k] for k in _INFO_KEYS} | {"_" + k: done for k in _INFO_KEYS}
            info["_final_info"] = done
        return info

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        """Resets every env; env i with ``seed + i`` (or continuing its generator), so ``seed``
        is at most ``2**64 - num_envs`` (a larger one would wrap around to seed 0)."""
        seed = check_seed(seed)
        if seed is not None and seed + self.num_envs - 1 >= 2**64:
            raise ValueError(f"seed = {seed}: allowed an integer in 0..={2**64 - self.num_envs} (env i is seeded with seed + i, {self.num_envs} envs)")
        if options:
            raise ValueError(f"options: {sorted(options)} not supported")
        super().reset(seed=seed)
        b = self._venv.reset(seed)
        info = {k: b[k] for k in _INFO_KEYS if k != "blow_up"}
        info.update({"_" + k: np.ones(self.num_envs, dtype=bool) for k in list(info)})
        return b["obs"], info

    def step(self, actions):
        a = check_actions(actions, self._nvec, batch=self.num_envs)
        b = self._venv.step(a)
        return b["obs"], b["reward"], b["terminated"], b["truncated"], self._infos(b)
