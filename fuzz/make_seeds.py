#!/usr/bin/env python3
"""Seeds the fuzzers' working corpora (fuzz/corpus.work/<target>/, not committed) from the
repo's real inputs, so the fuzzers start deep instead of from empty files:

- scenario: scenarios/*.toml and tests/corpus/scenario/*.toml made self-contained (the
  fuzz target reads scenarios with NoFiles, so a scenario naming a URDF stops at the build):
  the planar chaser and the target box written inline with the numbers of their URDFs.
  The originals go in as well (they reach the NoFiles refusal).
- urdf: models/*.urdf and tests/corpus/urdf/*.urdf.
- state: examples/planar_state.json and a few hand-made variants (the 7-joint arm, loads).

Run from anywhere: python3 fuzz/make_seeds.py
"""
import json
import pathlib
import re
import shutil

FUZZ = pathlib.Path(__file__).resolve().parent
ROOT = FUZZ.parent
WORK = FUZZ / "corpus.work"

# models/planar_chaser.urdf written inline; its fixed link `tip` is link3's frame + 0.5 m x.
INLINE_CHASER = """
[chaser.base]
mass_kg = 200.0
inertia_kg_m2 = [[30.0, 0.0, 0.0], [0.0, 30.0, 0.0], [0.0, 0.0, 40.0]]

[[chaser.links]]
name = "link1"
joint = "revolute"
origin_xyz_m = [0.5, 0.0, 0.0]
axis = [0.0, 0.0, 1.0]
mass_kg = 10.0
com_m = [0.5, 0.0, 0.0]
inertia_kg_m2 = [[0.0125, 0.0, 0.0], [0.0, 0.840, 0.0], [0.0, 0.0, 0.840]]

[[chaser.links]]
name = "link2"
joint = "revolute"
origin_xyz_m = [1.0, 0.0, 0.0]
axis = [0.0, 0.0, 1.0]
mass_kg = 10.0
com_m = [0.5, 0.0, 0.0]
inertia_kg_m2 = [[0.0125, 0.0, 0.0], [0.0, 0.840, 0.0], [0.0, 0.0, 0.840]]

[[chaser.links]]
name = "link3"
joint = "revolute"
origin_xyz_m = [1.0, 0.0, 0.0]
axis = [0.0, 0.0, 1.0]
mass_kg = 5.0
com_m = [0.25, 0.0, 0.0]
inertia_kg_m2 = [[0.00625, 0.0, 0.0], [0.0, 0.107, 0.0], [0.0, 0.0, 0.107]]
"""

# models/target_box.urdf inline: 150 kg, box 1.0 x 0.8 x 0.6 m.
INLINE_TARGET = """mass_kg = 150.0
inertia_kg_m2 = [[12.5, 0.0, 0.0], [0.0, 17.0, 0.0], [0.0, 0.0, 20.5]]
box_half_extents_m = [0.5, 0.4, 0.3]"""


def self_contained(text: str) -> str:
    """The scenario with its chaser and target URDFs replaced by their inline equivalents."""
    chaser_urdf = re.compile(r'^urdf = "[^"]*planar_chaser\.urdf".*$', re.M)
    target_urdf = re.compile(r'^urdf = "[^"]*target_box\.urdf".*$', re.M)
    if chaser_urdf.search(text):
        text = chaser_urdf.sub("", text)
        text = re.sub(r'^tip = "tip"', 'tip = "link3"\ntip_offset_m = [0.5, 0.0, 0.0]', text,
                      flags=re.M)
        # Sub-tables of [chaser] may come after any other table; appending keeps every key
        # of [chaser] itself where it was.
        text = text.rstrip("\n") + "\n" + INLINE_CHASER
    text = target_urdf.sub(INLINE_TARGET, text)
    return text


