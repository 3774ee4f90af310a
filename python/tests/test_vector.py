"""ThesisVectorEnv: bit-identical to the Rust VecEnv, to independent envs, and across thread counts."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import softrod
from softrod import _native
from softrod._config import resolve

# Short episodes with sampled targets, so that auto-resets and the target draw are exercised.
SHORT = dict(env__max_episode_steps=5, env__target__mode="sampled", env__target__pool_size=6, env__target__max_ramp_steps=3)


def _actions(steps, n, seed=0):
    return np.random.default_rng(seed).integers(0, 3, size=(steps, n, 4)).astype(np.uint8)


@pytest.mark.parametrize("mode", [AutoresetMode.SAME_STEP, AutoresetMode.NEXT_STEP])
@pytest.mark.parametrize("threads", [1, 2])
def test_equals_the_rust_vec_env_bit_for_bit(mode, threads):
    n, steps = 3, 13
    acts = _actions(steps, n)
    text, source, sets = resolve(None, None, SHORT)
    native_mode = "same_step" if mode == AutoresetMode.SAME_STEP else "next_step"
    ref_obs, ref_rew = _native.reference_vec_rollout(text, source, sets, 11, acts, 1, native_mode)
    v = softrod.ThesisVectorEnv(n, num_threads=threads, autoreset_mode=mode, **SHORT)
    assert v.num_threads == threads and v.metadata["autoreset_mode"] == mode
    obs, _ = v.reset(seed=11)
    assert np.array_equal(obs, ref_obs[0])
    for t in range(steps):
        obs, rew, term, trunc, info = v.step(acts[t])
        assert obs.tobytes() == ref_obs[t + 1].tobytes(), f"step {t}"
        assert rew.tobytes() == ref_rew[t].tobytes(), f"step {t}"


def test_same_step_equals_independent_envs_with_autoreset():
    n, steps = 2, 12
    acts = _actions(steps, n, seed=4)
    v = softrod.ThesisVectorEnv(n, **SHORT)
    singles = [softrod.ThesisEnv(**SHORT) for _ in range(n)]
    obs, _ = v.reset(seed=7)
    for i, e in enumerate(singles):
        o, _ = e.reset(seed=7 + i)
        assert np.array_equal(obs[i], o)
    finals = 0
    for t in range(steps):
        obs, rew, term, trunc, info = v.step(acts[t])
        for i, e in enumerate(singles):
            o, r, te, tr, inf = e.step(acts[t, i])
            assert (r, te, tr) == (rew[i], term[i], trunc[i])
            assert info["tip_error"][i] == inf["tip_error"]
            if te or tr:
                finals += 1
                assert info["_final_obs"][i] and np.array_equal(info["final_obs"][i], o)
                o, _ = e.reset()
            else:
                assert not info["_final_obs"][i] and info["final_obs"][i] is None
            assert np.array_equal(obs[i], o), f"step {t}, env {i}"
    assert finals == 2 * n


def test_next_step_resets_on_the_following_step():
    v = softrod.ThesisVectorEnv(2, autoreset_mode=AutoresetMode.NEXT_STEP, **SHORT)
    first, _ = v.reset(seed=0)
    for t in range(5):
        obs, rew, term, trunc, info = v.step(np.zeros((2, 4), dtype=np.int64))
    assert trunc.all() and "final_obs" not in info
    obs, rew, term, trunc, info = v.step(np.ones((2, 4), dtype=np.int64))
    assert np.array_equal(rew, [0.0, 0.0]) and not trunc.any()
    assert np.array_equal(info["episode_step"], [0, 0]) and np.array_equal(info["forces"], np.zeros((2, 4)))


def test_make_vec_gives_the_native_vector_env_and_spaces():
    v = gym.make_vec("softrod/Thesis-run4-v0", num_envs=4, vectorization_mode="vector_entry_point")
    assert isinstance(v.unwrapped, softrod.ThesisVectorEnv)
    assert v.observation_space.shape == (4, 40) and v.action_space.shape == (4, 4)
    obs, _ = v.reset(seed=0)
    assert v.observation_space.contains(obs)
    obs, *_ = v.step(v.action_space.sample())
    assert v.observation_space.contains(obs)


def test_bad_vector_actions_raise_value_error_and_move_nothing():
    v = softrod.ThesisVectorEnv(2)
    obs0, _ = v.reset(seed=0)
    for bad in [np.zeros((3, 4)), np.zeros((2, 3)), np.full((2, 4), 3), np.full((2, 4), -1), np.full((2, 4), np.nan), [["a"] * 4] * 2]:
        with pytest.raises(ValueError, match="action"):
            v.step(bad)
    obs, rew, *_ = v.step(np.zeros((2, 4), dtype=np.int64))
    assert np.array_equal(obs[:, :3], obs0[:, :3]), "the refused steps moved nothing (the base node)"


def test_reset_seed_leaves_room_for_every_env():
    """Env i gets seed + i: seed + num_envs - 1 must be below 2**64 (it wrapped to 0, 1, ...)."""
    v = softrod.ThesisVectorEnv(4)
    v.reset(seed=2**64 - 4)
    for seed in (2**64 - 3, 2**64 - 1):
        with pytest.raises(ValueError) as e:
            v.reset(seed=seed)
        assert f"seed = {seed}" in str(e.value) and f"0..={2**64 - 4}" in str(e.value), str(e.value)
    with pytest.raises(ValueError, match="seed"):
        v.reset(seed=-1)


@pytest.mark.parametrize("n", [-1, 0, 1025, 2**64, -(2**70)])
def test_num_envs_outside_1_to_1024_is_a_value_error(n):
    """ThesisVectorEnv(-1) raised OverflowError (a negative int into usize) without the field."""
    with pytest.raises(ValueError) as e:
        softrod.ThesisVectorEnv(n)
    assert f"num_envs = {n}" in str(e.value) and "1..=1024" in str(e.value), str(e.value)


FORK = r"""
import os, sys, warnings
import numpy as np
import softrod
warnings.simplefilter("ignore", DeprecationWarning)  # Python 3.12+: fork() of a threaded process
v = softrod.ThesisVectorEnv(3, num_threads=2)
v.reset(seed=0)
a = np.array([[1, 0, 0, 0], [0, 1, 0, 2], [0, 0, 1, 1]])
v.step(a)
r, w = os.pipe()
pid = os.fork()
if pid == 0:
    try:
        obs = v.step(a)[0]
        v.reset(seed=5)
        obs2 = v.step(a)[0]
        os.write(w, np.concatenate([obs.ravel(), obs2.ravel(), [v.num_threads]]).tobytes())
        os._exit(0)
    except BaseException as e:
        os.write(w, repr(e).encode())
        os._exit(3)
os.close(w)
data = b""
while True:
    chunk = os.read(r, 1 << 16)
    if not chunk:
        break
    data += chunk
_, status = os.waitpid(pid, 0)
assert os.waitstatus_to_exitcode(status) == 0, data
obs = v.step(a)[0]
v.reset(seed=5)
obs2 = v.step(a)[0]
assert data == np.concatenate([obs.ravel(), obs2.ravel(), [2]]).tobytes(), "the child steps as the parent does"
print("ok")
"""


def test_a_forked_child_steps_the_vector_env():
    """A ThesisVectorEnv stepped in the parent deadlocked when stepped in an os.fork() child
    (its rayon pool's threads are not in the child): the child builds a pool of its own. In a
    subprocess with a timeout, so that a deadlock fails the test instead of hanging it."""
    import os
    import signal
    import subprocess
    import sys

    p = subprocess.Popen([sys.executable, "-c", FORK], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        out, err = p.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)  # the child and its forked grandchild
        p.communicate()
        pytest.fail("the forked child deadlocked stepping the vector env")
    assert p.returncode == 0 and out.strip() == "ok", out + err
