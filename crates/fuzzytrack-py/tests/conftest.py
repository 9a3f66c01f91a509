"""Shared fixtures: the repository root and the fuzzytrack command line (for the numbers the
Python package must reproduce exactly)."""

from __future__ import annotations

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]


def _target_dir() -> pathlib.Path:
    out = subprocess.run(
        ["cargo", "metadata", "--format-version", "1", "--no-deps"],
        cwd=ROOT, check=True, capture_output=True, text=True,
    ).stdout
    return pathlib.Path(json.loads(out)["target_directory"])


@pytest.fixture(scope="session")
def root() -> pathlib.Path:
    return ROOT


@pytest.fixture(scope="session")
def cli() -> pathlib.Path:
    """The fuzzytrack binary: $FUZZYTRACK_BIN, else the release build (built if missing)."""
    if "FUZZYTRACK_BIN" in os.environ:
        return pathlib.Path(os.environ["FUZZYTRACK_BIN"])
    exe = _target_dir() / "release" / "fuzzytrack"
    if not exe.exists():
        subprocess.run(["cargo", "build", "--release", "-q", "-p", "fuzzytrack-cli"], cwd=ROOT, check=True)
    return exe


def run_cli(cli: pathlib.Path, *args: str, check: bool = True) -> subprocess.CompletedProcess:
    return subprocess.run([str(cli), *args], cwd=ROOT, capture_output=True, text=True, check=check)
