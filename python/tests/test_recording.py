import subprocess

import numpy as np
import pytest

import softrod


def record(tmp_path, softrod_bin, repo, actions, every=1):
    csv = tmp_path / "actions.csv"
    csv.write_text("a1,a2,a3,a4\n" + "\n".join(",".join(map(str, a)) for a in actions) + "\n")
    rec = tmp_path / "run.rec.jsonl"
    subprocess.run(
        [str(softrod_bin), "rollout", "--config", str(repo / "configs" / "thesis.yaml"), "--actions", str(csv),
         "--out", str(tmp_path / "run.jsonl"), "--record", str(rec), "--record-every", str(every)],
        check=True,
        capture_output=True,
    )
    return rec


def test_a_cli_recording_holds_the_python_envs_states_bit_for_bit(tmp_path, softrod_bin, repo):
    """`softrod rollout --record` read with load_recording equals ThesisEnv's node positions,
    directors, tip error and forces after every step of the same actions."""
    actions = np.random.default_rng(2).integers(0, 3, size=(10, 4))
    rec = softrod.load_recording(record(tmp_path, softrod_bin, repo, actions))
    assert len(rec) == 11 and rec.header["source"] == "rollout"
    assert rec.positions.shape == (11, 31, 3) and rec.directors.shape == (11, 30, 3, 3)
    assert rec.radii.shape == (11, 30) and rec.forces.shape == (11, 4)
    env = softrod.ThesisEnv(config=repo / "configs" / "thesis.yaml")
    env.reset(seed=0)
    assert rec.positions[0].tolist() == env.node_positions().tolist()
    for k, a in enumerate(actions, start=1):
        _, _, _, _, info = env.step(a)
        assert rec.positions[k].tolist() == env.node_positions().tolist()
        assert rec.directors[k].tolist() == env.directors().tolist()
        assert rec.tip_error[k] == info["tip_error"]
        assert rec.forces[k].tolist() == list(info["forces"])
    assert np.array_equal(rec.tip, rec.positions[:, -1])


def test_bad_recordings_raise_value_errors_naming_the_line(tmp_path, softrod_bin, repo):
    rec = record(tmp_path, softrod_bin, repo, [[0, 0, 1, 0]] * 3)
    lines = rec.read_text().splitlines()
    bad = tmp_path / "bad.jsonl"
    for text, needle in [
        ("", ":1: empty file"),
        ('{"format": "other"}\n', "not a softrod recording"),
        (lines[0].replace('"version":1', '"version":7') + "\n" + lines[1], "version 7"),
        (lines[0] + "\n", "no frames"),
        (lines[0] + "\n" + lines[1][:30], ":2: frame"),
        (lines[0].replace('"n_elements":30', '"n_elements":3') + "\n" + lines[1], ":2: frame sizes"),
    ]:
        bad.write_text(text)
        with pytest.raises(ValueError, match=needle):
            softrod.load_recording(bad)


# ---------------------------------------------------------------------------------------------
# The reader is the Rust one (softrod::recording::Recording): the same files accepted and refused
# as `softrod animate` / `softrod view`, every error a ValueError with file:line.

import json
import random
import re
import sys
import textwrap

HEADER = {
    "format": "softrod-recording",
    "version": 1,
    "source": "simulate",
    "n_elements": 3,
    "length": 0.1,
    "dt": 1.5e-5,
    "every_steps": 10,
    "actuators": [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]],
    "lever_arm": 0.5,
    "max_force": 0.1,
    "fields": [["step", "simulation steps completed"], ["time", "s"]],
}


def small_frames(n=3, frames=4, target=True, obstacles=False, rng=None):
    rng = rng or random.Random(0)
    out = []
    for i in range(frames):
        f = {
            "step": 10 * i,
            "time": 1.5e-4 * i,
            "positions": [[rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3), 0.1 * j / n] for j in range(n + 1)],
            "directors": [[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0] for _ in range(n)],
            "radii": [0.005 + rng.uniform(0, 1e-4) for _ in range(n)],
            "forces": [0.01 * i, 0.0, 0.002, 0.0],
            "target": [0.0, 0.01, 0.09] if target else None,
            "tip_error": rng.uniform(0, 0.02) if target else None,
        }
        if obstacles:
            f["obstacles"] = [{"kind": "sphere", "center": [0.0, 0.02, 0.05], "axis": [0.0, 0.0, 0.0], "length": 0.0, "radius": 0.004,
                               "force": [0.0, 0.0, 0.0], "touching": False, "vulnerable": True}]
        out.append(f)
    return out


