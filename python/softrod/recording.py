"""Whole-rod recordings written by ``softrod simulate --record-rod``, ``softrod rollout --record``
and ``softrod eval --record`` (JSON Lines: a header line, then one frame per line; see
docs/visualisation.md in the repository)."""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, Dict, Optional

import numpy as np

from . import _native

FORMAT = "softrod-recording"
VERSION = 1


@dataclass
class Recording:
    """A recording as numpy arrays (F frames, n elements, K actuators).

    - ``header``: the header line as a dict (``n_elements``, ``dt``, ``every_steps``, ``actuators``, ...).
    - ``step`` (F,), ``time`` (F,) in s.
    - ``positions`` (F, n+1, 3) in m; ``directors`` (F, n, 3, 3), row i of a 3x3 being d_(i+1)
      in global components; ``radii`` (F, n) in m; ``forces`` (F, K) in N.
    - ``target`` (F, 3) and ``tip_error`` (F,) in m, or None when the recording has no target.
    """

    header: Dict[str, Any]
    step: np.ndarray
    time: np.ndarray
    positions: np.ndarray
    directors: np.ndarray
    radii: np.ndarray
    forces: np.ndarray
    target: Optional[np.ndarray]
    tip_error: Optional[np.ndarray]

    @property
    def tip(self) -> np.ndarray:
        """The tip (last node) of every frame, (F, 3)."""
        return self.positions[:, -1, :]

    def __len__(self) -> int:
        return len(self.time)


def load_recording(path: "str | os.PathLike[str]") -> Recording:
    """Reads a recording; a malformed file raises ``ValueError`` naming the file and line.

    The file is read by the Rust reader that ``softrod animate`` and ``softrod view`` use
    (``softrod::recording::Recording``), so Python accepts exactly the files they accept: every
    number finite, every frame sized as the header says, a target on every frame or on none,
    frames forward in time. An unreadable file raises ``OSError`` (``FileNotFoundError``, ...).
    Memory: about the file's size while it is parsed, then the arrays (~0.4x the file).
    """
    d = _native.read_recording(os.fsdecode(path))
    return Recording(
        header=d["header"],
        step=d["step"],
        time=d["time"],
        positions=d["positions"],
        directors=d["directors"],
        radii=d["radii"],
        forces=d["forces"],
        target=d["target"],
        tip_error=d["tip_error"],
    )
