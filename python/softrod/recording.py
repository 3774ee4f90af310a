"""Whole-rod recordings written by ``softrod simulate --record-rod``, ``softrod rollout --record``
and ``softrod eval --record`` (JSON Lines: a header line, then one frame per line; see
docs/visualisation.md in the repository)."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import Any, Dict, Optional

import numpy as np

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
    """Reads a recording; a malformed file raises ``ValueError`` naming the file and line."""
    path = os.fspath(path)
    with open(path, encoding="utf-8") as f:
        lines = [(i + 1, line) for i, line in enumerate(f) if line.strip()]
    if not lines:
        raise ValueError(f"{path}:1: empty file: a recording starts with its header line")
    line_no, first = lines[0]
    try:
        header = json.loads(first)
    except json.JSONDecodeError as e:
        raise ValueError(f"{path}:{line_no}: not a softrod recording ({e})") from None
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        raise ValueError(f'{path}:{line_no}: not a softrod recording: the first line must be a JSON header with "format": "{FORMAT}"')
    if header.get("version") != VERSION:
        raise ValueError(f"{path}:{line_no}: recording version {header.get('version')} (this package reads version {VERSION})")
    n, k = int(header["n_elements"]), len(header["actuators"])
    frames = []
    for line_no, line in lines[1:]:
        try:
            fr = json.loads(line)
        except json.JSONDecodeError as e:
            raise ValueError(f"{path}:{line_no}: frame: {e}") from None
        sizes = (len(fr["positions"]), len(fr["directors"]), len(fr["radii"]), len(fr["forces"]))
        if sizes != (n + 1, n, n, k):
            raise ValueError(f"{path}:{line_no}: frame sizes {sizes} (the header says {n + 1} nodes, {n} elements, {k} actuators)")
        frames.append(fr)
    if not frames:
        raise ValueError(f"{path}:1: the recording has a header but no frames")
    has_target = all(fr["target"] is not None for fr in frames)
    return Recording(
        header=header,
        step=np.array([fr["step"] for fr in frames], dtype=np.int64),
        time=np.array([fr["time"] for fr in frames], dtype=np.float64),
        positions=np.array([fr["positions"] for fr in frames], dtype=np.float64),
        directors=np.array([fr["directors"] for fr in frames], dtype=np.float64).reshape(len(frames), n, 3, 3),
        radii=np.array([fr["radii"] for fr in frames], dtype=np.float64),
        forces=np.array([fr["forces"] for fr in frames], dtype=np.float64).reshape(len(frames), k),
        target=np.array([fr["target"] for fr in frames], dtype=np.float64) if has_target else None,
        tip_error=np.array([fr["tip_error"] for fr in frames], dtype=np.float64) if has_target else None,
    )
