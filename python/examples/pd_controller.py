"""A Python PD controller on the planar scenario, and what the callback costs.

Run: ``python python/examples/pd_controller.py [--out DIR]``.

The controller holds the arm at its initial joint angles with a joint-space PD,
``tau = Kp (q0 - q) - Kd qd`` (N m), while the spinning target runs into the held tip. It
is the built-in ``joint_hold`` written in Python, and the script checks that both give the
same run bit for bit. Then it times the same run under the built-in ``none`` controller and
under a Python zero-torque controller: the difference, per call, is the cost of calling
Python at the control rate (building the measurement dict, the call, reading the torques).
"""

from __future__ import annotations

import argparse
import pathlib
import statistics
import sys
from typing import List, Optional, Union

import numpy as np

import detumble

REPO = pathlib.Path(__file__).resolve().parents[2]
SCENARIO = REPO / "scenarios" / "planar_detumble.toml"


class JointPD:
    """Joint-space PD to the angles of the first sample.

    ``kp`` in N m/rad, ``kd`` in N m s/rad (the defaults are the scenario's
    ``[controller] kp_nm_rad`` and ``kd_nm_s_rad`` defaults, those of ``joint_hold``)."""

    def __init__(self, kp: float = 200.0, kd: float = 60.0) -> None:
        self.kp, self.kd = kp, kd
        self.q0: Optional[np.ndarray] = None

    def __call__(self, m: detumble.Measurement) -> detumble.Command:
        if self.q0 is None:
            self.q0 = m["q_rad"].copy()
        tau = self.kp * (self.q0 - m["q_rad"]) - self.kd * m["qd_rad_s"]
        # HOLD is the built-in joint_hold's phase label, so even the phase column matches.
        return {"tau": tau, "phase": "HOLD"}


def zero(m: detumble.Measurement) -> np.ndarray:
    """Zero joint torques (a limp arm): the built-in ``none``, in Python."""
    return np.zeros(3)


def median_wall(sc: detumble.Scenario, controller: Union[str, detumble.Controller], repeat: int) -> float:
    """Median ``wall_time_s`` (the simulation loop) of ``repeat`` runs, s."""
    return float(statistics.median(detumble.run(sc, controller=controller).summary["wall_time_s"] for _ in range(repeat)))


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=pathlib.Path, help="write every file and picture of the PD run here")
    ap.add_argument("--repeat", type=int, default=5, help="runs per timing (median)")
    args = ap.parse_args(argv)

    sc = detumble.load_scenario(SCENARIO)
    pd = detumble.run(sc, controller=JointPD(), out=args.out)
    hold = detumble.run(sc, controller="joint_hold")
    same = all(np.array_equal(pd.timeseries[k], hold.timeseries[k]) for k in hold.timeseries)
    s = pd.summary
    print(f"Python PD: outcome {s['outcome']}, peak contact force {s['peak_contact_force_n']:.2f} N, "
          f"spin ratio {s['spin_ratio']:.4f}, real-time factor {s['real_time_factor']:.0f}x")
    print(f"same run as the built-in joint_hold, every column bit for bit: {same}")
    if args.out is not None:
        print(f"files and pictures in {pd.out_dir}")

    calls = round(sc.duration_s / sc.control_period_s)
    builtin = median_wall(sc, "none", args.repeat)
    python = median_wall(sc, zero, args.repeat)
    print(f"{calls} control samples over {sc.duration_s:g} s simulated:")
    print(f"  built-in none      {builtin * 1e3:7.1f} ms   real-time factor {sc.duration_s / builtin:6.0f}x")
    print(f"  Python zero torque {python * 1e3:7.1f} ms   real-time factor {sc.duration_s / python:6.0f}x")
    print(f"  callback overhead  {(python - builtin) / calls * 1e6:7.1f} us per call")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
