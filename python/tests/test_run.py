"""`detumble.run` against `detumble run`: summaries, every CSV column, the files of `out=`."""

from __future__ import annotations

import pathlib
import threading
import time

import numpy as np
import pytest

import detumble
from conftest import (
    PLANAR,
    SCENARIOS,
    assert_columns_identical,
    cli_run,
    read_csv,
    read_summary,
    without_timing,
)


@pytest.fixture(scope="module")
def cli_runs(cli: pathlib.Path, tmp_path_factory: pytest.TempPathFactory) -> dict:
    """The CLI's run directories: planar under every compared controller, passive_impact."""
    base = tmp_path_factory.mktemp("cli")
    runs = {}
    for c in ["hybrid", "pid", "impedance", "none", "joint_hold"]:
        runs[("planar", c)] = cli_run(cli, PLANAR, base / f"planar-{c}", c)
    runs[("passive", None)] = cli_run(cli, SCENARIOS / "passive_impact.toml", base / "passive")
    return runs


@pytest.mark.parametrize("controller", ["hybrid", "pid", "impedance", "none", "joint_hold"])
def test_run_equals_cli(cli_runs: dict, controller: str) -> None:
    want = cli_runs[("planar", controller)]
    r = detumble.run(PLANAR, controller=controller)
    assert r.out_dir is None
    assert without_timing(r.summary) == without_timing(read_summary(want / "summary.json"))
    assert r.summary["wall_time_s"] > 0 and r.summary["controller"] == controller
    assert_columns_identical(r.timeseries, read_csv(want / "timeseries.csv"))
    assert_columns_identical(r.diagnostics, read_csv(want / "diagnostics.csv"))


def test_run_scenario_default_controller_equals_cli(cli_runs: dict) -> None:
    want = cli_runs[("passive", None)]
    r = detumble.run(detumble.load_scenario(SCENARIOS / "passive_impact.toml"))
    assert r.summary["controller"] == "none"
    assert without_timing(r.summary) == without_timing(read_summary(want / "summary.json"))
    assert_columns_identical(r.timeseries, read_csv(want / "timeseries.csv"))


def test_out_writes_every_file_of_the_cli(cli_runs: dict, tmp_path: pathlib.Path) -> None:
    want = cli_runs[("planar", "hybrid")]
    out = tmp_path / "py"
    r = detumble.run(PLANAR, out=out)
    assert r.out_dir == out
    files = sorted(str(p.relative_to(out)) for p in out.rglob("*") if p.is_file())
    cli_files = sorted(str(p.relative_to(want)) for p in want.rglob("*") if p.is_file())
    assert files == cli_files
    for f in ["plots/spin.png", "animation.gif", "replay.html"]:
        assert f in files
    for f in ["timeseries.csv", "diagnostics.csv"]:
        assert (out / f).read_bytes() == (want / f).read_bytes(), f
    assert r.summary == read_summary(out / "summary.json")
    assert_columns_identical(r.timeseries, read_csv(out / "timeseries.csv"))
    # A second run into the same directory replaces the first (the claim's manifest).
    detumble.run(PLANAR, controller="none", out=out)
    assert read_summary(out / "summary.json")["controller"] == "none"


def test_out_refuses_a_foreign_directory(tmp_path: pathlib.Path) -> None:
    (tmp_path / "thesis.tex").write_text("mine")
    with pytest.raises(ValueError, match="out"):
        detumble.run(PLANAR, out=tmp_path)
    assert [p.name for p in tmp_path.iterdir()] == ["thesis.tex"]


def test_bad_run_arguments() -> None:
    with pytest.raises(ValueError, match="controller"):
        detumble.run(PLANAR, controller="bogus")
    with pytest.raises(TypeError, match="controller"):
        detumble.run(PLANAR, controller=42)  # type: ignore[arg-type]
    with pytest.raises(FileNotFoundError):
        detumble.run(PLANAR.with_name("missing.toml"))
    # A controller the scenario cannot support (no [controller.task]).
    with pytest.raises(ValueError, match="task"):
        detumble.run(SCENARIOS / "passive_impact.toml", controller="hybrid")


def test_to_pandas() -> None:
    pandas = pytest.importorskip("pandas")
    r = detumble.run(SCENARIOS / "passive_impact.toml")
    df = r.to_pandas()
    assert isinstance(df, pandas.DataFrame)
    assert list(df.columns) == list(r.timeseries)
    np.testing.assert_array_equal(df["t_s"].to_numpy(), r.timeseries["t_s"])
    assert list(r.to_pandas("diagnostics").columns) == list(r.diagnostics)
    with pytest.raises(ValueError, match="which"):
        r.to_pandas("bogus")


