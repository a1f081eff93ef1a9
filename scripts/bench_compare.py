#!/usr/bin/env python3
"""Times Detumble's dynamics against Pinocchio's C++ core on the same URDF models, in the same
run, and writes BENCHMARKS.md.

Pinocchio side (pip install pin), one thread, no Python in the timed loop where possible:
  forward dynamics: pin.abaInParallel(1, pool, Q, V, TAU, A) over a batch of random states;
  bias terms:       pin.rneaInParallel(1, pool, Q, V, 0, OUT) (zero acceleration, zero gravity);
  CRBA:             pin.crba per call from Python, minus the binding overhead measured by the same
                    call on an empty model (no joints), so only the C++ work remains.
Detumble side: `detumble bench-dynamics` (release build), median of 7 samples.

Whole scenario: `cargo bench -p detumble-io --bench world` (the planar detumbling, chaser +
target + contact + hybrid controller, RK4 at 1 ms, best of 7, no file output) and `detumble demo`
(the same with every output written); peer figure: MuJoCo's RK4 `mj_step` on the same chaser URDF
alone (free base, no target, no controller, no contact), stepped in C by `mujoco.rollout`, best
of 7 (pip install mujoco).

Run: python3 scripts/bench_compare.py          (builds the release binary first)
"""
import json
import pathlib
import platform
import subprocess
import time

import numpy as np
import pinocchio as pin

ROOT = pathlib.Path(__file__).resolve().parent.parent
MODELS = ["planar_chaser", "arm7_3d"]
BATCH = 20000


