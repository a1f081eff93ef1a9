"""A Ray-parallel parameter study over ``detumble.run``: the planar scenario's hybrid controller
against the target's initial spin and the push limit.

Run: ``python python/examples/ray_study.py [--workers N]`` (needs ``pip install ray``; without
Ray it says so and exits 0). Each task loads the scenario, applies its edits (the dotted paths
of ``Scenario.with_``) and runs it; the simulation releases the GIL, and Ray spreads the tasks
over worker processes. Prints one row per case: outcome, time to FINISHED (s), the spin left
(|w_final| / |w_0|) and the peak contact force (N).
"""

from __future__ import annotations

import argparse
import itertools
import pathlib
import sys
from typing import Any, Dict, List, Optional

REPO = pathlib.Path(__file__).resolve().parents[2]
SCENARIO = REPO / "scenarios" / "planar_detumble.toml"

#: Initial target spin about z, deg/s, and the push limit F_max, N.
SPINS_DEG_S = [2.0, 3.5, 5.0, 6.5]
F_MAX_N = [1.0, 2.0, 4.0]


def one_case(spin_deg_s: float, f_max_n: float) -> Dict[str, Any]:
    """Runs one case (in a Ray worker) and returns its row."""
    import detumble

    sc = detumble.load_scenario(SCENARIO).with_(
        {"target.initial.omega_deg_s[2]": spin_deg_s, "controller.push.f_max_n": f_max_n}
    )
    s = detumble.run(sc).summary
    return {
        "spin_deg_s": spin_deg_s,
        "f_max_n": f_max_n,
        "outcome": s["outcome"],
        "time_to_finished_s": s["checks"]["time_to_finished_s"],
        "spin_ratio": s["spin_ratio"],
        "peak_force_n": s["peak_contact_force_n"],
    }


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2, help="Ray worker processes (CPUs)")
    args = ap.parse_args(argv)
    try:
        import ray  # type: ignore[import-not-found,import-untyped,unused-ignore]
    except ImportError:
        print("Ray is not installed (pip install ray): skipping the study.")
        return 0

    ray.init(num_cpus=args.workers, include_dashboard=False, log_to_driver=False)
    try:
        task = ray.remote(one_case)
        cases = list(itertools.product(SPINS_DEG_S, F_MAX_N))
        rows = ray.get([task.remote(w, f) for w, f in cases])
    finally:
        ray.shutdown()

    def fmt(x: Optional[float], spec: str) -> str:
        return "-" if x is None else format(x, spec)

    print(f"{'spin deg/s':>10} {'F_max N':>8} {'outcome':>9} {'to FINISHED s':>14} {'spin left':>10} {'peak N':>8}")
    for r in rows:
        print(
            f"{r['spin_deg_s']:>10.1f} {r['f_max_n']:>8.1f} {r['outcome']:>9} "
            f"{fmt(r['time_to_finished_s'], '.2f'):>14} {fmt(r['spin_ratio'], '.4f'):>10} {r['peak_force_n']:>8.2f}"
        )
    return 0 if len(rows) == len(cases) else 1


if __name__ == "__main__":
    sys.exit(main())
