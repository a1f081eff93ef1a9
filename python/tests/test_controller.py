"""Python controllers: what they read, what they may return, errors, Ctrl-C."""

from __future__ import annotations

import _thread
import pathlib
import threading
import traceback
from typing import List

import numpy as np
import pytest

import detumble
from conftest import (
    PLANAR,
    REPO,
    SCENARIOS,
    assert_columns_identical,
    cli_run,
    read_csv,
    read_summary,
)

PASSIVE = SCENARIOS / "passive_impact.toml"


def zero(m: detumble.Measurement) -> np.ndarray:
    return np.zeros(len(m["q_rad"]))


@pytest.mark.parametrize("scenario", [PLANAR, PASSIVE])
def test_zero_torque_reproduces_controller_none(cli: pathlib.Path, tmp_path: pathlib.Path, scenario: pathlib.Path) -> None:
    """Bit for bit on every numeric column of both CSV files (the phase label differs)."""
    want = cli_run(cli, scenario, tmp_path / "none", "none")
    r = detumble.run(scenario, controller=zero)
    assert r.summary["controller"] == "python"
    assert set(r.timeseries["phase"]) == {"PYTHON"}
    assert_columns_identical(r.timeseries, read_csv(want / "timeseries.csv"), skip=("phase",))
    assert_columns_identical(r.diagnostics, read_csv(want / "diagnostics.csv"), skip=("phase",))
    s, w = r.summary, read_summary(want / "summary.json")
    for k in ["outcome", "t_end_s", "omega_final_t_w_rad_s", "spin_ratio", "peak_contact_force_n",
              "contact_impulse_n_s", "momentum_drift", "energy_balance_rel", "t_touchdown_s"]:
        assert s[k] == w[k], k


def test_python_pd_equals_joint_hold(cli: pathlib.Path, tmp_path: pathlib.Path) -> None:
    """tau = kp (q0 - q) - kd qd in numpy is the built-in joint_hold, bit for bit, and a dict
    command naming the built-in phase makes even the phase column equal."""
    sc = detumble.load_scenario(PASSIVE)
    kp, kd = 200.0, 60.0  # the [controller] defaults of kp_nm_rad, kd_nm_s_rad
    q0: List[np.ndarray] = []

    def hold(m: detumble.Measurement) -> detumble.Command:
        if not q0:
            q0.append(m["q_rad"].copy())
        return {"tau": kp * (q0[0] - m["q_rad"]) - kd * m["qd_rad_s"], "phase": "HOLD"}

    want = cli_run(cli, PASSIVE, tmp_path / "hold", "joint_hold")
    r = detumble.run(sc, controller=hold)
    assert_columns_identical(r.timeseries, read_csv(want / "timeseries.csv"))
    assert_columns_identical(r.diagnostics, read_csv(want / "diagnostics.csv"))


def test_python_pd_under_uncertainty_equals_joint_hold(cli: pathlib.Path, tmp_path: pathlib.Path) -> None:
    """With [uncertainty] (encoder noise, state noise, a 3-sample delay) the Python callable
    reads the same noisy measurement a Rust controller reads and its torques go through the
    same delay line: the PD equals the built-in joint_hold bit for bit, on the noisy run."""
    text = PASSIVE.read_text().replace('"../models/', f'"{REPO / "models"}/').replace("duration_s = 6.0", "duration_s = 2.0")
    text += (
        "\n[uncertainty]\ndelay_s = 0.003\nforce_noise_n = 0.05\n"
        "state_noise = { position_m = 1e-3, angle_rad = 1e-3, velocity_m_s = 1e-4, rate_rad_s = 1e-4 }\n"
        "joint_noise = { angle_rad = 1e-3, rate_rad_s = 1e-3 }\nseed = 11\n"
    )
    edited = tmp_path / "noisy.toml"
    edited.write_text(text)
    kp, kd = 200.0, 60.0
    # joint_hold holds the true initial angles (the first measured ones are noisy).
    first = detumble.run(detumble.load_scenario(edited).with_({"sim.duration_s": 0.01}), controller="none")
    q0 = np.array([first.timeseries[f"q_{k}_rad"][0] for k in (1, 2, 3)])
    seen: List[np.ndarray] = []

    def hold(m: detumble.Measurement) -> detumble.Command:
        seen.append(m["r_t_w_m"].copy())
        return {"tau": kp * (q0 - m["q_rad"]) - kd * m["qd_rad_s"], "phase": "HOLD"}

    want = cli_run(cli, edited, tmp_path / "hold", "joint_hold")
    r = detumble.run(edited, controller=hold)
    assert_columns_identical(r.timeseries, read_csv(want / "timeseries.csv"))
    assert_columns_identical(r.diagnostics, read_csv(want / "diagnostics.csv"))
    # And the measurement was the noisy one (the logged plant state is exact).
    plant = np.stack([r.timeseries[f"r_t_w_{a}_m"] for a in "xyz"], axis=1)
    assert np.abs(np.array(seen) - plant[: len(seen)]).max() > 1e-4