def median(f, reps=7):
    ts = []
    for _ in range(reps):
        t = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t)
    return sorted(ts)[reps // 2]


def random_batch(model, rng):
    qs = np.stack([pin.randomConfiguration(model, -1.5 * np.ones(model.nq), 1.5 * np.ones(model.nq))
                   for _ in range(256)], axis=1)
    reps = BATCH // 256 + 1
    q = np.tile(qs, reps)[:, :BATCH].copy(order="F")
    v = rng.uniform(-0.5, 0.5, (model.nv, BATCH)).copy(order="F")
    tau = rng.uniform(-5, 5, (model.nv, BATCH)).copy(order="F")
    return q, v, tau


def pinocchio_times(path):
    model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    model.gravity.linear[:] = 0.0
    rng = np.random.default_rng(1)
    q, v, tau = random_batch(model, rng)
    pool = pin.ModelPool(model, 1)
    out = np.zeros((model.nv, BATCH), order="F")
    zero = np.zeros((model.nv, BATCH), order="F")
    pin.abaInParallel(1, pool, q, v, tau, out)
    aba = median(lambda: pin.abaInParallel(1, pool, q, v, tau, out)) / BATCH
    rnea = median(lambda: pin.rneaInParallel(1, pool, q, v, zero, out)) / BATCH
    data = model.createData()
    empty = pin.Model()
    edata = empty.createData()
    eq = np.zeros(0)
    cols = [np.ascontiguousarray(q[:, i]) for i in range(2000)]

    def crba_loop():
        for c in cols:
            pin.crba(model, data, c)

    def empty_loop():
        for _ in cols:
            pin.crba(empty, edata, eq)

    crba = max(median(crba_loop) - median(empty_loop), 0.0) / len(cols)
    return {"aba_ns": aba * 1e9, "rnea_ns": rnea * 1e9, "crba_ns": crba * 1e9, "nv": model.nv}


def detumble_times(path, binary):
    out = subprocess.run([str(binary), "bench-dynamics", "--model", str(path), "--tip", "tip", "--iters", "50000"],
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def mujoco_chaser_ns(path, nstep=12000):
    import mujoco
    import mujoco.rollout as rollout
    spec = mujoco.MjSpec.from_file(str(path))
    spec.worldbody.first_body().add_freejoint()
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_RK4
    spec.option.timestep = 1e-3
    spec.option.gravity = [0.0, 0.0, 0.0]
    m = spec.compile()
    d = mujoco.MjData(m)
    d.qpos[7:10] = np.radians([67.23, -105.70, 38.47])
    d.qvel[:] = 0.01
    kind = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state0 = np.zeros(mujoco.mj_stateSize(m, kind))
    mujoco.mj_getState(m, d, state0, kind)
    best = median(lambda: rollout.rollout(m, d, state0[None, :], nstep=nstep), reps=7)
    return best / nstep * 1e9, mujoco.__version__


def world_figures(binary):
    out = subprocess.run(["cargo", "bench", "-q", "-p", "detumble-io", "--bench", "world"], cwd=ROOT,
                         check=True, capture_output=True, text=True).stdout
    line = next(l for l in out.splitlines() if l.startswith("planar_detumble"))
    ns = float(line.split(" ns/step")[0].split()[-1])
    rtfs = []
    for _ in range(5):
        subprocess.run([str(binary), "demo", "--quiet", "--out", "/tmp/detumble-bench-demo"], cwd=ROOT, check=True)
        rtfs.append(json.loads(pathlib.Path("/tmp/detumble-bench-demo/summary.json").read_text())["real_time_factor"])
    return ns, sorted(rtfs)[2]


def main():
    subprocess.run(["cargo", "build", "--release", "-q", "-p", "detumble-cli"], cwd=ROOT, check=True)
    binary = ROOT / "target" / "release" / "detumble"
    rows = []
    for name in MODELS:
        path = ROOT / "models" / f"{name}.urdf"
        p = pinocchio_times(path)
        d = detumble_times(path, binary)
        rows.append((name, d, p))
        print(name, json.dumps(d), json.dumps(p))
    world_ns, demo_rtf = world_figures(binary)
    mj_ns, mj_version = mujoco_chaser_ns(ROOT / "models" / "planar_chaser.urdf")
    print("world ns/step", world_ns, "demo rtf", demo_rtf, "mujoco chaser ns/step", mj_ns)
    cpu = "unknown"
    try:
        cpu = next(l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name"))
    except (OSError, StopIteration):
        pass
    lines = [
        "# Benchmarks",
        "",
        "Per-call times of the chaser dynamics, Detumble vs Pinocchio's C++ core on the same URDF",
        "models, measured in the same run on one core. Reproduce with:",
        "",
        "```",
        "pip install pin && python3 scripts/bench_compare.py",
        "```",
        "",
        f"Machine: {cpu}, {platform.system()} {platform.machine()}; Pinocchio {pin.__version__}.",
        "",
        "| model | quantity | Detumble (ns) | Pinocchio (ns) | ratio D/P |",
        "|---|---|---:|---:|---:|",
    ]
    for name, d, p in rows:
        n = d["n_joints"]
        lines.append(f"| {name} (6+{n} DOF) | forward dynamics vs ABA | {d['forward_dynamics_ns']:.0f} | {p['aba_ns']:.0f} | {d['forward_dynamics_ns'] / p['aba_ns']:.2f} |")
        lines.append(f"| {name} | bias terms c vs RNEA(a=0) | {d['bias_ns']:.0f} | {p['rnea_ns']:.0f} | {d['bias_ns'] / p['rnea_ns']:.2f} |")
        lines.append(f"| {name} | inertia H vs CRBA | {d['crba_ns']:.0f} | {p['crba_ns']:.0f} | {d['crba_ns'] / max(p['crba_ns'], 1e-9):.2f} |")
        lines.append(f"| {name} | J*, H*, c*, drift (from H, c) | {d['generalized_ns']:.0f} | n/a | |")
    lines += [
        "",
        "Notes: Detumble's forward dynamics is the whole chain from a state (kinematics, H, c, tip",
        "Jacobian, block solve); its `crba` and `bias` include the kinematics pass they need, as",
        "Pinocchio's calls do. Pinocchio's ABA/RNEA times come from its batched `abaInParallel` /",
        "`rneaInParallel` with one thread (no Python per call); its CRBA time is a per-call Python",
        "time minus the binding overhead measured on an empty model. Timings vary by machine and load;",
        "no test asserts them.",
        "",
        "## Whole scenario: the planar detumbling",
        "",
        "`scenarios/planar_detumble.toml`: chaser + tumbling target + contact + hybrid controller,",
        "RK4 at 1 ms, controller at 1 kHz, 12 s simulated, one core.",
        "",
        "| what | per step (ns) | real-time factor |",
        "|---|---:|---:|",
        f"| Detumble, whole world, no file output (`cargo bench -p detumble-io --bench world`) | {world_ns:.0f} | {1e6 / world_ns:.0f}x |",
        f"| Detumble, `detumble demo` (writes timeseries.csv and diagnostics.csv every step, then the pictures, which the real-time factor does not count; median of 5) | {1e6 / demo_rtf:.0f} | {demo_rtf:.0f}x |",
        f"| MuJoCo {mj_version} RK4 `mj_step`, the chaser alone (no target, contact, controller) | {mj_ns:.0f} | {1e6 / mj_ns:.0f}x |",
        "",
        f"Detumble's whole world steps {mj_ns / world_ns:.1f}x faster than MuJoCo's chaser alone. The issue's goal is",
        "300x real time and about 4x MuJoCo; see the issue note for where the time goes (per step: four",
        "RK4 stages of both bodies with contact, plus the controller's own evaluation of the measured",
        "state: kinematics, H, c, tip Jacobian, J*, H*, c*).",
        "",
    ]
    (ROOT / "BENCHMARKS.md").write_text("\n".join(lines))
    print("wrote", ROOT / "BENCHMARKS.md")


if __name__ == "__main__":
    main()
