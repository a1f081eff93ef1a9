"""Compare ``detumble.Model.inspect`` with Pinocchio on the planar chaser.

Run: ``python python/examples/pinocchio_compare.py`` (needs ``pip install pin``; without
Pinocchio it says so and exits 0). Exits 1 if any quantity differs by more than 1e-9
(relative to its size).

The conventions differ, so the script maps one onto the other:

- Detumble (SpaceDyn) uses u = [v0, w0, qd]: the base **CoM** velocity and the base angular
  velocity, both in the **inertial** frame. Pinocchio's free-flyer uses v = [v_o, w_l, qd]: the
  velocity of the base link's **origin** and the angular velocity, both in the **base**
  frame. With R the base attitude and c the base CoM in the base frame:
  ``w_l = R^T w0`` and ``v_o = R^T (v0 - w0 x R c)``, i.e. ``v = T u``, so the kinetic energy
  ``u^T H u / 2 = v^T M v / 2`` gives ``H = T^T M T``.
- Pinocchio's configuration holds the base origin ``R0 - R c`` and the quaternion (x, y, z,
  w); Detumble's the CoM ``R0`` and (w, x, y, z).
- Joint accelerations do not depend on the base parametrisation: ``qdd`` compares directly.
  The base angular acceleration is ``wd0 = R dw_l/dt``; the CoM acceleration
  ``vd0 = R (dv_o/dt + w_l x v_o + dw_l/dt x c + w_l x (w_l x c))``.
- Gravity is zero in orbit (Pinocchio's default is 9.81 m/s^2 down: set to zero).
"""

from __future__ import annotations

import math
import pathlib
import sys
from typing import Any, Dict

import numpy as np

import detumble

REPO = pathlib.Path(__file__).resolve().parents[2]
URDF = REPO / "models" / "planar_chaser.urdf"


def skew(a: np.ndarray) -> np.ndarray:
    """[a]x, so that skew(a) @ b = a x b."""
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def quat_to_matrix(wxyz: np.ndarray) -> np.ndarray:
    """Rotation matrix (body -> inertial) of a unit quaternion (w, x, y, z)."""
    w, x, y, z = wxyz
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def compare(state: Dict[str, np.ndarray]) -> Dict[str, float]:
    """Relative differences, quantity by quantity, between Detumble and Pinocchio."""
    import pinocchio as pin  # type: ignore[import-not-found,import-untyped,unused-ignore]

    d: Dict[str, Any] = detumble.Model.from_urdf(URDF, tip="tip").inspect(state)
    n = d["n_joints"]

    model = pin.buildModelFromUrdf(str(URDF), pin.JointModelFreeFlyer())
    model.gravity.linear[:] = 0.0
    data = model.createData()

    R = quat_to_matrix(np.asarray(state["quat_wxyz"]))
    c = np.array(model.inertias[1].lever)  # base CoM in the base frame (merged fixed links)
    w, x, y, z = state["quat_wxyz"]
    origin = np.asarray(state["R0"]) - R @ c
    q = np.concatenate([origin, [x, y, z, w], state["q"]])
    T = np.eye(6 + n)
    T[0:3, 0:3] = R.T
    T[0:3, 3:6] = R.T @ skew(R @ c)
    T[3:6, 3:6] = R.T
    u = np.concatenate([state["v0"], state["w0"], state["qd"]])
    v = T @ u

    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T  # crba fills the upper triangle
    H_pin = T.T @ M @ T
    H = np.block([[d["H_b"], d["H_bm"]], [d["H_bm"].T, d["H_m"]]])

    tau = np.concatenate([np.zeros(6), state["tau"]])
    ddq = pin.aba(model, data, q, v, tau)
    v_o, w_l = v[0:3], v[3:6]
    a_o, alpha = ddq[0:3], ddq[3:6]
    vd0 = R @ (a_o + np.cross(w_l, v_o) + np.cross(alpha, c) + np.cross(w_l, np.cross(w_l, c)))
    wd0 = R @ alpha

    pin.framesForwardKinematics(model, data, q)
    tip = data.oMf[model.getFrameId("tip")]
    hg = pin.computeCentroidalMomentum(model, data, q, v)
    com = pin.centerOfMass(model, data, q)
    energy = pin.computeKineticEnergy(model, data, q, v)

    def rel(a: np.ndarray, b: np.ndarray) -> float:
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))

    return {
        "H (generalized inertia)": rel(H, H_pin),
        "fd.qdd (joint accelerations)": rel(d["fd"]["qdd"], ddq[6:]),
        "fd.wd0 (base angular acceleration)": rel(d["fd"]["wd0"], wd0),
        "fd.vd0 (base CoM acceleration)": rel(d["fd"]["vd0"], vd0),
        "tip_position": rel(d["tip_position"], tip.translation),
        "tip_rotation": rel(d["tip_rotation"], tip.rotation),
        "momentum.P": rel(d["momentum"]["P"], hg.linear),
        "momentum.L_about_system_com": rel(d["momentum"]["L_about_system_com"], hg.angular),
        "system_com": rel(d["system_com"], com),
        "kinetic_energy": rel(d["kinetic_energy"], energy),
    }


def main() -> int:
    try:
        import pinocchio  # type: ignore[import-not-found,import-untyped,unused-ignore]  # noqa: F401
    except ImportError:
        print("Pinocchio is not installed (pip install pin): nothing to compare.")
        return 0
    half = 0.4
    axis = np.array([0.2, -0.4, 0.9]) / np.linalg.norm([0.2, -0.4, 0.9])
    state = {
        "R0": np.array([0.3, -0.1, 0.05]),
        "quat_wxyz": np.concatenate([[math.cos(half)], math.sin(half) * axis]),
        "q": np.array([1.17, -1.84, 0.67]),
        "v0": np.array([0.02, -0.01, 0.005]),
        "w0": np.array([0.01, -0.02, 0.03]),
        "qd": np.array([0.05, -0.02, 0.01]),
        "tau": np.array([1.0, -0.5, 0.2]),
    }
    diffs = compare(state)
    worst = max(diffs.values())
    width = max(map(len, diffs))
    for k, x in diffs.items():
        print(f"{k:<{width}}  {x:.2e}")
    ok = worst <= 1e-9
    print(f"largest relative difference {worst:.2e}: {'agree' if ok else 'DISAGREE'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