def test_measurement_is_the_logged_state() -> None:
    """The dict holds the timeseries.csv quantities of the sample's row (log_every = 1, the
    control period = dt, exact sensing), with f_tip_w_n = -f_c_w_n."""
    seen: List[dict] = []

    def record(m: detumble.Measurement) -> np.ndarray:
        seen.append({k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in m.items()})
        return np.zeros(3)

    r = detumble.run(detumble.load_scenario(PASSIVE).with_({"sim.duration_s": 2.0}), controller=record)
    ts = r.timeseries
    assert len(seen) == 2000
    assert set(seen[0]) == {
        "t_s", "r_b_w_m", "quat_b_w", "v_b_w_m_s", "omega_b_w_rad_s", "q_rad", "qd_rad_s",
        "r_t_w_m", "quat_t_w", "v_t_w_m_s", "omega_t_w_rad_s", "f_c_w_n", "f_tip_w_n", "m_tip_w_nm",
    }
    xyz = ["x", "y", "z"]
    wxyz = ["w", "x", "y", "z"]
    columns = {
        "r_b_w_m": [f"r_b_w_{a}_m" for a in xyz],
        "quat_b_w": [f"quat_b_w_{a}" for a in wxyz],
        "v_b_w_m_s": [f"v_b_w_{a}_m_s" for a in xyz],
        "omega_b_w_rad_s": [f"omega_b_w_{a}_rad_s" for a in xyz],
        "q_rad": [f"q_{k}_rad" for k in (1, 2, 3)],
        "qd_rad_s": [f"qd_{k}_rad_s" for k in (1, 2, 3)],
        "r_t_w_m": [f"r_t_w_{a}_m" for a in xyz],
        "quat_t_w": [f"quat_t_w_{a}" for a in wxyz],
        "v_t_w_m_s": [f"v_t_w_{a}_m_s" for a in xyz],
        "omega_t_w_rad_s": [f"omega_t_w_{a}_rad_s" for a in xyz],
        "f_c_w_n": [f"f_c_w_{a}_n" for a in xyz],
    }
    touched = False
    for i, m in enumerate(seen):
        assert m["t_s"] == ts["t_s"][i]
        for key, cols in columns.items():
            row = np.array([ts[c][i] for c in cols])
            np.testing.assert_array_equal(m[key], row, err_msg=f"{key} at row {i}")
        np.testing.assert_array_equal(m["f_tip_w_n"], -m["f_c_w_n"])
        touched = touched or np.linalg.norm(m["f_c_w_n"]) > 0
    assert touched, "the target never touched the arm: the force check checked nothing"


def test_command_fields_reach_the_plant() -> None:
    """A base force of 1 N along x for T seconds gives the system momentum P_x = T."""
    sc = detumble.load_scenario(PASSIVE).with_({"sim.duration_s": 1.0})

    def push(m: detumble.Measurement) -> detumble.Command:
        return {"tau": [0.0, 0.0, 0.0], "base_force_w_n": np.array([1.0, 0.0, 0.0]), "phase": "PUSH_1"}

    r = detumble.run(sc, controller=push)
    p0 = r.timeseries["P_w_x_n_s"][0]
    assert abs(r.timeseries["P_w_x_n_s"][-1] - p0 - 1.0) < 1e-9
    assert set(r.timeseries["phase"][1:]) == {"PUSH_1"}
    spin = sc.with_({"sim.duration_s": 0.5})
    r2 = detumble.run(spin, controller=lambda m: {"tau": np.zeros(3), "wheel_torque_b_nm": [0.0, 0.0, 0.2]})
    # The wheel torque acts on the base (the wheels take the opposite one): the base turns +z.
    assert r2.timeseries["omega_b_w_z_rad_s"][-1] > 1e-4
    assert r2.timeseries["omega_b_w_x_rad_s"][-1] == 0.0


