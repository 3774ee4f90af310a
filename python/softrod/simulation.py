"""``softrod.Simulation``: the simulator alone, for users who do not do RL."""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from . import _native
from ._config import resolve


class Simulation:
    """The rod and its actuation (``softrod::Simulation``), stepped with PyElastica's position
    Verlet. ``Simulation(config=None, **overrides)``: config as for :class:`softrod.ThesisEnv`.

    ``step()`` one time step; ``run(n)`` n steps (the GIL released; Ctrl-C interrupts a long
    run with ``KeyboardInterrupt``, the steps done kept: the state is that of a run of that many steps);
    ``control_step(u)`` holds the commands u (each -1, 0, +1) for one control step. A blow-up
    raises :class:`softrod.BlowUpError` with the step, the time and the reason.
    """

    def __init__(self, config: Any = None, **overrides: Any):
        text, source, sets = resolve(config, None, overrides)
        self._sim = _native.Simulation(text, source, sets)

    def step(self) -> None:
        self._sim.step()

    def run(self, n: int) -> None:
        """n steps, the same bits as the Rust ``Simulation::run(n)``. Ctrl-C (any exception a
        Python signal handler raises) is looked for every few thousand steps: it is raised within
        tens of milliseconds, the run ending at that step (``steps`` says where; the state is
        exactly that of a run of the steps done)."""
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 0 <= int(n) < 2**64:
            raise ValueError(f"n = {n!r}: allowed an integer in 0..2**64 (steps)")
        self._sim.run(int(n))

    def control_step(self, u: Sequence[int]) -> None:
        u = np.asarray(u)
        count = len(self._sim.forces())
        if u.shape != (count,) or u.dtype.kind not in "iu" or np.any(np.abs(u) > 1):
            raise ValueError(f"u: {u.tolist()} must be one command in {{-1, 0, 1}} per actuator")
        self._sim.control_step([int(x) for x in u])

    def set_forces(self, forces: Sequence[float]) -> None:
        """Sets the actuator forces directly: exactly one per actuator (N, each in [0, max_force])."""
        count = len(self._sim.forces())
        try:
            f = np.asarray(forces, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"forces: {forces!r}: expected {count} numbers (one per actuator, N)") from None
        if f.shape != (count,):
            got = f"{f.shape[0]} values" if f.ndim == 1 else f"shape {f.shape}"
            raise ValueError(f"forces: {got}: expected exactly {count} (one per actuator, N)")
        self._sim.set_forces(f.tolist())

    @property
    def forces(self) -> np.ndarray:
        return self._sim.forces()

    @property
    def tip(self) -> np.ndarray:
        """Tip position (m)."""
        return self._sim.tip()

    @property
    def positions(self) -> np.ndarray:
        """(n + 1, 3) node positions (m)."""
        return self._sim.positions()

    @property
    def velocities(self) -> np.ndarray:
        """(n + 1, 3) node velocities (m/s)."""
        return self._sim.velocities()

    @property
    def directors(self) -> np.ndarray:
        """(n, 3, 3) element frames; row i of frame k is director d_(i+1) in global axes."""
        return self._sim.directors()

    @property
    def time(self) -> float:
        return self._sim.time

    @property
    def steps(self) -> int:
        return self._sim.steps

    @property
    def dt(self) -> float:
        return self._sim.dt

    @property
    def steps_per_control(self) -> int:
        return self._sim.steps_per_control
