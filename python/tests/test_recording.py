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
