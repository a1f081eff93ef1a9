"""Shared fixtures: the repository, the `detumble` CLI to compare against, CSV reading."""

from __future__ import annotations

import csv
import json
import os
import pathlib
import shutil
import subprocess
from typing import Dict, List, Optional

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
MODELS = REPO / "models"
SCENARIOS = REPO / "scenarios"
PLANAR = SCENARIOS / "planar_detumble.toml"


@pytest.fixture(scope="session")
def cli() -> pathlib.Path:
    """The `detumble` binary: $DETUMBLE_CLI if set, else `cargo build --release -p
    detumble-cli` (a no-op when it is up to date) and target/release/detumble."""
    given = os.environ.get("DETUMBLE_CLI")
    if given:
        path = pathlib.Path(given)
        assert path.is_file(), f"DETUMBLE_CLI={given} is not a file"
        return path
    cargo = shutil.which("cargo")
    assert cargo is not None, "cargo is needed to build the CLI the tests compare against"
    subprocess.run(
        [cargo, "build", "--release", "-q", "-p", "detumble-cli"], cwd=REPO, check=True
    )
    path = REPO / "target" / "release" / "detumble"
    assert path.is_file(), path
    return path


def run_cli(cli: pathlib.Path, *args: str) -> subprocess.CompletedProcess:
    """Runs the CLI; fails the test on a non-zero exit."""
    p = subprocess.run([str(cli), *args], capture_output=True, text=True, cwd=REPO)
    assert p.returncode == 0, f"detumble {' '.join(args)}: exit {p.returncode}: {p.stderr}"
    return p


def cli_run(
    cli: pathlib.Path, scenario: pathlib.Path, out: pathlib.Path, controller: Optional[str] = None
) -> pathlib.Path:
    """`detumble run SCENARIO --out OUT [--controller C] --quiet`; returns OUT."""
    args = ["run", str(scenario), "--out", str(out), "--quiet"]
    if controller is not None:
        args += ["--controller", controller]
    run_cli(cli, *args)
    return out


def read_csv(path: pathlib.Path) -> Dict[str, np.ndarray]:
    """A run's CSV as column -> array, parsed with Python's float (exact for the shortest
    round-trip numbers the files hold); empty fields are NaN, `phase` stays text."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    out: Dict[str, np.ndarray] = {}
    for j, name in enumerate(header):
        col: List[str] = [r[j] for r in body]
        if name == "phase":
            out[name] = np.array(col)
        else:
            out[name] = np.array([float(x) if x != "" else np.nan for x in col], dtype=np.float64)
    return out


def read_summary(path: pathlib.Path) -> dict:
    with open(path) as f:
        return json.load(f)


#: Summary fields that measure the machine, not the run.
TIMING = ("wall_time_s", "real_time_factor")


def without_timing(summary: dict) -> dict:
    return {k: v for k, v in summary.items() if k not in TIMING}


def assert_columns_identical(
    got: Dict[str, np.ndarray], want: Dict[str, np.ndarray], skip: tuple = ()
) -> None:
    """Same columns in the same order, every numeric column bit for bit (NaN where NaN)."""
    assert list(got) == list(want)
    for name in want:
        if name in skip:
            continue
        g, w = got[name], want[name]
        assert g.shape == w.shape, name
        if name == "phase":
            assert list(g) == list(w), name
            continue
        assert g.dtype == np.float64, name
        same = (g.view(np.uint64) == w.view(np.uint64)) | (np.isnan(g) & np.isnan(w))
        assert same.all(), f"{name}: first difference at row {int(np.argmin(same))}"
