"""softrod: a verified discrete Cosserat rod simulator of the University of Twente thesis'
pneumatic soft continuum robot, as Gymnasium environments.

- :class:`ThesisEnv`: one robot (``gymnasium.Env``); the thesis runs are registered as
  ``softrod/Thesis-run{1,2,3,1B,2B,3B,4}-v0`` (``gymnasium.make``, ``gymnasium.make_vec`` with
  ``vectorization_mode="vector_entry_point"`` gives the native vector env);
  ``softrod/Thesis-run4-recipe-v0`` is run 4 observed as softrod's recipes observe it (the
  actuator forces and the episode progress appended), the env of ``python/rl_zoo3/ppo.yml``.
- :class:`ThesisVectorEnv`: N robots on Rust threads (``gymnasium.vector.VectorEnv``).
- :class:`Simulation`: the simulator alone.
- :class:`ElasticaArmEnv`: the Elastica RL benchmark's arm, registered as
  ``softrod/ElasticaArm{Tracking,Reach,Obstacle,ObstacleRandom,TrackingOriginal,ReachOriginal,ObstacleOriginal,ObstacleRandomOriginal}-v0``.
- :func:`load_recording`: a whole-rod recording of ``softrod rollout / eval --record`` as numpy arrays.
"""

import gymnasium as _gym

from ._native import BlowUpError, __version__, arithmetic
from ._config import THESIS_RUNS
from .env import ThesisEnv
from .simulation import Simulation
from .recording import Recording, load_recording
from .vector import ThesisVectorEnv
from .elastica_arm import ElasticaArmEnv

__all__ = ["ThesisEnv", "ElasticaArmEnv", "ThesisVectorEnv", "Simulation", "Recording", "load_recording", "BlowUpError", "THESIS_RUNS", "OBSTACLE_REACH", "THESIS_RUN4_RECIPE_OBSERVATION", "arithmetic", "__version__"]


# The obstacle task (configs/obstacle_reach.yaml's env section over thesis run 4).
OBSTACLE_REACH = {
    "run": "4",
    "env__observation__forces": True,
    "env__observation__time": True,
    "env__obstacles__count": [1, 3],
    "env__obstacles__kinds": ["cylinder", "sphere"],
    "env__obstacles__radius": [0.004, 0.008],
    "env__obstacles__moving_probability": 0.5,
    "env__obstacles__amplitude": [0.005, 0.015],
    "env__obstacles__period": [2.0, 6.0],
    "env__obstacles__vulnerable_probability": 0.33,
    "env__obstacles__observe": 4,
    "env__obstacles__contact_weight": 0.05,
    "env__obstacles__vulnerable_penalty": 0.1,
}

# Run 4 with the observation of softrod's recipes (configs/ppo_tuned.yaml, configs/ppo_fast.yaml):
# the thesis' 40 values, the actuator forces and the episode progress. The MDP's dynamics,
# reward and target are run 4's. rl-zoo3's entry for it: python/rl_zoo3/ppo.yml.
THESIS_RUN4_RECIPE_OBSERVATION = {"run": "4", "env__observation__forces": True, "env__observation__time": True}


def _register() -> None:
    for name, case in [("Tracking", "tracking"), ("Reach", "reach"), ("Obstacle", "obstacle"), ("ObstacleRandom", "obstacle_random"), ("TrackingOriginal", "tracking_original"), ("ReachOriginal", "reach_original"), ("ObstacleOriginal", "obstacle_original"), ("ObstacleRandomOriginal", "obstacle_random_original")]:
        env_id = f"softrod/ElasticaArm{name}-v0"
        if env_id not in _gym.registry:
            _gym.register(id=env_id, entry_point="softrod.elastica_arm:ElasticaArmEnv", kwargs={"case": case}, max_episode_steps=None)
    _register_thesis("softrod/Thesis-run4-recipe-v0", THESIS_RUN4_RECIPE_OBSERVATION)
    _register_thesis("softrod/ObstacleReach-v0", OBSTACLE_REACH)
    for name in THESIS_RUNS:
        _register_thesis(f"softrod/Thesis-run{name}-v0", {"run": name})


def _register_thesis(env_id: str, kwargs: dict) -> None:
    """A ThesisEnv config under `env_id` (its native vector env as the vector entry point); the
    env truncates itself after env.max_episode_steps."""
    if env_id not in _gym.registry:
        _gym.register(
            id=env_id,
            entry_point="softrod.env:ThesisEnv",
            vector_entry_point="softrod.vector:ThesisVectorEnv",
            kwargs=dict(kwargs),
            max_episode_steps=None,
        )


_register()
