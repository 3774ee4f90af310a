"""The Elastica RL benchmark's soft arm (Naughton et al., RA-L 2021) as Gymnasium environments,
with the numbers of its Gymnasium port gym-softrobot 0.3.0 (units: mm, g, s), stepped in Rust:

- ``softrod/ElasticaArmTracking-v0`` (case 1): track a moving target; 12 actions (6 spline
  control points each for the normal and binormal muscle torques), 18 observations;
- ``softrod/ElasticaArmReach-v0`` (case 2): reach (-400, 600, 200) mm with the tip turned by
  pi/4 about y; 18 actions (normal, binormal, twist), 26 observations;
- ``softrod/ElasticaArmObstacle-v0`` (case 3): reach (-800, 500, 150) mm past 8 fixed
  cylinders with the normal muscle alone: 2 actions, 130 observations;
- ``softrod/ElasticaArmObstacleRandom-v0`` (case 4): reach (-800, 500, 350) mm through 12
  cylinders drawn every episode: 4 actions, 190 observations.
- ``softrod/ElasticaArmTrackingOriginal-v0`` (case 1 as the benchmark's original code,
  GazzolaLab/Elastica-RL-control, ran it: the MDP of the paper's released curves; SI units):
  a 20-element arm tracks a sphere bouncing in a box at 0.5 m/s; 12 actions, 44 observations,
  reward -|tip - target|^2 + 0.5 within 0.1 m + 1.5 within 0.05 m, 7142 actions (10 s) an
  episode, a blow-up -1000.
- ``softrod/ElasticaArmReachOriginal-v0`` (case 2 as the original code ran it): reach a random
  fixed point with a random tip orientation; 18 actions, 52 observations (the case 1 ones and
  both quaternions), orientation terms and bonuses, 1428 actions (2 s), a blow-up -10000.
- ``softrod/ElasticaArmObstacleOriginal-v0`` (case 3 as the original code ran it): reach
  (-0.8, 0.5, 0.15) m past 8 cylinders with the normal muscle alone (2 actions, rate-limited),
  160 observations, 3571 actions (5 s), a blow-up -100.
- ``softrod/ElasticaArmObstacleRandomOriginal-v0`` (case 4 as the original code ran it): reach
  (-0.8, 0.5, 0.35) m through 12 tilted cylinders drawn once for the env (again on a reset
  with a seed); 4 actions, 220 observations.

Actions are control points in [-1, 1]; in the port's cases the reward is -|tip - target|^2
(m^2), minus 0.5 (1 - (q . q_target)^2)^2 when reaching; a blow-up ends the episode
(terminated, reward -100). The port's episodes are truncated after 500 actions (5 s). docs/elastica_benchmark.md has the details and
the cross-check against gym-softrobot.
"""

from __future__ import annotations

from typing import Optional

import gymnasium as gym
import numpy as np

from . import _native
from ._config import check_seed


