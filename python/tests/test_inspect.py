"""`Model.from_urdf` and `Model.inspect` against `detumble inspect` on every shipped model."""

from __future__ import annotations

import json
import math
import pathlib
from typing import Any, Dict, Optional

import numpy as np
import pytest

import detumble
from conftest import MODELS, REPO, run_cli

#: (URDF, tip, joint count): every model in models/, with and without a tip.
CASES = [
    ("planar_chaser.urdf", "tip", 3),
    ("planar_chaser.urdf", None, 3),
    ("arm7_3d.urdf", "tip", 7),
    ("chaser7.urdf", "tip", 7),
    ("mixed4.urdf", "tip", 4),
    ("target_box.urdf", "target", 0),
]


def general_state(n: int) -> Dict[str, Any]:
    """A state with every field set, a rotated base and moving joints (no field left zero)."""
    half = 0.35
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    quat = [math.cos(half)] + list(math.sin(half) * axis)
    return {
        "R0": [0.1, -0.2, 0.05],
        "quat_wxyz": quat,
        "q": [0.3 + 0.2 * i for i in range(n)],
        "v0": [0.01, -0.02, 0.005],
        "w0": [0.02, -0.01, 0.03],
        "qd": [0.1 - 0.05 * i for i in range(n)],
        "tau": [1.0 - 0.3 * i for i in range(n)],
        "F_h": [1.0, 0.5, -0.2, 0.05, -0.1, 0.1],
        "F0": [0.3, -0.1, 0.2],
        "N0": [0.01, 0.02, -0.03],
    }


def cli_inspect(cli: pathlib.Path, tmp: pathlib.Path, urdf: str, tip: Optional[str], state: dict) -> dict:
    path = tmp / "state.json"
    path.write_text(json.dumps(state))
    args = ["inspect", "--model", str(MODELS / urdf), "--state", str(path)]
    if tip is not None:
        args += ["--tip", tip]
    return json.loads(run_cli(cli, *args).stdout)


def assert_report_equal(got: dict, want: dict, where: str = "") -> None:
    """Same keys in the same order; numbers to 1e-12; matrices 2-D and vectors 1-D float64."""
    assert list(got) == list(want), where
    for k, w in want.items():
        g = got[k]
        at = f"{where}{k}"
        if isinstance(w, dict):
            assert isinstance(g, dict), at
            assert_report_equal(g, w, at + ".")
        elif isinstance(w, list):
            assert isinstance(g, np.ndarray) and g.dtype == np.float64, at
            w_arr = np.array(w, dtype=np.float64)
            if w and isinstance(w[0], list):
                assert g.ndim == 2, at
            else:
                assert g.ndim == 1, at
            if w_arr.size:
                assert g.shape == w_arr.shape, at
                np.testing.assert_allclose(g, w_arr, rtol=1e-12, atol=1e-12, err_msg=at)
            else:
                assert g.size == 0, at
        elif isinstance(w, str):
            assert g == w, at
        elif isinstance(w, int) and not isinstance(w, bool) and k == "n_joints":
            assert g == w and isinstance(g, int), at
        else:
            assert isinstance(g, float), at
            assert abs(g - w) <= 1e-12 * max(1.0, abs(w)), at


@pytest.mark.parametrize("urdf,tip,n", CASES)
def test_inspect_equals_cli(cli: pathlib.Path, tmp_path: pathlib.Path, urdf: str, tip: Optional[str], n: int) -> None:
    model = detumble.Model.from_urdf(MODELS / urdf, tip=tip)
    assert model.n_joints == n
    state = general_state(n)
    assert_report_equal(model.inspect(state), cli_inspect(cli, tmp_path, urdf, tip, state))


@pytest.mark.parametrize("urdf,tip,n", CASES)
def test_inspect_minimal_state_equals_cli(cli: pathlib.Path, tmp_path: pathlib.Path, urdf: str, tip: Optional[str], n: int) -> None:
    """Only the required fields, identity attitude, numpy arrays as values."""
    state = {
        "R0": np.zeros(3),
        "quat_wxyz": np.array([1.0, 0.0, 0.0, 0.0]),
        "q": np.linspace(-0.4, 0.6, n),
        "v0": np.zeros(3),
        "w0": np.array([0.0, 0.0, 0.1]),
        "qd": np.linspace(0.2, -0.1, n),
    }
    model = detumble.Model.from_urdf(str(MODELS / urdf), tip)
    as_json = {k: v.tolist() for k, v in state.items()}
    assert_report_equal(model.inspect(state), cli_inspect(cli, tmp_path, urdf, tip, as_json))


def test_inspect_shipped_state_file(cli: pathlib.Path, tmp_path: pathlib.Path) -> None:
    state = json.loads((REPO / "examples" / "planar_state.json").read_text())
    model = detumble.Model.from_urdf(MODELS / "planar_chaser.urdf", tip="tip")
    assert_report_equal(model.inspect(state), cli_inspect(cli, tmp_path, "planar_chaser.urdf", "tip", state))


def test_model_properties() -> None:
    m = detumble.Model.from_urdf(MODELS / "mixed4.urdf", tip="tip")
    assert m.n_joints == 4
    assert m.joint_names == ["joint1", "joint2", "joint3", "joint4"]
    assert m.joint_kinds == ["revolute", "prismatic", "revolute", "prismatic"]
    assert m.tip == "tip"
    r = m.inspect(general_state(4))
    # H_b's translational block is the total mass times the identity.
    np.testing.assert_allclose(r["H_b"][:3, :3], m.mass * np.eye(3), rtol=1e-12, atol=1e-12)
    assert detumble.Model.from_urdf(MODELS / "planar_chaser.urdf").tip is None
    assert "J_star" not in detumble.Model.from_urdf(MODELS / "planar_chaser.urdf").inspect(general_state(3))


@pytest.mark.parametrize(
    "edit,key",
    [
        ({"q": [0.1, 0.2]}, "q"),
        ({"qd": [0.1, 0.2, 0.3, 0.4]}, "qd"),
        ({"tau": [1.0]}, "tau"),
        ({"qd": [0.0, float("nan"), 0.0]}, "qd"),
        ({"F_h": [0.0, 0.0, float("inf"), 0.0, 0.0, 0.0]}, "F_h"),
        ({"R0": [0.0, 0.0, 1e9]}, "R0"),
        ({"v0": np.array([0.0, np.nan, 0.0])}, "v0"),
        ({"quat_wxyz": [1.0, 0.1, 0.0, 0.0]}, "quat_wxyz"),
        ({"F0": [1.0, 2.0]}, "F0"),
        ({"N0": "zero"}, "N0"),
        ({"bogus": [1.0]}, "bogus"),
        ({"w0": None}, "w0"),
    ],
)
def test_inspect_bad_state_names_the_key(edit: dict, key: str) -> None:
    model = detumble.Model.from_urdf(MODELS / "planar_chaser.urdf", tip="tip")
    state = dict(general_state(3), **edit)
    if edit.get(key, 0) is None:
        del state[key]
    with pytest.raises(ValueError, match=key):
        model.inspect(state)


def test_from_urdf_errors(tmp_path: pathlib.Path) -> None:
    with pytest.raises(FileNotFoundError):
        detumble.Model.from_urdf(tmp_path / "missing.urdf")
    with pytest.raises(ValueError, match="nope"):
        detumble.Model.from_urdf(MODELS / "planar_chaser.urdf", tip="nope")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/>")
    with pytest.raises(ValueError, match="bad.urdf"):
        detumble.Model.from_urdf(bad)