def test_the_gil_is_released_during_a_run() -> None:
    """Python threads keep running while `run` simulates (no pause as long as the run)."""
    sc = detumble.load_scenario(PLANAR).with_({"sim.duration_s": 200.0, "sim.log_every": 50})
    done = threading.Event()
    box: dict = {}

    def work() -> None:
        box["r"] = detumble.run(sc, controller="none")
        done.set()

    t = threading.Thread(target=work)
    start = time.perf_counter()
    t.start()
    last, gap, ticks = time.perf_counter(), 0.0, 0
    while not done.is_set():
        now = time.perf_counter()
        gap, last, ticks = max(gap, now - last), now, ticks + 1
        time.sleep(0.001)
    t.join()
    took = time.perf_counter() - start
    assert box["r"].outcome == "timeout"
    assert took > 0.3, "the run is too short to tell"
    # Holding the GIL would stall the main thread for the whole run.
    assert gap < took / 3, f"the main thread stalled {gap:.3f} s of a {took:.3f} s run"
    assert ticks > 20


def test_runs_in_threads_equal_the_main_threads() -> None:
    """Runs on other threads (no signal checks there) give the same numbers, in parallel."""
    sc = detumble.load_scenario(PLANAR).with_({"sim.duration_s": 4.0})
    want = detumble.run(sc).summary
    results: dict = {}

    def work(i: int) -> None:
        results[i] = detumble.run(sc, controller="hybrid" if i % 2 == 0 else (lambda m: [0.0, 0.0, 0.0])).summary

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert without_timing(results[0]) == without_timing(want) == without_timing(results[2])
    assert results[1]["controller"] == results[3]["controller"] == "python"
    assert without_timing(results[1]) == without_timing(results[3])


def test_output_size_cap_and_allow_large() -> None:
    """A run over 2 GB of CSV is refused naming sim.log_every and the Python spelling of the
    CLI's --allow-large; with allow_large=True it starts (a controller stops it at once)."""
    sc = detumble.load_scenario(PLANAR).with_({"sim.duration_s": 30000.0})
    with pytest.raises(ValueError, match="sim.log_every") as e:
        detumble.run(sc)
    assert "allow_large=True" in str(e.value) and "--allow-large" not in str(e.value)

    def stop(m: detumble.Measurement) -> np.ndarray:
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here") as r:
        detumble.run(sc, controller=stop, allow_large=True)
    assert r.value.detumble_result.outcome == "interrupted"  # type: ignore[attr-defined]


SIGINT_CHILD = """
import sys, detumble
try:
    if sys.argv[1] == "run":
        sc = detumble.load_scenario(sys.argv[2]).with_({"sim.duration_s": 3000.0, "sim.log_every": 1000})
        print("started", flush=True)
        detumble.run(sc, controller="none")
    else:
        print("started", flush=True)
        detumble.sweep(sys.argv[2], jobs=2)
except KeyboardInterrupt as e:
    r = e.detumble_result
    print("interrupted:", r.outcome if sys.argv[1] == "run" else ",".join(r["outcome"]), flush=True)
"""


@pytest.mark.parametrize("what", ["run", "sweep"])
def test_a_real_sigint_stops_run_and_sweep(tmp_path: pathlib.Path, what: str) -> None:
    """SIGINT sent to a process (not simulated): `run` ends interrupted, `sweep` keeps the
    short run's row and drops the two long ones it stopped."""
    import signal
    import subprocess
    import sys

    target = str(PLANAR)
    if what == "sweep":
        camp = tmp_path / "c.toml"
        camp.write_text(
            f'name = "c"\nscenario = "{PLANAR}"\nruns = 1\nseed = 1\n[vary]\n'
            '"sim.duration_s" = { grid = [0.5, 3000.0, 3001.0] }\n"sim.log_every" = { grid = [1000] }\n'
        )
        target = str(camp)
    p = subprocess.Popen([sys.executable, "-c", SIGINT_CHILD, what, target], stdout=subprocess.PIPE, text=True)
    assert p.stdout is not None and p.stdout.readline().strip() == "started"
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    start = time.perf_counter()
    out, _ = p.communicate(timeout=60)
    assert p.returncode == 0, out
    assert time.perf_counter() - start < 5.0
    assert out.strip() == ("interrupted: interrupted" if what == "run" else "interrupted: timeout"), out
