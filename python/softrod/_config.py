"""How the Python classes turn ``config`` and keyword overrides into what the Rust side reads.

A config is ``None`` (the thesis model), a path to a YAML file (as ``softrod train`` reads it: a
file without a ``rod:`` section is a recipe written over the thesis model, e.g.
``configs/ppo_tuned.yaml``), or a dict with the same structure as the YAML (JSON is YAML, so it is
passed on as JSON text). Keyword overrides name a dotted key with ``__`` for each dot:
``env__reward__scenario=1`` is ``--set env.reward.scenario=1``.
"""

from __future__ import annotations

import math
import os
from typing import Any, Mapping, Optional, Sequence, Tuple

from . import _native

THESIS_RUNS = {
    name: {"scenario": scenario, "target": list(target), "batch_size": batch_size, "episodes": episodes, "thesis_tip_mm": tip}
    for (name, scenario, target, batch_size, episodes, tip) in _native.thesis_runs()
}


# Deepest nesting of lists and dicts a config value may have (a cyclic list would recurse forever).
_MAX_DEPTH = 32

# Characters written as escapes in a quoted YAML scalar: C0 and C1 controls, DEL, the line and
# paragraph separators and the byte-order mark (YAML's non-printable characters and line breaks).
_ESCAPED = {c for c in range(0x20)} | {c for c in range(0x7F, 0xA0)} | {0x2028, 0x2029, 0xFEFF}


def _quote(s: str) -> str:
    """A double-quoted YAML (and JSON) scalar holding ``s`` exactly."""
    out = ['"']
    for ch in s:
        c = ord(ch)
        if ch == '"':
            out.append('\\"')
        elif ch == "\\":
            out.append("\\\\")
        elif c in _ESCAPED:
            out.append(f"\\u{c:04x}")
        elif 0xD800 <= c <= 0xDFFF:
            raise ValueError(f"config: string {s!r} holds a lone surrogate (U+{c:04X}): not text")
        else:
            out.append(ch)
    out.append('"')
    return "".join(out)


def _json_value(value: Any, _depth: int = 0) -> str:
    """``value`` as YAML flow text (JSON, except non-finite floats: ``.nan``, ``.inf``, ``-.inf``).

    Written value by value, so a string is never altered (a text replacement of ``NaN`` after
    ``json.dumps`` also rewrote ``"NaN"`` inside strings). Accepted: None, bools, ints, floats,
    strings, lists and tuples, dicts with string keys, numpy scalars and arrays (as their
    ``tolist()``).
    """
    if _depth > _MAX_DEPTH:
        raise ValueError(f"config: a value nested more than {_MAX_DEPTH} levels deep (a list or dict that holds itself?)")
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(int(value))
    if isinstance(value, float):
        if math.isnan(value):
            return ".nan"
        if math.isinf(value):
            return ".inf" if value > 0 else "-.inf"
        return repr(float(value))
    if isinstance(value, str):
        return _quote(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_json_value(v, _depth + 1) for v in value) + "]"
    if isinstance(value, Mapping):
        items = []
        for k, v in value.items():
            if not isinstance(k, str):
                raise TypeError(f"config: key {k!r} is a {type(k).__name__}: keys are strings")
            items.append(f"{_quote(k)}: {_json_value(v, _depth + 1)}")
        return "{" + ", ".join(items) + "}"
    if callable(getattr(value, "tolist", None)):
        return _json_value(value.tolist(), _depth + 1)
    raise TypeError(f"{type(value).__name__} is not a config value")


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


def _compact(v: Any) -> str:
    """A number as short text (1e+300, not its 301 digits)."""
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def check_actions(action: Any, nvec: Sequence[int], batch: Optional[int] = None):
    """The action as a uint8 array, or ValueError naming what is wrong."""
    import numpy as np

    a = np.asarray(action)
    shape = (len(nvec),) if batch is None else (batch, len(nvec))
    if a.shape != shape:
        raise ValueError(f"action: shape {a.shape}, expected {shape}")
    allowed = f"integers in 0..{max(nvec) - 1}"
    if a.dtype.kind == "b":
        raise ValueError(f"action: dtype bool, expected {allowed} (True and False are not actions)")
    if a.dtype.kind not in "iuf":
        raise ValueError(f"action: dtype {a.dtype}, expected {allowed}")
    if a.dtype.kind == "f" and not (np.all(np.isfinite(a)) and np.all(a == np.round(a))):
        bad = tuple(int(i) for i in np.argwhere(~(np.isfinite(a) & (a == np.round(a))))[0])
        raise ValueError(f"action[{', '.join(map(str, bad))}] = {_compact(float(a[bad]))}: expected {allowed}")
    # The range on the values as they are (a float 1e300 converted to int64 first would read
    # as -9223372036854775808).
    high = np.broadcast_to(np.asarray(nvec), shape)
    outside = (a < 0) | (a >= high)
    if np.any(outside):
        bad = tuple(int(i) for i in np.argwhere(outside)[0])
        v = a[bad].item()
        raise ValueError(
            f"action[{', '.join(map(str, bad))}] = {_compact(v)}: outside MultiDiscrete({list(nvec)}), allowed 0..{int(high[bad]) - 1} (0 keep, 1 increase, 2 decrease)"
        )
    return np.ascontiguousarray(a, dtype=np.uint8)
