"""`detumble.sweep` against `detumble sweep`: the rows of results.csv, the files of `out=`,
bad input, the output-size cap, Ctrl-C."""

from __future__ import annotations

import _thread
import csv
import json
import pathlib
import threading
from typing import Dict, List

import numpy as np
import pytest

import detumble
from conftest import PLANAR, REPO, run_cli

QUICK = REPO / "campaigns" / "quick.toml"


def cli_sweep(cli: pathlib.Path, campaign: pathlib.Path, out: pathlib.Path, *args: str) -> pathlib.Path:
    run_cli(cli, "sweep", str(campaign), "--out", str(out), "--quiet", *args)
    return out


def read_results(out: pathlib.Path) -> Dict[str, List[str]]:
    """results.csv as column -> the cells' text, in the file's column order."""
    with open(out / "results.csv", newline="") as f:
        rows = list(csv.reader(f))
    return {name: [r[j] for r in rows[1:]] for j, name in enumerate(rows[0])}


def assert_table_is_results_csv(table: Dict[str, np.ndarray], out: pathlib.Path) -> None:
    """Every column of results.csv (but wall_time_s) in the table, cell for cell, under the
    types of campaign.json."""
    want = read_results(out)
    kinds = {c["name"]: c["type"] for c in json.loads((out / "campaign.json").read_text())["columns"]}
    assert list(table) == list(want) == list(kinds)
    n = len(want["index"])
    for name, cells in want.items():
        got = table[name]
        assert got.ndim == 1 and len(got) == n, name
        if name == "wall_time_s":
            assert got.dtype == np.float64 and (got > 0).all()
            continue
        kind = kinds[name]
        mask = np.ma.getmaskarray(got)
        assert [bool(m) for m in mask] == [c == "" and kind in ("int", "bool") for c in cells], name
        for i, c in enumerate(cells):
            g = got[i]
            if kind == "float":
                assert got.dtype == np.float64, name
                assert (np.isnan(g) and c == "") or g == float(c), (name, i, g, c)
            elif kind == "int":
                assert got.dtype == np.int64, name
                assert mask[i] or int(g) == int(c), (name, i)
            elif kind == "bool":
                assert got.dtype == np.bool_, name
                assert mask[i] or bool(g) == (c == "true"), (name, i)
            else:
                assert got.dtype.kind == "U" and str(g) == c, (name, i)


@pytest.fixture(scope="module")
def cli_quick(cli: pathlib.Path, tmp_path_factory: pytest.TempPathFactory) -> pathlib.Path:
    return cli_sweep(cli, QUICK, tmp_path_factory.mktemp("cli") / "quick", "--jobs", "2")


def test_sweep_equals_results_csv(cli_quick: pathlib.Path) -> None:
    table = detumble.sweep(QUICK, jobs=2)
    assert_table_is_results_csv(table, cli_quick)
    assert list(table["index"]) == [0, 1, 2, 3]
    # The campaign has runs of both kinds: the 20 ms delay aborts, no delay succeeds.
    assert set(table["outcome"]) == {"finished", "aborted"}
    assert table["success"].dtype == np.bool_ and table["success"].sum() == 2
    # Any number of threads gives the same rows (but wall time).
    one = detumble.sweep(str(QUICK), 1)
    for k in table:
        if k != "wall_time_s":
            np.testing.assert_array_equal(one[k], table[k], err_msg=k)


def test_out_writes_the_files_of_the_cli(cli_quick: pathlib.Path, tmp_path: pathlib.Path) -> None:
    out = tmp_path / "py"
    table = detumble.sweep(QUICK, out=out)
    assert_table_is_results_csv(table, out)
    for f in ["campaign.json", "summary.txt"]:
        assert (out / f).read_text() == (cli_quick / f).read_text(), f
    files = sorted(str(p.relative_to(out)) for p in out.rglob("*") if p.is_file() and not p.name.startswith("."))
    cli_files = sorted(
        str(p.relative_to(cli_quick)) for p in cli_quick.rglob("*") if p.is_file() and not p.name.startswith(".")
    )
    # The wheel is built without the parquet writer (a faster build); the rest is the CLI's.
    assert files == [f for f in cli_files if f != "results.parquet"]
    wall = list(read_results(out)).index("wall_time_s")
    strip = lambda p: [r[:wall] for r in csv.reader(open(p / "results.csv", newline=""))]  # noqa: E731
    assert strip(out) == strip(cli_quick)


def test_controller_for_every_run(cli: pathlib.Path, tmp_path: pathlib.Path) -> None:
    want = cli_sweep(cli, QUICK, tmp_path / "none", "--controller", "none")
    table = detumble.sweep(QUICK, controller="none")
    assert_table_is_results_csv(table, want)
    assert set(table["outcome"]) == {"timeout"}


def write_campaign(tmp: pathlib.Path, vary: str, name: str = "c") -> pathlib.Path:
    path = tmp / f"{name}.toml"
    path.write_text(f'name = "{name}"\nscenario = "{PLANAR}"\nruns = 1\nseed = 3\n\n[vary]\n{vary}\n')
    return path