def small_text(header=None, frames=None, **kw):
    lines = [json.dumps(header or HEADER, separators=(",", ":"))]
    lines += [json.dumps(f, separators=(",", ":")) for f in (frames if frames is not None else small_frames(**kw))]
    return "\n".join(lines) + "\n"


def test_a_small_recording_reads_as_the_dataclass(tmp_path):
    frames = small_frames()
    p = tmp_path / "r.jsonl"
    p.write_text(small_text(frames=frames))
    r = softrod.load_recording(p)
    assert isinstance(r, softrod.Recording) and len(r) == 4
    assert r.header == HEADER
    assert r.step.dtype == np.int64 and r.step.tolist() == [0, 10, 20, 30]
    assert r.time.dtype == np.float64 and r.time.tolist() == [f["time"] for f in frames]
    assert r.positions.shape == (4, 4, 3) and r.positions.tolist() == [f["positions"] for f in frames]
    assert r.directors.shape == (4, 3, 3, 3) and r.directors[2, 1].tolist() == [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    assert r.radii.tolist() == [f["radii"] for f in frames] and r.forces.tolist() == [f["forces"] for f in frames]
    assert r.target.shape == (4, 3) and r.tip_error.tolist() == [f["tip_error"] for f in frames]
    assert np.array_equal(r.tip, r.positions[:, -1])
    p.write_text(small_text(target=False, obstacles=True))
    r = softrod.load_recording(str(p))
    assert r.target is None and r.tip_error is None and r.positions.shape == (4, 4, 3)
    with pytest.raises(FileNotFoundError, match="no-such"):
        softrod.load_recording(tmp_path / "no-such.jsonl")
    with pytest.raises(IsADirectoryError):
        softrod.load_recording(tmp_path)


def _mixed_target(text):
    lines = text.splitlines()
    f = json.loads(lines[3])
    f["target"] = f["tip_error"] = None
    lines[3] = json.dumps(f)
    return "\n".join(lines)


def _deep(text):
    lines = text.splitlines()
    lines[1] = lines[1][:-1] + ',"extra":' + "[" * 100_000 + "]" * 100_000 + "}"
    return "\n".join(lines)


def _field(line_no, key, raw):
    def edit(text):
        lines = text.splitlines()
        f = json.loads(lines[line_no])
        f[key] = "@@"
        lines[line_no] = json.dumps(f).replace('"@@"', raw)
        return "\n".join(lines)

    return edit


def _drop(line_no, key):
    def edit(text):
        lines = text.splitlines()
        f = json.loads(lines[line_no])
        del f[key]
        lines[line_no] = json.dumps(f)
        return "\n".join(lines)

    return edit


@pytest.mark.parametrize(
    "edit, line, needle",
    [
        # The Python reader accepted these (NaN, inf and 1e400 as floats; a float or bool version).
        (_field(2, "time", "NaN"), 3, "frame"),
        (_field(2, "radii", "[0.005, Infinity, 0.005]"), 3, "frame"),
        (_field(2, "tip_error", "1e400"), 3, "frame: number out of range"),
        (_field(1, "positions", "[[0,0,0],[0,0,0.1],[0,0,0.2],[0,0,-1e400]]"), 2, "frame: number out of range"),
        (_field(0, "length", "1e400"), 1, "header: number out of range"),
        (_field(0, "version", "1.0"), 1, "recording version 1.0 (this build reads version 1)"),
        (_field(0, "version", "true"), 1, "recording version true (this build reads version 1)"),
        # The Python reader dropped every frame's target for this one.
        (_mixed_target, 4, "frame: target: this frame has no target but the first frame (line 2) has one"),
        (_field(1, "tip_error", "null"), 2, "frame: target is set but tip_error is null"),
        # ... and raised KeyError, TypeError, RecursionError, UnicodeDecodeError without file:line.
        (_drop(2, "radii"), 3, "frame: missing field `radii`"),
        (_drop(0, "n_elements"), 1, "header: missing field `n_elements`"),
        (_field(2, "radii", "5"), 3, "frame: radii: invalid type: integer `5`, expected a sequence"),
        (_field(0, "actuators", "3"), 1, "header: actuators: invalid type"),
        (_deep, 2, "frame: recursion limit exceeded"),
        (lambda t: b"\n".join(l.replace(b"0.0", b"0.\xff", 1) if i == 3 else l for i, l in enumerate(t.encode().split(b"\n"))), 4, "not UTF-8 text"),
        (_field(2, "step", "18446744073709551615"), 3, "frame: step = 18446744073709551615: allowed 0..=9223372036854775807"),
    ],
)
def test_what_the_rust_reader_refuses_is_a_value_error_with_file_and_line(tmp_path, edit, line, needle):
    p = tmp_path / "bad.jsonl"
    text = small_text()
    softrod.load_recording(_write(p, text))
    with pytest.raises(ValueError) as e:
        softrod.load_recording(_write(p, edit(text)))
    assert str(e.value).startswith(f"{p}:{line}: ") and needle in str(e.value), str(e.value)


def _write(p, data):
    if isinstance(data, str):
        data = data.encode("utf-8", "surrogatepass")
    p.write_bytes(data)
    return p


def test_committed_recordings_read(repo):
    """The recordings in report/ (eval --record) pass the stricter reader."""
    for p in sorted((repo / "report").glob("*/episode.rec.jsonl")):
        r = softrod.load_recording(p)
        assert len(r) > 1 and r.target is not None and np.isfinite(r.positions).all(), p


# Values that a number in a recording is replaced with (odd, huge, non-finite, other types).
ODD = ["1e400", "-1e400", "1e-400", "NaN", "nan", "Infinity", "-Infinity", "inf", "1e308", "-1e308", "-0", "0", "-1",
       "1.0", "4294967296", "18446744073709551615", "18446744073709551616", "9223372036854775808", "1" + "0" * 400,
       "0." + "0" * 400 + "1", "true", "null", '"1"', "[]", "{}", "[1e400]", "0x10", "1_000", "+1", ".5", "5.", "1e",
       "--1", "1e-7", "12345678901234567890e-10", "[[[[[[[[[[1]]]]]]]]]]", '"\\ud800"', "\ufeff1"]
TOKENS = [",", "[", "]", "{", "}", ":", '"', "null", "\n", "\r\n", "\r", "\ufeff", "\x00", "é", "\\u0000", "\\", " ", "\t",
          '"target":null', '"obstacles":[{}]', "}{", "\n\n\n"]
NUMBER = re.compile(rb"-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")


def mutate(data: bytes, rng: random.Random) -> bytes:
    for _ in range(rng.choice([1, 1, 1, 2, 3, 5])):
        kind = rng.randrange(9)
        if kind == 0 and data:  # a byte replaced (often not UTF-8)
            i = rng.randrange(len(data))
            data = data[:i] + bytes([rng.randrange(256)]) + data[i + 1:]
        elif kind == 1 and data:  # a bit flipped
            i = rng.randrange(len(data))
            data = data[:i] + bytes([data[i] ^ (1 << rng.randrange(8))]) + data[i + 1:]
        elif kind == 2:  # cut short
            data = data[: rng.randrange(len(data) + 1)]
        elif kind in (3, 4):  # a line duplicated, dropped or two swapped
            lines = data.split(b"\n")
            i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
            if kind == 3:
                lines.insert(j, lines[i])
            elif rng.random() < 0.5:
                del lines[i]
            else:
                lines[i], lines[j] = lines[j], lines[i]
            data = b"\n".join(lines)
        elif kind in (5, 6):  # a number replaced
            spans = [m.span() for m in NUMBER.finditer(data)]
            if spans:
                a, b = rng.choice(spans)
                data = data[:a] + rng.choice(ODD).encode("utf-8", "surrogatepass") + data[b:]
        elif kind == 7:  # a token inserted
            i = rng.randrange(len(data) + 1)
            data = data[:i] + rng.choice(TOKENS).encode() + data[i:]
        else:  # a key renamed or dropped
            keys = [m.span() for m in re.finditer(rb'"[a-z_]+":', data)]
            if keys:
                a, b = rng.choice(keys)
                data = data[:a] + rng.choice([b"", b'"x":', b'"step":', b'"target":', b'"radii":', b'"version":']) + data[b:]
    return data


def test_mutated_recordings_read_or_raise_value_error(tmp_path):
    """~500 mutated recordings (bytes replaced, bits flipped, cut short, lines duplicated,
    dropped or swapped, numbers replaced by huge / non-finite / other-typed values, tokens
    inserted, keys renamed): load_recording returns a consistent Recording or raises ValueError
    naming the file and line, nothing else (the Python reader raised KeyError, TypeError,
    RecursionError, UnicodeDecodeError, or returned NaN)."""
    p = tmp_path / "m.jsonl"
    bases = [small_text().encode(), small_text(target=False, obstacles=True).encode(), small_text(frames=small_frames(n=2, frames=2)).encode()]
    bases[2] = bases[2].replace(b'"n_elements":3', b'"n_elements":2')
    for b in bases:
        _write(p, b)
        softrod.load_recording(p)
    outcomes = {"ok": 0, "ValueError": 0}
    for seed in range(500):
        rng = random.Random(seed)
        data = mutate(rng.choice(bases), rng)
        _write(p, data)
        try:
            r = softrod.load_recording(p)
        except ValueError as e:
            assert re.match(re.escape(str(p)) + r":\d+: ", str(e)), (seed, str(e))
            outcomes["ValueError"] += 1
            continue
        except BaseException as e:  # noqa: BLE001 - any other exception (or a Rust panic) is the failure
            pytest.fail(f"seed {seed}: {type(e).__name__}: {e}\n{data[:2000]!r}")
        n, k, f = r.header["n_elements"], len(r.header["actuators"]), len(r)
        assert r.positions.shape == (f, n + 1, 3) and r.directors.shape == (f, n, 3, 3), seed
        assert r.radii.shape == (f, n) and r.forces.shape == (f, k) and r.step.shape == (f,), seed
        assert (r.target is None) == (r.tip_error is None), seed
        for a in (r.time, r.positions, r.directors, r.radii, r.forces) + ((r.target, r.tip_error) if r.target is not None else ()):
            assert np.isfinite(a).all(), seed
        assert np.all(np.diff(r.time) >= 0), seed
        outcomes["ok"] += 1
    assert outcomes["ok"] > 20 and outcomes["ValueError"] > 200, outcomes


MEMORY = textwrap.dedent(
    """
    import resource, sys
    import softrod

    def peak():
        # The process's own high-water mark (VmHWM; ru_maxrss would carry the parent's from
        # before exec on Linux).
        try:
            with open("/proc/self/status") as f:
                return next(int(l.split()[1]) for l in f if l.startswith("VmHWM:")) * 1024
        except OSError:
            return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024

    base = peak()
    r = softrod.load_recording(sys.argv[1])
    print(base, peak(), len(r), r.positions.nbytes + r.directors.nbytes + r.radii.nbytes)
    """
)


def test_a_50_mb_recording_loads_in_about_twice_its_size(tmp_path):
    """The Python reader held every frame's json objects (~12x the file); the Rust reader holds
    the text and the parsed frames, then the arrays. The peak beyond the interpreter with softrod
    imported is measured in a fresh process."""
    rng = random.Random(1)
    p = tmp_path / "big.jsonl"
    header = dict(HEADER, n_elements=30)
    with open(p, "w") as out:
        out.write(json.dumps(header, separators=(",", ":")) + "\n")
        # Frames of the thesis rod (30 elements, numbers with 17 significant digits as written by
        # the CLI): ~7 KB each.
        frame = small_frames(n=30, frames=1, rng=rng)[0]
        frame["directors"] = [[rng.uniform(-1, 1) for _ in range(9)] for _ in range(30)]
        body = json.dumps({k: v for k, v in frame.items() if k not in ("step", "time")}, separators=(",", ":"))
        i = 0
        while out.tell() < 50_000_000:
            out.write(f'{{"step":{10 * i},"time":{1.5e-4 * i!r},' + body[1:] + "\n")
            i += 1
    size = p.stat().st_size
    r = subprocess.run([sys.executable, "-c", MEMORY, str(p)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    base, peak, frames, arrays = map(int, r.stdout.split())
    assert frames == i
    extra = peak - base
    print(f"file {size / 1e6:.1f} MB, {frames} frames: peak RSS {peak / 1e6:.1f} MB, {extra / 1e6:.1f} MB over the interpreter ({extra / size:.2f}x the file), arrays {arrays / 1e6:.1f} MB")
    assert extra < 2.5 * size, (extra, size)
