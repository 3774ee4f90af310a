"""Bad input from Python: a ValueError (or TypeError) naming the field and the allowed range; a
blow-up ends the episode; nothing crashes the interpreter."""

import subprocess
import sys
import textwrap

import gymnasium as gym
import numpy as np
import pytest

import softrod


@pytest.mark.parametrize(
    "overrides, field, allowed",
    [
        ({"rod__n_elements": 0}, "rod.n_elements", "integer"),
        ({"rod__youngs_modulus": float("nan")}, "rod.youngs_modulus", "number"),
        ({"damping__constant": -1.0}, "damping.constant", ""),
        ({"env__reward__scenario": 7}, "env.reward.scenario", "1, 2 or 3"),
        ({"env__max_episode_steps": 0}, "env.max_episode_steps", "1..=10000000"),
        ({"time__dt_factor": 1e9}, "time.dt_factor", "(0, 10]"),
        ({"env__target__position": [5.0, 0.0, 0.0]}, "env.target.position", ""),
    ],
)
def test_bad_config_names_field_and_range(overrides, field, allowed):
    with pytest.raises(ValueError) as e:
        softrod.ThesisEnv(**overrides)
    assert field in str(e.value) and allowed in str(e.value), str(e.value)


def test_unknown_keys_and_types_are_named():
    with pytest.raises(ValueError, match="nonsense"):
        softrod.ThesisEnv(env__nonsense=1)
    with pytest.raises(ValueError, match="n_elements"):
        softrod.ThesisEnv(rod__n_elements="many")
    with pytest.raises(ValueError, match="rod"):
        softrod.ThesisEnv(config={"rod": 3})
    with pytest.raises(ValueError, match="run"):
        softrod.ThesisEnv(run="5")
    with pytest.raises(FileNotFoundError, match="config"):
        softrod.ThesisEnv(config="/no/such.yaml")
    with pytest.raises(ValueError, match="num_envs"):
        softrod.ThesisVectorEnv(0)
    with pytest.raises(ValueError, match="seed"):
        softrod.ThesisEnv().reset(seed=-1)


def test_bad_actions():
    env = softrod.ThesisEnv()
    with pytest.raises(gym.error.ResetNeeded):
        env.step([0, 0, 0, 0])
    env.reset(seed=0)
    for bad in [[0, 0, 0], [0, 0, 0, 3], [-1, 0, 0, 0], [0.5, 0, 0, 0], [np.inf, 0, 0, 0], "abcd", None]:
        with pytest.raises(ValueError, match="action"):
            env.step(bad)


def test_blow_up_ends_the_episode_with_its_reason():
    # dt_factor 0.3 is twice the stable limit (0.14): the rod blows up within the first control step.
    env = softrod.ThesisEnv(time__dt_factor=0.3)
    env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step([1, 1, 1, 1])
    assert terminated and not truncated and reward == -500.0
    assert isinstance(info["blow_up"], str) and info["blow_up"]
    assert np.isfinite(obs).all(), "the observation is the last finite one, never NaN"
    sim = softrod.Simulation(time__dt_factor=0.3)
    sim.set_forces([0.1, 0.0, 0.0, 0.0])
    with pytest.raises(softrod.BlowUpError):
        sim.run(10_000)


HOSTILE = r"""
import numpy as np, softrod, gymnasium as gym
cases = [
    lambda: softrod.ThesisEnv(rod__n_elements=10**18),
    lambda: softrod.ThesisEnv(rod__n_elements=-5),
    lambda: softrod.ThesisEnv(rod__length=float("inf")),
    lambda: softrod.ThesisEnv(rod__radius=1e308),
    lambda: softrod.ThesisEnv(actuation__steps_per_control=2**63),
    lambda: softrod.ThesisEnv(actuation__rate_per_step=float("-inf")),
    lambda: softrod.ThesisEnv(env__target__pool_size=10**15, env__target__mode="sampled"),
    lambda: softrod.ThesisEnv(config={"rod": {"n_elements": [1, 2]}}),
    lambda: softrod.ThesisEnv(config={"a" * 100000: 1}),
    lambda: softrod.ThesisEnv(config={"env": {"reward": {"scenario": {"x": {"y": {"z": 1}}}}}}),
    lambda: softrod.ThesisEnv(rod__start="[1, 2"),
    lambda: softrod.ThesisEnv(env__target__position=[np.nan, 0, 0]),
    lambda: softrod.ThesisVectorEnv(10**9),
    lambda: softrod.ThesisVectorEnv(2, num_threads=10**9),
    lambda: softrod.ThesisEnv().reset(seed=2**70),
    lambda: softrod.Simulation().run(-1),
    lambda: softrod.Simulation().control_step([5, 0, 0, 0]),
    lambda: softrod.Simulation().control_step([1, 0]),
    lambda: softrod.Simulation().set_forces([float("nan")] * 4),
    lambda: softrod.Simulation().set_forces([1e300] * 4),
    lambda: softrod.Simulation().set_forces([0.1] * 9),
    lambda: softrod._native.Env("rod: [", "x", []),
    lambda: softrod._native.Env("\t- a", "x", ["rod.n_elements=3"]),
    lambda: softrod._native.VecEnv("", "x", [], 2).step(np.zeros((2, 4), dtype=np.uint8)),
    lambda: softrod._native.VecEnv("", "x", [], 2, 1, "whenever"),
]
raised = []
for i, c in enumerate(cases):
    try:
        c()
        raised.append((i, None))
    except BaseException as e:  # a Rust panic would surface as pyo3's PanicException (a BaseException)
        raised.append((i, type(e).__name__))
print(raised)
bad = [(i, t) for i, t in raised if t not in ("ValueError", "TypeError", "OverflowError", "FileNotFoundError")]
assert not bad, bad
"""


