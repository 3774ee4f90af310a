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


def test_run_is_one_rust_run_bit_for_bit():
    """run(n) looks for Ctrl-C inside the one Rust run (n steps as several shorter runs would
    not be the same bits: each starts and ends with a half drift), so its bits are those of an
    uninterrupted run; gravity acts."""
    every = softrod.Simulation()._sim._signal_interval
    n = 2 * every + 1234
    for overrides in ({}, {"forcing__gravity": [0.0, -9.81, 0.0]}):
        a, c = (softrod.Simulation(**overrides) for _ in range(2))
        for s in (a, c):
            s.set_forces([0.02, 0.0, 0.01, 0.0])
        a.run(n)
        c.run(every), c.run(every), c.run(1234)
        assert a.steps == c.steps == n
        assert not np.array_equal(a.positions, c.positions), "chunked runs differ: the test would see chunking"
        # The same n steps one at a time agree with the run to round-off only; the run's own
        # bits are checked in Rust (sim::tests::run_until_stops_at_the_state_of_a_shorter_run).
    g, plain = softrod.Simulation(forcing__gravity=[0.0, -9.81, 0.0]), softrod.Simulation()
    g.run(n), plain.run(n)
    assert g.tip[1] < plain.tip[1] - 1e-6, "gravity acts"


INTERRUPT = r"""
import signal, sys, time
import numpy as np
import softrod
# As at a terminal: a child started with SIGINT ignored (a background job of a non-interactive
# shell) inherits the ignore, and Python then installs no KeyboardInterrupt handler.
signal.signal(signal.SIGINT, signal.default_int_handler)
sim = softrod.Simulation()
sim.set_forces([0.01, 0.0, 0.0, 0.0])
sim.run(3)
steps = sim.steps
print("ready", flush=True)
t0 = time.monotonic()
try:
    sim.run(10**12)
except KeyboardInterrupt:
    took = time.monotonic() - t0
    done = sim.steps - steps
    assert done > 0 and done % sim._sim._signal_interval == 0, done
    # The state is that of a run of the steps done, bit for bit.
    ref = softrod.Simulation()
    ref.set_forces([0.01, 0.0, 0.0, 0.0])
    ref.run(3)
    ref.run(done)
    assert np.array_equal(sim.positions, ref.positions) and np.array_equal(sim.directors, ref.directors)
    print(f"interrupted after {took:.2f} s ({done} steps)", flush=True)
    sys.exit(0)
print("finished 10**12 steps?")
sys.exit(1)
"""


def test_ctrl_c_interrupts_a_long_run():
    """Simulation().run(10**12) ignored SIGINT (one Rust call with the GIL released); now Ctrl-C
    raises KeyboardInterrupt within a fraction of a second."""
    import os
    import signal
    import subprocess
    import sys
    import time

    p = subprocess.Popen([sys.executable, "-c", INTERRUPT], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        assert p.stdout.readline().strip() == "ready", p.stderr.read()
        time.sleep(0.5)
        sent = time.monotonic()
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=30)
        latency = time.monotonic() - sent
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        p.communicate()
        pytest.fail("SIGINT did not interrupt run(10**12)")
    assert p.returncode == 0 and "interrupted" in out, out + err
    assert latency < 5.0, latency
