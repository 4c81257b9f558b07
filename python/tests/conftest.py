"""Shared fixtures: the repository's data and the `pgdsl` command of the same build."""

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "data"


def pgdsl_bin() -> Path:
    """The CLI the bindings are compared with: `PGDSL_BIN`, else the release build's."""
    return Path(os.environ.get("PGDSL_BIN", ROOT / "target" / "release" / "pgdsl"))


@pytest.fixture(scope="session")
def cli():
    exe = pgdsl_bin()
    if not exe.exists():
        pytest.fail(f"{exe} is missing: build it with `cargo build --release` (or set PGDSL_BIN)")

    def run(*args: str, cwd: Path = ROOT) -> str:
        done = subprocess.run([str(exe), *args], cwd=cwd, capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        return done.stdout

    return run


@pytest.fixture(autouse=True)
def at_root(monkeypatch):
    """Every test runs from the repository root, as the CLI runs in the README."""
    monkeypatch.chdir(ROOT)