# A polytope target (the unit cube as six faces plus two cut corners) and a spatial task.
POLYTOPE = '''name = "polytope"

[chaser]
tip = "link3"
tip_offset_m = [0.5, 0.0, 0.0]
tip_radius_m = 0.01
torque_limit_nm = 50.0

[chaser.initial]
q_rad = [1.1734, -1.8448, 0.6714]
qd_rad_s = [0.0, 0.0, 0.0]
quat_wxyz = [1.0, 0.0, 0.0, 0.0]
omega_rad_s = [0.0, 0.0, 0.0]

[target]
mass_kg = 150.0
inertia_kg_m2 = [[12.5, 0.0, 0.0], [0.0, 17.0, 0.0], [0.0, 0.0, 20.5]]
faces = [[1.0, 0.0, 0.0, 0.5], [-1.0, 0.0, 0.0, 0.5], [0.0, 1.0, 0.0, 0.4],
         [0.0, -1.0, 0.0, 0.4], [0.0, 0.0, 1.0, 0.3], [0.0, 0.0, -1.0, 0.3],
         [1.0, 1.0, 1.0, 1.0], [-1.0, -1.0, 1.0, 1.0]]

[target.initial]
r_w_m = [2.7, 0.0, 0.0]
quat_wxyz = [1.0, 0.0, 0.0, 0.0]
v_w_m_s = [0.0, 0.0, 0.0]
omega_rad_s = [0.0, 0.0, 0.0872]

[contact]
law = "hunt_crossley"
stiffness_n_m = 1.0e4
hunt_crossley_damping_s_m = 0.5
exponent = 1.5
friction_mu = 0.2
slip_velocity_m_s = 1.0e-3

[sim]
dt_s = 1.0e-3
duration_s = 2.0
control_period_s = 2.0e-3
log_every = 10

[sim.guards]
check_every = 100
momentum_rel = 1.0e-9
energy_rel = 1.0e-6
energy_warn_rel = 1.0e-8

[controller]
kind = "impedance"
kp_nm_rad = 100.0
kd_nm_s_rad = 10.0

[controller.task]
mode = "planar"
contact_point_t_m = [-0.5, 0.3, 0.0]
normal_t = [-1.0, 0.0, 0.0]
approach_axis_e = [1.0, 0.0, 0.0]

[controller.impedance]
mass_kg = 5.0
stiffness_n_m = 400.0
damping_n_s_m = 250.0
contact_stiffness_n_m = 1.0e4
contact_damping_n_s_m = 20.0
restitution_model = "clamped"
'''


def main() -> None:
    if WORK.exists():
        shutil.rmtree(WORK)
    for t in ("scenario", "urdf", "state"):
        (WORK / t).mkdir(parents=True)
    n = 0
    for src in sorted(list((ROOT / "scenarios").glob("*.toml"))
                      + list((ROOT / "tests/corpus/scenario").glob("*.toml"))):
        if src.name == "cases.toml":
            continue
        text = src.read_text()
        (WORK / "scenario" / f"orig_{src.stem}.toml").write_text(text)
        inline = self_contained(text)
        if inline != text:
            (WORK / "scenario" / f"inline_{src.stem}.toml").write_text(inline)
        n += 1
    (WORK / "scenario" / "polytope_hunt_crossley.toml").write_text(POLYTOPE + INLINE_CHASER)
    for src in sorted(list((ROOT / "models").glob("*.urdf"))
                      + list((ROOT / "tests/corpus/urdf").glob("*.urdf"))):
        shutil.copy(src, WORK / "urdf" / f"{src.parent.name}_{src.name}")
    planar = json.loads((ROOT / "examples/planar_state.json").read_text())
    (WORK / "state" / "planar_state.json").write_text(json.dumps(planar, indent=1))
    loaded = dict(planar, tau=[1.0, -2.0, 0.5], F_h=[1.0, 0.0, 0.0, 0.0, 0.0, 0.1],
                  F0=[0.0, 1.0, 0.0], N0=[0.0, 0.0, 1.0])
    (WORK / "state" / "planar_loads.json").write_text(json.dumps(loaded))
    arm7 = dict(R0=[0.1, 0.2, 0.3], quat_wxyz=[0.7071067811865476, 0.0, 0.0, 0.7071067811865476],
                q=[0.1] * 7, v0=[0.0, 0.0, 0.01], w0=[0.0, 0.01, 0.0], qd=[0.01] * 7)
    (WORK / "state" / "arm7.json").write_text(json.dumps(arm7))
    (WORK / "state" / "bad_quat.json").write_text(json.dumps(dict(planar, quat_wxyz=[2, 0, 0, 0])))
    print(f"{n} scenarios, {len(list((WORK / 'urdf').iterdir()))} URDFs, "
          f"{len(list((WORK / 'state').iterdir()))} states in {WORK}")


if __name__ == "__main__":
    main()
