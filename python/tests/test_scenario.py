"""`load_scenario`, the `Scenario` mapping and `Scenario.with_` edits (the campaign paths)."""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest

import detumble
from conftest import MODELS, PLANAR, SCENARIOS, cli_run, read_csv, read_summary, without_timing


def test_mapping_view() -> None:
    sc = detumble.load_scenario(PLANAR)
    assert isinstance(sc, detumble.Scenario)
    assert set(sc) == {"name", "chaser", "target", "contact", "sim", "controller"}
    assert len(sc) == 6
    assert sc["name"] == "planar_detumble"
    assert sc["sim"]["dt_s"] == 1.0e-3
    assert sc["target"]["initial"]["omega_deg_s"] == [0.0, 0.0, 5.0]
    assert sc["target.initial.omega_deg_s[2]"] == 5.0
    assert sc["controller.push.f_max_n"] == 2.0
    assert sc.get("nothing") is None and "sim" in sc and "sim.dt_s" not in list(sc)
    with pytest.raises(KeyError):
        sc["sim.nothing"]
    with pytest.raises(KeyError):
        sc["target.initial.omega_deg_s[7]"]
    # Values are copies: the scenario cannot be changed through them.
    sc["sim"]["dt_s"] = 1.0
    assert sc["sim"]["dt_s"] == 1.0e-3
    assert sc.to_dict()["chaser"]["tip"] == "tip"


def test_resolved_attributes() -> None:
    sc = detumble.load_scenario(str(PLANAR))
    assert sc.name == "planar_detumble"
    assert sc.path == PLANAR
    assert sc.controller == "hybrid"
    assert sc.dt_s == 1e-3 and sc.duration_s == 12.0 and sc.control_period_s == 1e-3
    assert sc.steps == 12000 and sc.log_every == 1
    assert sc.n_joints == 3 and sc.joint_names == ["joint1", "joint2", "joint3"]
    assert sc.edits == [] and sc.warnings == []


def test_with_returns_an_edited_copy() -> None:
    sc = detumble.load_scenario(PLANAR)
    ed = sc.with_({"target.initial.omega_deg_s[2]": 3.0, "sim.duration_s": 4})
    assert ed["target.initial.omega_deg_s"] == [0.0, 0.0, 3.0]
    assert ed.duration_s == 4.0 and ed.steps == 4000
    assert sc["target.initial.omega_deg_s[2]"] == 5.0 and sc.duration_s == 12.0
    assert ed.edits == [("target.initial.omega_deg_s[2]", 3.0), ("sim.duration_s", 4)]
    # Edits add up; an alternative form replaces the other (omega_rad_s drops omega_deg_s).
    ed2 = ed.with_({"target.initial.omega_rad_s": np.array([0.0, 0.0, 0.05])})
    assert "omega_deg_s" not in ed2["target"]["initial"]
    assert ed2["target.initial.omega_rad_s"] == [0.0, 0.0, 0.05]
    assert ed2.duration_s == 4.0


def test_edited_run_equals_cli_on_the_edited_file(cli: pathlib.Path, tmp_path: pathlib.Path) -> None:
    """`with_` edits mean what the same values written into the file mean."""
    text = PLANAR.read_text()
    for old, new in [
        ("omega_deg_s = [0.0, 0.0, 5.0]", "omega_deg_s = [0.0, 0.0, 3.0]"),
        ("duration_s = 12.0", "duration_s = 5.0"),
        ("f_max_n = 2.0", "f_max_n = 1.5"),
        ('"../models/', f'"{MODELS}/'),
    ]:
        assert old in text
        text = text.replace(old, new)
    edited = tmp_path / "planar_detumble.toml"
    edited.write_text(text)
    out = cli_run(cli, edited, tmp_path / "cli")
    sc = detumble.load_scenario(PLANAR).with_(
        {"target.initial.omega_deg_s[2]": 3.0, "sim.duration_s": 5.0, "controller.push.f_max_n": 1.5}
    )
    r = detumble.run(sc)
    want = without_timing(read_summary(out / "summary.json"))
    assert without_timing(r.summary) == want
    np.testing.assert_array_equal(r.timeseries["omega_t_w_z_rad_s"], read_csv(out / "timeseries.csv")["omega_t_w_z_rad_s"])


@pytest.mark.parametrize(
    "edits,key",
    [
        ({"target.initial.omega_deg_s[5]": 1.0}, "target.initial.omega_deg_s[5]"),
        ({"sim.dt_s": float("nan")}, "sim.dt_s"),
        ({"contact.stiffness_n_m": float("inf")}, "contact.stiffness_n_m"),
        ({"sim.dt_s": -1.0}, "sim.dt_s"),
        ({"sim.bogus_key": 1.0}, "sim.bogus_key"),
        ({"target.initial.omega_deg_s": [0.0, float("nan"), 1.0]}, "target.initial.omega_deg_s"),
        ({"sim..dt_s": 1.0}, "sim..dt_s"),
        ({"sim.dt_s": None}, "sim.dt_s"),
        ({"chaser.initial.qd_rad_s[0]": 1.0}, "chaser.initial.qd_rad_s[0]"),
    ],
)
def test_bad_edits_name_the_key(edits: dict, key: str) -> None:
    sc = detumble.load_scenario(PLANAR)
    with pytest.raises(ValueError) as e:
        sc.with_(edits)
    assert key in str(e.value), str(e.value)


