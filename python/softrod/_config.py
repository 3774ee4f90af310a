"""How the Python classes turn ``config`` and keyword overrides into what the Rust side reads.

A config is ``None`` (the thesis model), a path to a YAML file (as ``softrod train`` reads it: a
file without a ``rod:`` section is a recipe written over the thesis model, e.g.
``configs/ppo_tuned.yaml``), or a dict with the same structure as the YAML (JSON is YAML, so it is
passed on as JSON text). Keyword overrides name a dotted key with ``__`` for each dot:
``env__reward__scenario=1`` is ``--set env.reward.scenario=1``.
"""

from __future__ import annotations

import json
import os
from typing import Any, Mapping, Optional, Sequence, Tuple

from . import _native

THESIS_RUNS = {
    name: {"scenario": scenario, "target": list(target), "batch_size": batch_size, "episodes": episodes, "thesis_tip_mm": tip}
    for (name, scenario, target, batch_size, episodes, tip) in _native.thesis_runs()
}


def _json_value(value: Any) -> str:
    def default(o: Any) -> Any:
        if hasattr(o, "tolist"):
            return o.tolist()
        raise TypeError(f"{type(o).__name__} is not a config value")

    return json.dumps(value, default=default, allow_nan=True).replace("NaN", ".nan").replace("Infinity", ".inf")


def resolve(
    config: Any = None,
    run: Optional[str] = None,
    overrides: Optional[Mapping[str, Any]] = None,
) -> Tuple[str, str, list]:
    """(YAML text, its name for messages, ``key=value`` overrides)."""
    if config is None:
        text, source = "", "thesis config"
    elif isinstance(config, (str, os.PathLike)):
        path = os.fspath(config)
        if not os.path.isfile(path):
            raise FileNotFoundError(f"config: no such file {path!r} (pass a YAML path, a dict or None)")
        with open(path, encoding="utf-8") as f:
            text, source = f.read(), path
    elif isinstance(config, Mapping):
        text, source = _json_value(dict(config)), "config dict"
    else:
        raise TypeError(f"config: expected None, a path or a dict, got {type(config).__name__}")
    sets = []
    if run is not None:
        if str(run) not in THESIS_RUNS:
            raise ValueError(f"run = {run!r}: allowed one of {sorted(THESIS_RUNS)} (the thesis' PPO runs)")
        r = THESIS_RUNS[str(run)]
        sets += [f"env.reward.scenario={r['scenario']}", f"env.target.position={_json_value(r['target'])}"]
    for key, value in (overrides or {}).items():
        if not isinstance(key, str) or not key:
            raise ValueError(f"override {key!r}: a key name such as env__reward__scenario")
        sets.append(f"{key.replace('__', '.')}={_json_value(value)}")
    return text, source, sets


def check_seed(seed: Optional[int], name: str = "seed") -> Optional[int]:
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, int) and not hasattr(seed, "__index__"):
        raise TypeError(f"{name}: expected an int, got {type(seed).__name__}")
    seed = int(seed)
    if not 0 <= seed < 2**64:
        raise ValueError(f"{name} = {seed}: allowed an integer in 0..2**64")
    return seed


def check_actions(action: Any, nvec: Sequence[int], batch: Optional[int] = None):
    """The action as a uint8 array, or ValueError naming what is wrong."""
    import numpy as np

    a = np.asarray(action)
    shape = (len(nvec),) if batch is None else (batch, len(nvec))
    if a.shape != shape:
        raise ValueError(f"action: shape {a.shape}, expected {shape}")
    if a.dtype.kind not in "iub":
        if a.dtype.kind == "f" and np.all(np.isfinite(a)) and np.all(a == np.round(a)):
            a = a.astype(np.int64)
        else:
            raise ValueError(f"action: dtype {a.dtype}, expected integers in 0..{max(nvec) - 1}")
    high = np.asarray(nvec)
    if np.any(a < 0) or np.any(a >= high):
        raise ValueError(f"action: {a.tolist()} outside MultiDiscrete({list(nvec)}) (0 keep, 1 increase, 2 decrease)")
    return np.ascontiguousarray(a, dtype=np.uint8)
