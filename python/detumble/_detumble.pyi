"""Type stubs of the compiled part of ``detumble`` (Rust, pyo3). Use ``import detumble``:
its ``Scenario``, ``Result`` and ``run`` wrap what this module returns."""

import os
import pathlib
from typing import Any, Callable, Dict, List, Optional, Tuple, Union, final

import numpy as np

__all__ = ["Model", "RawScenario", "load_scenario", "run", "sweep", "read_results", "__version__", "BUILTIN_CONTROLLERS"]
__version__: str
BUILTIN_CONTROLLERS: List[str]

@final
class Model:
    """A chaser model: a base (the URDF's root link) carrying a serial arm of revolute and
    prismatic joints, optionally with an end tip. SI units; the base frame is the root
    link's."""

    @staticmethod
    def from_urdf(path: Union[str, os.PathLike[str]], tip: Optional[str] = None) -> Model:
        """Reads a chaser from a URDF file (root link = base); ``tip`` names the link that marks
        the end tip. ``FileNotFoundError`` for a missing file, ``ValueError`` (file, line,
        element, reason) for a bad one."""
    @property
    def n_joints(self) -> int:
        """Number of joints n (the length of ``q``, ``qd``, ``tau``)."""
    @property
    def joint_names(self) -> List[str]:
        """Joint names, base to tip."""
    @property
    def joint_kinds(self) -> List[str]:
        """``"revolute"`` (q in rad, tau in N m) or ``"prismatic"`` (q in m, tau in N), per
        joint."""
    @property
    def mass(self) -> float:
        """Total mass of base and links, kg."""
    @property
    def name(self) -> str:
        """The robot's name (URDF ``<robot name>``)."""
    @property
    def base_name(self) -> str:
        """The base link's name."""
    @property
    def tip(self) -> Optional[str]:
        """The tip's name, or None."""
    @property
    def path(self) -> str:
        """The file the model was read from."""
    def inspect(self, state: Dict[str, Any]) -> Dict[str, Any]:
        """Every quantity of eqs. 1-8 for one state: the report of ``detumble inspect``
        (same keys, values, conventions; matrices 2-D float64 arrays, vectors 1-D).

        ``state``: ``R0`` (base CoM, inertial, m), ``quat_wxyz`` (base attitude, base ->
        inertial, (w, x, y, z)), ``q`` (rad or m), ``v0`` (base CoM velocity, inertial, m/s),
        ``w0`` (base angular velocity, inertial, rad/s), ``qd``; optional ``tau`` (N m or N),
        ``F_h`` (tip wrench [force; moment], inertial, N, N m), ``F0`` (force on the base at
        its CoM, N), ``N0`` (moment on the base, N m). ``ValueError`` naming the key for an
        unknown or missing key, a wrong length, a non-finite or out-of-range value."""

@final
class RawScenario:
    """A loaded, validated scenario (wrapped by ``detumble.Scenario``)."""

    def with_(self, edits: Union[Dict[str, Any], List[Tuple[str, Any]]]) -> RawScenario:
        """A copy with dotted-path edits applied and validated again."""
    def document(self) -> Dict[str, Any]:
        """The TOML document with the edits applied."""
    def lookup(self, path: str) -> Any:
        """The value at a dotted path (``KeyError`` if unset)."""
    @property
    def edits(self) -> List[Tuple[str, Any]]: ...
    @property
    def path(self) -> pathlib.Path: ...
    @property
    def name(self) -> str: ...
    @property
    def controller(self) -> str: ...
    @property
    def dt_s(self) -> float: ...
    @property
    def duration_s(self) -> float: ...
    @property
    def control_period_s(self) -> float: ...
    @property
    def log_every(self) -> int: ...
    @property
    def steps(self) -> int: ...
    @property
    def n_joints(self) -> int: ...
    @property
    def joint_names(self) -> List[str]: ...
    @property
    def warnings(self) -> List[str]: ...

def load_scenario(path: Union[str, os.PathLike[str]]) -> RawScenario:
    """Loads and validates a scenario TOML file."""

def run(
    scenario: RawScenario,
    controller: Union[None, str, Callable[..., Any]] = None,
    out: Optional[Union[str, os.PathLike[str]]] = None,
    allow_large: bool = False,
) -> Tuple[Dict[str, Any], Dict[str, np.ndarray], Dict[str, np.ndarray], Optional[pathlib.Path], Optional[BaseException]]:
    """Runs a scenario with the GIL released: (summary, timeseries columns, diagnostics
    columns, output directory or None, the exception that stopped the run or None)."""

def sweep(
    campaign: Union[str, os.PathLike[str]],
    jobs: Optional[int] = None,
    controller: Optional[str] = None,
    out: Optional[Union[str, os.PathLike[str]]] = None,
    keep_timeseries: bool = False,
    allow_large: bool = False,
) -> Tuple[Dict[str, np.ndarray], bool, Optional[BaseException]]:
    """Runs a campaign with the GIL released: (results table columns, whether an interrupt
    cut it short, the KeyboardInterrupt that did or None)."""

def read_results(dir: Union[str, os.PathLike[str]]) -> Dict[str, np.ndarray]:
    """The results table of a campaign directory (``campaign.json``, ``results.csv``)."""
