#!/usr/bin/env python3
"""Times `detumble inspect --model` on URDFs that fill the size limit in the slow ways
(fuzz/README.md, "The URDF size limit"): a comment, whitespace, one long attribute, entity
references, many ignored elements, a padded <mass value>, namespace declarations. Each input
is the planar chaser (models/planar_chaser.urdf) plus padding, MAX_URDF_BYTES long in all (or
just over, to time the refusal at the limit). Prints, per input, its size, the loader's exit
code and the best and median wall time of N runs of the CLI (a process start included).

    cargo build --release -p detumble-cli
    python3 fuzz/time_limit_inputs.py [--bin target/release/detumble] [--runs 5] [--mib 4]
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def inputs(limit: int) -> dict:
    model = open(os.path.join(ROOT, "models/planar_chaser.urdf")).read()
    anchor = '<link name="base">'
    assert anchor in model

    def fill(make, exact=True, hi=limit):
        """`make(n)` pads with n units (n ≤ hi); the largest n whose text fits in `limit`."""
        lo = 0
        while lo < hi:
            mid = (lo + hi + 1) // 2
            if len(make(mid).encode()) <= limit:
                lo = mid
            else:
                hi = mid - 1
        text = make(lo)
        if exact:
            text = text.replace(anchor, " " * (limit - len(text.encode())) + anchor, 1)
        return text

    def before_base(pad):
        return lambda n: model.replace(anchor, pad(n) + anchor, 1)

    mass = '<mass value="'
    assert mass in model
    out = {
        "comment": fill(before_base(lambda n: "<!-- " + "x" * n + " -->\n")),
        "whitespace": fill(before_base(lambda n: " \n" * n)),
        "one attribute": fill(before_base(lambda n: '<gazebo a="' + "x" * n + '"/>')),
        "&amp; references": fill(before_base(lambda n: "<gazebo>" + "&amp;" * n + "</gazebo>")),
        "&#65; references": fill(before_base(lambda n: "<gazebo>" + "&#65;" * n + "</gazebo>")),
        "99,000 ignored elements": fill(
            before_base(lambda n: ('<gazebo a="' + "x" * n + '"/>') * 99_000),
            hi=limit // 99_000,
        ),
        "padded <mass value>": fill(lambda n: model.replace(mass, mass + " " * n, 1)),
        "namespace declarations": fill(
            lambda n: model.replace(
                "<robot ",
                "<robot " + "".join(f'xmlns:n{i}="u" ' for i in range(n)),
                1,
            ),
            exact=False,
            hi=limit // 10,
        ),
        "one byte over the limit": fill(before_base(lambda n: "<!-- " + "x" * n + " -->\n"))
        + " ",
    }
    return out


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=os.path.join(ROOT, "target/release/detumble"))
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--mib", type=float, default=4, help="the limit, MiB (MAX_URDF_BYTES)")
    a = ap.parse_args()
    limit = int(a.mib * (1 << 20))
    state = os.path.join(ROOT, "examples/planar_state.json")
    print(f"{'input':<26} {'bytes':>9} {'exit':>4} {'best s':>7} {'median s':>8}")
    with tempfile.TemporaryDirectory() as tmp:
        for name, text in inputs(limit).items():
            path = os.path.join(tmp, "m.urdf")
            with open(path, "w") as f:
                f.write(text)
            times, code = [], None
            for _ in range(a.runs):
                t = time.perf_counter()
                p = subprocess.run(
                    [a.bin, "inspect", "--model", path, "--tip", "tip", "--state", state],
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.PIPE,
                )
                times.append(time.perf_counter() - t)
                code = p.returncode
            size = len(text.encode())
            print(
                f"{name:<26} {size:>9} {code:>4} {min(times):>7.3f} {statistics.median(times):>8.3f}"
            )
            if p.returncode not in (0, 2):
                print(p.stderr.decode(), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
