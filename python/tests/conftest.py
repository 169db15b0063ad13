"""Shared fixtures: the repository's tasks, the `comply` binary the CLI comparisons run, and a
block-tracking map built once per session."""

import os
import pathlib
import subprocess

import pytest

import comply

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def cli():
    """The CLI: $COMPLY_BIN, else target/release/comply of this checkout (`cargo build --release`)."""
    path = pathlib.Path(os.environ.get("COMPLY_BIN", ROOT / "target" / "release" / "comply"))
    assert path.is_file(), f"{path} is missing: build the CLI with `cargo build --release` (or set COMPLY_BIN)"

    def run(*args):
        done = subprocess.run([str(path), *map(str, args)], capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        return done.stdout

    return run


@pytest.fixture(scope="session")
def block_task():
    return comply.Task.load(ROOT / "tasks" / "block_tracking.toml")


@pytest.fixture(scope="session")
def block_map(block_task, tmp_path_factory):
    """(path, map): block_tracking built from 20 000 CPU samples, written and read back."""
    built = block_task.build(samples=20_000, backend="cpu")
    path = tmp_path_factory.mktemp("maps") / "block_tracking.cmap"
    built.write(path)
    return path, comply.Map.read(path)
