import os
import pathlib

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture
def repo():
    return REPO


@pytest.fixture
def softrod_bin():
    """The Rust CLI built by `cargo test --release` / `cargo build --release` (SOFTROD_BIN overrides)."""
    path = pathlib.Path(os.environ.get("SOFTROD_BIN", REPO / "target" / "release" / "softrod"))
    if not path.is_file():
        pytest.skip(f"no softrod binary at {path}: run `cargo build --release` first")
    return path
