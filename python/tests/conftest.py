"""Shared pieces of the Python tests: the repository root, the apps to compare with, CSV reading."""
import csv
import os
import pathlib
import subprocess

import numpy as np
import pytest

ROOT = pathlib.Path(os.environ.get("FLEXLINK_ROOT", pathlib.Path(__file__).resolve().parents[2]))
SCENARIOS = ROOT / "data" / "scenarios"
RECORDINGS = ROOT / "data" / "recordings"


def app(name: str) -> str:
    """The app ctest passes in the environment (FLEXSIM=…), else the default build's."""
    path = os.path.abspath(os.environ.get(name.upper(), str(ROOT / "build" / "apps" / name)))
    assert os.path.exists(path), f"{name} not built at {path}"
    return path


def read_csv(path) -> dict:
    """A CSV flexsim wrote: column name → numpy array (shortest round-trip numbers: exact doubles)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    names = rows[0]
    data = np.array([[float(x) for x in r] for r in rows[1:]])
    return {n: data[:, k] for k, n in enumerate(names)}


def run_app(name: str, *args, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([app(name), *map(str, args)], cwd=cwd, capture_output=True, text=True)


def shipped_scenarios():
    return sorted(SCENARIOS.glob("*.yaml")) + sorted((SCENARIOS / "real").glob("*.yaml"))


@pytest.fixture
def root():
    return ROOT