@pytest.mark.parametrize(
    "vary,key",
    [
        ('"target.initial.omega_deg_s[7]" = { grid = [1.0, 2.0] }', "target.initial.omega_deg_s[7]"),
        ('"sim.bogus_s" = { grid = [1.0] }', "bogus_s"),
        ('"target.mass_kg" = { uniform = [-5.0, 1.0] }', "target.mass_kg"),
        ('"sim.duration_s" = { grid = [] }', "sim.duration_s"),
    ],
)
def test_bad_campaigns_name_the_key(tmp_path: pathlib.Path, vary: str, key: str) -> None:
    with pytest.raises(ValueError) as e:
        detumble.sweep(write_campaign(tmp_path, vary))
    assert key in str(e.value), str(e.value)


def test_bad_arguments(tmp_path: pathlib.Path) -> None:
    with pytest.raises(FileNotFoundError):
        detumble.sweep(tmp_path / "missing.toml")
    with pytest.raises(ValueError, match="jobs"):
        detumble.sweep(QUICK, jobs=0)
    with pytest.raises(ValueError, match="controller"):
        detumble.sweep(QUICK, controller="bogus")
    with pytest.raises(TypeError, match="controller"):
        detumble.sweep(QUICK, controller=lambda m: [0.0, 0.0, 0.0])  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="keep_timeseries"):
        detumble.sweep(QUICK, keep_timeseries=True)
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(ValueError, match="out"):
        detumble.sweep(QUICK, out=tmp_path)
    assert [p.name for p in tmp_path.iterdir()] == ["notes.txt"]


def test_keep_timeseries_writes_each_runs_files(tmp_path: pathlib.Path) -> None:
    camp = write_campaign(tmp_path, '"sim.duration_s" = { grid = [0.5, 1.0] }')
    out = tmp_path / "out"
    table = detumble.sweep(camp, out=out, keep_timeseries=True)
    assert list(table["index"]) == [0, 1]
    for k in (0, 1):
        summary = json.loads((out / "runs" / str(k) / "summary.json").read_text())
        assert summary["spin_ratio"] == table["spin_ratio"][k]
        assert (out / "runs" / str(k) / "timeseries.csv").is_file()


def test_output_size_cap_and_ctrl_c(tmp_path: pathlib.Path) -> None:
    """Kept runs over 2 GB of CSV are refused before any run unless allow_large; Ctrl-C then
    stops the long run: the rows done are kept, returned with the KeyboardInterrupt and
    written."""
    camp = write_campaign(tmp_path, '"sim.duration_s" = { grid = [0.5, 30000.0] }')
    out = tmp_path / "out"
    with pytest.raises(ValueError, match="allow_large=True") as e:
        detumble.sweep(camp, out=out, keep_timeseries=True)
    assert "keep_timeseries" in str(e.value)
    assert not (out / "results.csv").exists()
    timer = threading.Timer(1.0, _thread.interrupt_main)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt) as k:
            detumble.sweep(camp, jobs=1, out=out, keep_timeseries=True, allow_large=True)
    finally:
        timer.cancel()
    partial = k.value.detumble_result  # type: ignore[attr-defined]
    assert list(partial["index"]) == [0] and list(partial["outcome"]) == ["timeout"]
    assert read_results(out)["index"] == ["0"]
    long_run = json.loads((out / "runs" / "1" / "summary.json").read_text())
    assert long_run["outcome"] == "interrupted" and long_run["t_end_s"] < 30000.0



def test_read_results_of_a_cli_directory(cli_quick: pathlib.Path) -> None:
    table = detumble.read_results(cli_quick)
    assert_table_is_results_csv(table, cli_quick)
    swept = detumble.sweep(QUICK)
    for k in table:
        if k != "wall_time_s":
            np.testing.assert_array_equal(table[k], swept[k], err_msg=k)


def test_empty_int_and_bool_cells_are_masked(cli_quick: pathlib.Path, tmp_path: pathlib.Path) -> None:
    """A run with outcome `error` (a panic) has empty measures: its int64 and bool cells are
    masked, its float cells NaN, its text cells ""."""
    d = tmp_path / "c"
    d.mkdir()
    (d / "campaign.json").write_text((cli_quick / "campaign.json").read_text())
    lines = (cli_quick / "results.csv").read_text().splitlines()
    header = lines[0].split(",")
    row = lines[2].split(",")
    outcome = header.index("outcome")
    row[outcome : outcome + 3] = ["error", "the run panicked: x", "false"]
    row[outcome + 3 :] = [""] * (len(header) - outcome - 3)
    lines[2] = ",".join(row)
    (d / "results.csv").write_text("\n".join(lines) + "\n")
    table = detumble.read_results(d)
    for name in ["contact_losses", "counter_rotating"]:
        col = table[name]
        assert isinstance(col, np.ma.MaskedArray), name
        assert list(np.ma.getmaskarray(col)) == [False, True, False, False], name
    assert table["contact_losses"].dtype == np.int64 and table["counter_rotating"].dtype == np.bool_
    assert not isinstance(table["index"], np.ma.MaskedArray)
    assert np.isnan(table["spin_ratio"][1]) and np.isnan(table["wall_time_s"][1])
    assert table["outcome"][1] == "error" and table["reason"][0] == ""
    with pytest.raises(FileNotFoundError):
        detumble.read_results(tmp_path)