class ElasticaArmEnv(gym.Env):
    """``ElasticaArmEnv(case="tracking" | "reach" | "obstacle" | "obstacle_random" | "tracking_original" | "reach_original" | "obstacle_original" | "obstacle_random_original", costly_blowup=False, control_point_fractions=None)``.

    ``control_point_fractions`` (original cases): the muscles' inner control points as fractions
    of the arm, one a control point, increasing, in (0, 1); None keeps them evenly spaced, as the
    original code has them since 2020-11-02. ``(0.4, 0.9)`` is where cases 3 and 4's code had them
    before, when the paper's released logs were made (docs/elastica_benchmark.md).

    ``costly_blowup=True``: a blow-up costs -100 - 4.5 per action the episode had left instead of
    the port's -100, so ending an episode early never pays (docs/elastica_benchmark.md).

    ``info``: tip_target_distance (m), orientation_distance (reach), target (mm; m in
    the original cases), contact_steps (obstacle cases: simulation steps of the action with a
    cylinder touched).
    """

    metadata = {"render_modes": []}

    def __init__(self, case: str = "tracking", costly_blowup: bool = False, control_point_fractions=None):
        super().__init__()
        self._original = case in ("tracking_original", "reach_original", "obstacle_original", "obstacle_random_original")
        if self._original:
            if costly_blowup:
                raise ValueError("costly_blowup: the port's cases only (the original cases pay -1000 / -10000 for a blow-up)")
            fractions = None if control_point_fractions is None else [float(v) for v in control_point_fractions]
            self._env = _native.OriginalArmEnv({"tracking_original": "tracking", "reach_original": "reaching", "obstacle_original": "obstacle", "obstacle_random_original": "obstacle_random"}[case], fractions)
        elif control_point_fractions is not None:
            raise ValueError("control_point_fractions: the original cases only (the port's control points are evenly spaced)")
        else:
            self._env = _native.ArmEnv(case, bool(costly_blowup))
        self.case = case
        n = self._env.action_dim
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(n,), dtype=np.float64)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(self._env.obs_dim,), dtype=np.float64)
        self._done = True

    @property
    def max_episode_steps(self) -> int:
        return self._env.max_episode_steps

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        """A new episode; ``seed`` reseeds the env's draws (the moving target, the random nest).
        ``options={"path": (t0, frequencies (3 x 3), signs (3))}`` replays given target draws
        (tracking), ``options={"cylinders": [(start, axis, length, radius)] * 12}`` a given nest,
        ``options={"draws": (start (3), [(theta1, theta2), ...])}`` the original target's start
        and directions (tracking_original), ``options={"target": (position (3), theta_y)}`` its
        point and orientation (reach_original)."""
        super().reset(seed=check_seed(seed))
        options = options or {}
        path, cylinders, draws, target = options.get("path"), options.get("cylinders"), options.get("draws"), options.get("target")
        allowed = {"tracking": {"path"}, "obstacle_random": {"cylinders"}, "tracking_original": {"draws"}, "reach_original": {"target"}}.get(self.case, set())
        if set(options) - allowed:
            raise ValueError(f"options: {sorted(options)}; case {self.case!r} takes {sorted(allowed) or 'none'} ('path': tracking, 'cylinders': obstacle_random, 'draws': tracking_original, 'target': reach_original)")
        if target is not None:
            position, theta_y = target
            obs = self._env.reset_with_target([float(v) for v in position], float(theta_y))
        elif draws is not None:
            start, directions = draws
            obs = self._env.reset_with_draws([float(v) for v in start], [[float(a), float(b)] for a, b in directions])
        elif cylinders is not None:
            cs = [([float(v) for v in st], [float(v) for v in d], float(length), float(radius)) for st, d, length, radius in cylinders]
            obs = self._env.reset_with_cylinders(cs)
        elif path is not None:
            t0, freqs, signs = path
            obs = self._env.reset_with_path(float(t0), [[float(f) for f in row] for row in freqs], [float(s) for s in signs])
        else:
            obs = self._env.reset(seed)
        self._done = False
        return obs, {"target": self._env.target()}

    def step(self, action):
        if self._done:
            raise gym.error.ResetNeeded("call reset() first: the episode has ended or has not started")
        a = np.asarray(action, dtype=np.float64)
        if a.shape != self.action_space.shape:
            raise ValueError(f"action: shape {a.shape}, expected {self.action_space.shape}")
        if self._original:
            obs, reward, terminated, truncated, distance = self._env.step(a.tolist())
            orientation = 0.0
        else:
            obs, reward, terminated, truncated, distance, orientation = self._env.step(a.tolist())
        self._done = terminated or truncated
        info = {"tip_target_distance": distance, "target": self._env.target()}
        if self.case.startswith("obstacle"):
            info["contact_steps"] = self._env.take_contact_steps()
        if self.case == "reach":
            info["orientation_distance"] = orientation
        return obs, reward, terminated, truncated, info

    def node_positions(self) -> np.ndarray:
        """(n + 1, 3) node positions (mm; m in the original cases)."""
        return self._env.positions()
