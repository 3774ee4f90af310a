"""softrod: a verified discrete Cosserat rod simulator of the University of Twente thesis'
pneumatic soft continuum robot, as Gymnasium environments.

- :class:`ThesisEnv`: one robot (``gymnasium.Env``); the thesis runs are registered as
  ``softrod/Thesis-run{1,2,3,1B,2B,3B,4}-v0`` (``gymnasium.make``, ``gymnasium.make_vec`` with
  ``vectorization_mode="vector_entry_point"`` gives the native vector env).
- :class:`ThesisVectorEnv`: N robots on Rust threads (``gymnasium.vector.VectorEnv``).
- :class:`Simulation`: the simulator alone.
- :func:`load_recording`: a whole-rod recording of ``softrod rollout / eval --record`` as numpy arrays.
"""

import gymnasium as _gym

from ._native import BlowUpError, __version__, arithmetic
from ._config import THESIS_RUNS
from .env import ThesisEnv
from .simulation import Simulation
from .recording import Recording, load_recording
from .vector import ThesisVectorEnv

__all__ = ["ThesisEnv", "ThesisVectorEnv", "Simulation", "Recording", "load_recording", "BlowUpError", "THESIS_RUNS", "arithmetic", "__version__"]


def _register() -> None:
    for name, run in THESIS_RUNS.items():
        env_id = f"softrod/Thesis-run{name}-v0"
        if env_id in _gym.registry:
            continue
        _gym.register(
            id=env_id,
            entry_point="softrod.env:ThesisEnv",
            vector_entry_point="softrod.vector:ThesisVectorEnv",
            kwargs={"run": name},
            max_episode_steps=None,  # the env truncates itself after env.max_episode_steps
        )


_register()