def test_a_controller_can_end_the_run() -> None:
    sc = detumble.load_scenario(PASSIVE).with_({"sim.duration_s": 1.0})

    def ends(m: detumble.Measurement) -> detumble.Command:
        if m["t_s"] >= 0.25:
            return {"tau": np.zeros(3), "end": "aborted", "reason": "enough", "phase": "ABORT"}
        return {"tau": np.zeros(3)}

    r = detumble.run(sc, controller=ends)
    assert r.outcome == "aborted" and r.summary["abort_reason"] == "enough"
    assert r.summary["t_end_s"] == pytest.approx(1.0)  # it goes on to the end, as built-ins do
    r = detumble.run(sc, controller=lambda m: {"tau": np.zeros(3), "end": "finished"})
    assert r.outcome == "finished" and r.summary["t_finished_s"] == 0.0


class Boom(RuntimeError):
    pass


def exploding(m: detumble.Measurement) -> np.ndarray:
    if m["t_s"] >= 0.5:
        raise Boom(f"at t = {m['t_s']}")
    return np.zeros(3)


def test_an_exception_surfaces_with_its_traceback_and_keeps_the_outputs(tmp_path: pathlib.Path) -> None:
    out = tmp_path / "run"
    with pytest.raises(Boom, match="at t = 0.5") as e:
        detumble.run(PASSIVE, controller=exploding, out=out)
    frames = [f.name for f in traceback.extract_tb(e.value.__traceback__)]
    assert "exploding" in frames, frames
    partial = e.value.detumble_result  # type: ignore[attr-defined]
    assert partial.outcome == "interrupted"
    assert 0.5 <= partial.timeseries["t_s"][-1] <= 0.51
    summary = read_summary(out / "summary.json")
    assert summary["outcome"] == "interrupted"
    ts = read_csv(out / "timeseries.csv")
    np.testing.assert_array_equal(ts["t_s"], partial.timeseries["t_s"])
    assert (out / ".detumble-run.json").is_file()


@pytest.mark.parametrize(
    "returned,key",
    [
        (np.zeros(2), "tau"),
        ([0.0, 0.0, 0.0, 0.0], "tau"),
        (np.array([0.0, np.nan, 0.0]), "tau"),
        ([0.0, float("inf"), 0.0], "tau"),
        ("abc", "tau"),
        ({"tau": np.zeros(3), "base_force": [1.0, 0.0, 0.0]}, "base_force"),
        ({"tau": np.zeros(3), "base_force_w_n": [1.0, 0.0]}, "base_force_w_n"),
        ({"tau": np.zeros(3), "base_torque_w_nm": [0.0, np.nan, 0.0]}, "base_torque_w_nm"),
        ({"tau": np.zeros(3), "phase": "A,B"}, "phase"),
        ({"tau": np.zeros(3), "phase": 3}, "phase"),
        ({"tau": np.zeros(3), "end": "done"}, "end"),
        ({"phase": "X"}, "tau"),
        (None, "tau"),
    ],
)
def test_a_bad_command_is_a_value_error_naming_the_key(returned: object, key: str) -> None:
    with pytest.raises(ValueError, match=f"'{key}'") as e:
        detumble.run(PASSIVE, controller=lambda m: returned)
    assert e.value.detumble_result.outcome == "interrupted"  # type: ignore[attr-defined]


def test_ctrl_c_interrupts_a_builtin_run(tmp_path: pathlib.Path) -> None:
    sc = detumble.load_scenario(PLANAR).with_({"sim.duration_s": 3000.0, "sim.log_every": 1000})
    timer = threading.Timer(0.5, _thread.interrupt_main)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt) as e:
            detumble.run(sc, controller="none", out=tmp_path / "run")
    finally:
        timer.cancel()
    partial = e.value.detumble_result  # type: ignore[attr-defined]
    assert partial.outcome == "interrupted"
    assert 0 < partial.summary["t_end_s"] < 3000.0
    assert read_summary(tmp_path / "run" / "summary.json")["outcome"] == "interrupted"


def test_ctrl_c_interrupts_a_python_controller() -> None:
    sc = detumble.load_scenario(PASSIVE).with_({"sim.duration_s": 3000.0, "sim.log_every": 1000})
    timer = threading.Timer(0.5, _thread.interrupt_main)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt) as e:
            detumble.run(sc, controller=zero)
    finally:
        timer.cancel()
    assert e.value.detumble_result.outcome == "interrupted"  # type: ignore[attr-defined]


def test_called_at_the_control_rate() -> None:
    sc = detumble.load_scenario(PASSIVE).with_({"sim.duration_s": 2.0, "sim.control_period_s": 0.005})
    times: List[float] = []

    def count(m: detumble.Measurement) -> np.ndarray:
        times.append(m["t_s"])
        return np.zeros(3)

    detumble.run(sc, controller=count)
    assert len(times) == 400
    np.testing.assert_allclose(np.diff(times), 0.005, rtol=1e-9)
