"""softrod.Simulation: the thesis' single action against PyElastica 0.3.3, and consistency with the env."""

import numpy as np
import pytest

import softrod


def test_single_action_matches_pyelastica():
    """Raise F3 for one control step, hold to 10.01 s: PyElastica 0.3.3 puts the tip at
    x = 0.0009259887681060778, z = 0.10007195299149499 m. The project's gate on PyElastica
    agreement is 1e-8 m (validation/tests/suite/thesis_numbers.rs checks the same run in Rust)."""
    sim = softrod.Simulation()
    sim.control_step([0, 0, 1, 0])
    assert sim.forces[2] == pytest.approx(0.01, abs=1e-15)
    sim.control_step([0, 0, 0, 0])  # commands are held until changed: F3 stays at 0.01 N from here
    sim.run(58_060)
    tip = sim.tip
    assert sim.steps == 60_060 and sim.time == pytest.approx(10.01, rel=1e-9)
    assert abs(tip[0] - 0.0009259887681060778) < 1e-8
    assert abs(tip[1]) < 1e-15
    assert abs(tip[2] - 0.10007195299149499) < 1e-8


def test_simulation_and_env_agree_bit_for_bit():
    env = softrod.ThesisEnv()
    env.reset(seed=0)
    sim = softrod.Simulation()
    for a, u in [([1, 0, 0, 0], [1, 0, 0, 0]), ([0, 1, 2, 0], [0, 1, -1, 0]), ([0, 0, 0, 1], [0, 0, 0, 1])]:
        *_, info = env.step(a)
        sim.control_step(u)
        assert np.array_equal(sim.tip, info["tip"])
    assert np.array_equal(sim.positions, env.node_positions())
    assert np.array_equal(sim.directors, env.directors())


def test_arrays_and_step():
    sim = softrod.Simulation(rod__n_elements=10)
    assert sim.positions.shape == (11, 3) and sim.directors.shape == (10, 3, 3) and sim.velocities.shape == (11, 3)
    sim.set_forces([0.0, 0.0, 0.05, 0.0])
    sim.step()
    assert sim.steps == 1 and sim.velocities[-1, 2] > 0.0, "a chamber's pressure pushes the tip along the rod"
    sim.run(2000)
    assert sim.tip[0] > 0.0 and sim.steps == 2001, "and its moment bends it toward +x"
    assert softrod.arithmetic() in ("fma", "pyelastica")