def test_load_errors(tmp_path: pathlib.Path) -> None:
    with pytest.raises(FileNotFoundError):
        detumble.load_scenario(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text(PLANAR.read_text().replace("dt_s = 1.0e-3", "dt_s = 1.0e-3\nspeed = 3"))
    with pytest.raises(ValueError, match="speed"):
        detumble.load_scenario(bad)


def test_inline_scenario_loads() -> None:
    sc = detumble.load_scenario(SCENARIOS / "passive_impact_inline.toml")
    assert sc.n_joints == 3 and math.isfinite(sc.duration_s)


def test_pickles_as_its_file_and_edits() -> None:
    import pickle

    sc = detumble.load_scenario(PLANAR).with_([("sim.duration_s", 3.0), ("target.initial.omega_rad_s", [0.0, 0.0, 0.07])])
    back = pickle.loads(pickle.dumps(sc))
    assert back.to_dict() == sc.to_dict() and back.edits == sc.edits
    assert back.duration_s == 3.0 and back.path == PLANAR
    assert detumble.run(back).summary["spin_ratio"] == detumble.run(sc).summary["spin_ratio"]


def test_list_edits_apply_in_order() -> None:
    sc = detumble.load_scenario(PLANAR)
    ed = sc.with_([("target.initial.omega_rad_s", [0.0, 0.0, 0.05]), ("target.initial.omega_deg_s", [0.0, 0.0, 4.0])])
    assert "omega_rad_s" not in ed["target"]["initial"]
    assert ed["target.initial.omega_deg_s[2]"] == 4.0
    with pytest.raises(TypeError):
        sc.with_(3)  # type: ignore[arg-type]


#: The scenario keys added with the 3D scenario and the campaigns, as `with_` edits of the
#: planar scenario and as the same values written into its file.
NEW_KEYS = {
    "target.initial.rpy_deg": ([0.0, 0.0, 2.0], "yaw_deg = 0.0\nomega_deg_s", "rpy_deg = [0.0, 0.0, 2.0]\nomega_deg_s"),
    "target.initial.omega_body_deg_s": ([0.0, 0.0, 4.0], "omega_deg_s = [0.0, 0.0, 5.0]", "omega_body_deg_s = [0.0, 0.0, 4.0]"),
}


def test_new_scenario_keys_through_with_equal_the_cli(cli: pathlib.Path, tmp_path: pathlib.Path) -> None:
    """rpy_deg, omega_body_deg_s (replacing their alternatives), [chaser.base_control] and
    [uncertainty] set by `with_` mean what the same keys written into the file mean."""
    text = PLANAR.read_text().replace('"../models/', f'"{MODELS}/').replace("duration_s = 12.0", "duration_s = 3.0")
    edits: dict = {"sim.duration_s": 3.0}
    for key, (value, old, new) in NEW_KEYS.items():
        assert old in text, key
        text = text.replace(old, new, 1) if key.endswith("omega_body_deg_s") else text.replace(
            "[target.initial]\nr_w_m = [2.7, 0.0, 0.0]\n" + old, "[target.initial]\nr_w_m = [2.7, 0.0, 0.0]\n" + new
        )
        edits[key] = value
    text += (
        "\n[chaser.base_control]\nthrusters = { max_force_n = 20.0, max_torque_nm = 5.0 }\nomega_n_rad_s = 0.5\n"
        "\n[uncertainty]\ntarget_inertia_error = 0.1\ndelay_s = 0.002\nforce_noise_n = 0.02\n"
        "state_noise = { position_m = 1e-4, rate_rad_s = 1e-4 }\njoint_noise = { angle_rad = 1e-5 }\nseed = 5\n"
    )
    edits.update(
        {
            "chaser.base_control.thrusters": {"max_force_n": 20.0, "max_torque_nm": 5.0},
            "chaser.base_control.omega_n_rad_s": 0.5,
            "uncertainty.target_inertia_error": 0.1,
            "uncertainty.delay_s": 0.002,
            "uncertainty.force_noise_n": 0.02,
            "uncertainty.state_noise.position_m": 1e-4,
            "uncertainty.state_noise.rate_rad_s": 1e-4,
            "uncertainty.joint_noise.angle_rad": 1e-5,
            "uncertainty.seed": 5,
        }
    )
    edited = tmp_path / "planar_detumble.toml"
    edited.write_text(text)
    out = cli_run(cli, edited, tmp_path / "cli")
    sc = detumble.load_scenario(PLANAR).with_(edits)
    assert "yaw_deg" not in sc["target"]["initial"] and "omega_deg_s" not in sc["target"]["initial"]
    assert sc["uncertainty.state_noise.position_m"] == 1e-4
    r = detumble.run(sc)
    assert without_timing(r.summary) == without_timing(read_summary(out / "summary.json"))
    want = read_csv(out / "timeseries.csv")
    assert list(r.timeseries) == list(want)
    for k, v in want.items():
        np.testing.assert_array_equal(r.timeseries[k], v, err_msg=k)
    # The keys are checked like the others.
    with pytest.raises(ValueError, match="uncertainty.delay_s"):
        sc.with_({"uncertainty.delay_s": 0.0015})
    with pytest.raises(ValueError, match="chaser.base_control.bogus"):
        sc.with_({"chaser.base_control.bogus": 1.0})
