"""The examples run: each in a fresh interpreter. Where an optional package (Pinocchio, Ray) is
missing, the example must say so and exit 0; where it is present, it must do its work."""

from __future__ import annotations

import importlib.util
import pathlib
import subprocess
import sys

from conftest import REPO

EXAMPLES = REPO / "python" / "examples"


def run_example(name: str, *args: str) -> subprocess.CompletedProcess:
    p = subprocess.run(
        [sys.executable, str(EXAMPLES / name), *args], capture_output=True, text=True, cwd=REPO, timeout=900
    )
    assert p.returncode == 0, f"{name}: exit {p.returncode}\n{p.stdout}\n{p.stderr}"
    return p


def has(module: str) -> bool:
    return importlib.util.find_spec(module) is not None


def test_pd_controller_example(tmp_path: pathlib.Path) -> None:
    out = tmp_path / "pd"
    p = run_example("pd_controller.py", "--repeat", "1", "--out", str(out))
    assert "every column bit for bit: True" in p.stdout
    assert "us per call" in p.stdout
    assert (out / "summary.json").is_file() and (out / "animation.gif").is_file()


def test_pinocchio_example() -> None:
    p = run_example("pinocchio_compare.py")
    if has("pinocchio"):
        assert ": agree" in p.stdout, p.stdout
        assert "H (generalized inertia)" in p.stdout
    else:
        assert "Pinocchio is not installed" in p.stdout


def test_ray_example() -> None:
    p = run_example("ray_study.py", "--workers", "2")
    if has("ray"):
        rows = [line for line in p.stdout.splitlines() if line.strip() and line.split()[0][0].isdigit()]
        assert len(rows) == 12, p.stdout
        assert sum("finished" in r for r in rows) >= 6, p.stdout
    else:
        assert "Ray is not installed" in p.stdout


def test_readme_example() -> None:
    """The example of the top-level README's Python section runs as written."""
    text = (REPO / "README.md").read_text()
    section = text[text.index("\n## Python\n") :]
    code = section[section.index("```python\n") + len("```python\n") :]
    code = code[: code.index("```")]
    assert "detumble.sweep" in code and len(code.strip().splitlines()) <= 10
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, timeout=300)
    assert p.returncode == 0, p.stderr
    first, second = p.stdout.splitlines()
    assert first.startswith("finished ") and second.endswith(" 0.5")