def test_hostile_inputs_raise_python_errors_and_never_crash():
    """In a subprocess, so that an abort would be seen as a return code, not lose the test run."""
    r = subprocess.run([sys.executable, "-c", HOSTILE], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr


def test_config_strings_are_never_rewritten():
    """_json_value wrote json.dumps(...) with NaN / Infinity replaced in the text, so a string
    holding "NaN" or "Infinity" was altered too; values are now written one by one."""
    import json

    from softrod._config import _json_value

    assert _json_value({"s": "NaN and Infinity", "t": ["-Infinity", "NaN"]}) == '{"s": "NaN and Infinity", "t": ["-Infinity", "NaN"]}'
    assert _json_value([float("nan"), float("inf"), -float("inf"), 1e300, -0.0, 0.1]) == "[.nan, .inf, -.inf, 1e+300, -0.0, 0.1]"
    assert _json_value((True, False, None, 3, 2**70)) == "[true, false, null, 3, 1180591620717411303424]"
    assert _json_value(np.array([[1.5, np.nan]])) == "[[1.5, .nan]]"
    assert _json_value([np.float32(0.5), np.int64(-3), np.bool_(True), np.uint8(7)]) == "[0.5, -3, true, 7]"
    # Strings quoted as JSON (and YAML) read them: quotes, backslashes, controls, any Unicode.
    for s in ['a"b', "back\\slash", "tab\tnew\nline", "\x00\x1f\x7f\x85", "é ü 漢字 😀", "\u2028\u2029\ufeff", "NaN", ".nan", "- x: [y]"]:
        assert json.loads(_json_value(s)) == s
    # The Rust side reads a string back unaltered: its error names the value as given.
    with pytest.raises(ValueError) as e:
        softrod.ThesisEnv(env__target__mode="NaN Infinity")
    assert "NaN Infinity" in str(e.value) and ".nan" not in str(e.value) and ".inf" not in str(e.value), str(e.value)
    cyclic = []
    cyclic.append(cyclic)
    with pytest.raises(ValueError, match="nested"):
        softrod.ThesisEnv(env__target__position=cyclic)
    with pytest.raises(TypeError, match="config value"):
        softrod.ThesisEnv(env__target__position={1, 2, 3})


def test_bool_and_huge_float_actions_are_refused_by_value():
    env = softrod.ThesisEnv()
    env.reset(seed=0)
    v = softrod.ThesisVectorEnv(2)
    v.reset(seed=0)
    with pytest.raises(ValueError, match=r"action: dtype bool"):
        env.step([True, False, False, True])
    with pytest.raises(ValueError, match=r"action: dtype bool"):
        v.step(np.ones((2, 4), dtype=bool))
    # 1e300 was reported as -9223372036854775808 (converted to int64 before the range check).
    with pytest.raises(ValueError) as e:
        env.step([0, 1e300, 0, 0])
    assert "action[1] = 1e+300" in str(e.value) and "allowed 0..2" in str(e.value) and "-9223372036854775808" not in str(e.value), str(e.value)
    with pytest.raises(ValueError) as e:
        v.step(np.array([[0, 0, 0, 0], [0, 0, -1e300, 0]]))
    assert "action[1, 2] = -1e+300" in str(e.value), str(e.value)
    with pytest.raises(ValueError, match=r"action\[0, 3\] = 3: outside"):
        v.step(np.array([[0, 0, 0, 3], [0, 0, 0, 0]]))
    # Whole floats still pass, as before.
    env.step(np.array([0.0, 1.0, 2.0, 0.0]))


def test_set_forces_wants_one_value_per_actuator():
    """[0.1, 0.2] on the 4-actuator model zero-filled the other two."""
    sim = softrod.Simulation()
    for bad in ([0.01, 0.02], [0.01] * 5, [], [[0.01] * 4]):
        with pytest.raises(ValueError) as e:
            sim.set_forces(bad)
        assert "forces" in str(e.value) and "expected exactly 4" in str(e.value), str(e.value)
    with pytest.raises(ValueError, match="forces"):
        sim.set_forces(["a", "b", "c", "d"])
    with pytest.raises(ValueError, match="forces"):
        softrod._native.Simulation("", "x", []).set_forces([0.01])
    assert sim.forces.tolist() == [0.0] * 4, "the refused calls set nothing"
    sim.set_forces([0.01, 0.02, 0.0, 0.03])
    assert sim.forces.tolist() == [0.01, 0.02, 0.0, 0.03]


MEMORY_BOUND = r"""
import resource, sys
# An address-space limit, so that a missing bound fails (MemoryError or an abort) instead of
# taking the machine's memory (1024 rods of 10 000 elements: ~25 GB).
resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))
import softrod
try:
    softrod.ThesisVectorEnv(1024, rod__n_elements=10000)
except (ValueError, MemoryError) as e:
    print(type(e).__name__, e)
    sys.exit(0)
print("built")
sys.exit(1)
"""


def test_a_vector_env_too_big_for_memory_is_refused():
    r = subprocess.run([sys.executable, "-c", MEMORY_BOUND], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, f"return code {r.returncode}: {r.stdout}{r.stderr[-2000:]}"
    assert "num_envs" in r.stdout, r.stdout
