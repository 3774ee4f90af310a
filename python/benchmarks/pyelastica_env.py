"""The thesis MDP on PyElastica 0.3.3, as a Gymnasium env: the baseline of the speed table.

The rod, damping, clamp and the four-actuator tip forcing are those of the PyElastica reference
runs (validation/reference/generate.py), stepped with PyElastica's PositionVerlet; the
observation (11 nodes, target, tip speed and direction) and reward scenario 3 follow
docs/model.md. Needs ``pip install pyelastica==0.3.3.post2``.
"""

import os
import sys

import gymnasium as gym
import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "validation", "reference"))

import elastica as ea  # noqa: E402
from elastica.timestepper import extend_stepper_interface  # noqa: E402

import generate as g  # noqa: E402

N = 30
NODES = [round(i * N / 10) for i in range(11)]
TARGET = np.array([0.0592, 0.0, 0.0783])
BONUS_RADIUS, BONUS_MAX_ACC, ACC_WEIGHT = 1.3e-3, 0.0035, 0.1


class PyElasticaThesisEnv(gym.Env):
    def __init__(self, steps_per_control=1000, max_episode_steps=60):
        self.steps_per_control, self.max_episode_steps = steps_per_control, max_episode_steps
        self.action_space = gym.spaces.MultiDiscrete([3, 3, 3, 3])
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (40,), dtype=np.float64)

    def _build(self):
        self.dt = g.time_step(N, 0.05)
        sim = g.Simulator()
        rod = ea.CosseratRod.straight_rod(
            N, np.zeros(3), np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0]),
            g.LENGTH, g.RADIUS, g.DENSITY, youngs_modulus=g.YOUNGS_MODULUS, shear_modulus=g.SHEAR_MODULUS)
        sim.append(rod)
        sim.constrain(rod).using(ea.OneEndFixedBC, constrained_position_idx=(0,), constrained_director_idx=(0,))
        self.command = [[0, 0, 0, 0]]
        state = g.ActuatorState(commands=lambda k: self.command[0])
        sim.add_forcing_to(rod).using(g.ThesisActuation, state)
        sim.dampen(rod).using(ea.AnalyticalLinearDamper, damping_constant=0.1, time_step=self.dt)
        sim.finalize()
        self.stepper = ea.PositionVerlet()
        self.do_step, self.stages = extend_stepper_interface(self.stepper, sim)
        self.sim, self.rod, self.t = sim, rod, np.float64(0.0)

    def _obs(self):
        v = self.rod.velocity_collection[:, -1]
        speed = float(np.linalg.norm(v))
        direction = v / speed if speed > 0 else np.zeros(3)
        x = self.rod.position_collection[:, NODES].T.ravel()
        return np.concatenate([x, TARGET, [speed], direction])

    def _distance(self):
        return float(np.linalg.norm(TARGET - self.rod.position_collection[:, -1]))

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._build()
        self.k = 0
        self.d0 = self._distance()
        return self._obs(), {"tip_error": self.d0}

    def step(self, action):
        # thesis coding: 0 keep, 1 increase, 2 decrease
        self.command[0] = [{0: 0, 1: 1, 2: -1}[int(a)] for a in action]
        for _ in range(self.steps_per_control):
            self.t = self.do_step(self.stepper, self.stages, self.sim, self.t, self.dt)
        self.k += 1
        d = self._distance()
        a_tip = float(np.linalg.norm(self.rod.acceleration_collection[:, -1]))
        reward = -d
        if d <= BONUS_RADIUS and a_tip < BONUS_MAX_ACC:
            reward += (self.d0 - d) - ACC_WEIGHT * a_tip
        return self._obs(), reward, False, self.k >= self.max_episode_steps, {"tip_error": d}
