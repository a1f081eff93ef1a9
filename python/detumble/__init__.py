"""Detumble from Python: a free-flying space robot pushing on a tumbling satellite.

The simulator is the Rust one (``detumble._detumble``); this package adds Python types
around it. Conventions everywhere: SI units (m, s, kg, rad, N, N m), quaternions as
(w, x, y, z), frames in the names (``_w`` inertial, ``_b`` chaser base, ``_t`` target),
``q``/``qd``/``tau`` in joint order (base to tip).

- :class:`Model` (``Model.from_urdf(path, tip=None)``): a chaser from URDF;
  ``model.inspect(state)`` is ``detumble inspect`` as a dict of numpy arrays.
- :func:`load_scenario` gives a :class:`Scenario` (a read-only mapping of the scenario
  document); ``scenario.with_({"target.initial.omega_deg_s[2]": 3.0})`` an edited copy.
- :func:`run` simulates a scenario (built-in controller by name, or your Python callable) and
  returns a :class:`Result` (``summary``, ``timeseries``, ``diagnostics``, ``to_pandas()``);
  with ``out=`` it writes every file and picture of ``detumble run``.
- :func:`sweep` runs a campaign (``detumble sweep``) on every core and returns its results
  table (the rows of ``results.csv``) as a dict of numpy columns; :func:`read_results` reads
  such a table back from a campaign directory (a sweep's, merged shards').
"""

from __future__ import annotations

import copy
import os
import pathlib
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Callable, Dict, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _detumble
from ._detumble import Model

from typing import TypedDict

if TYPE_CHECKING:
    import pandas  # type: ignore[import-untyped,import-not-found,unused-ignore]

__version__: str = _detumble.__version__

__all__ = [
    "BUILTIN_CONTROLLERS",
    "Command",
    "Controller",
    "Measurement",
    "Model",
    "Result",
    "Scenario",
    "load_scenario",
    "read_results",
    "run",
    "sweep",
]

#: The built-in controllers ``run(..., controller=NAME)`` accepts.
BUILTIN_CONTROLLERS: Tuple[str, ...] = tuple(_detumble.BUILTIN_CONTROLLERS)

PathLike = Union[str, "os.PathLike[str]"]


class Measurement(TypedDict):
    """What a Python controller reads at each control sample (the measured quantities a
    Rust controller gets), under the ``timeseries.csv`` names; vectors are 1-D float64 arrays.

    Note the contact force's sign: ``f_c_w_n`` is the force on the *target* (the
    ``timeseries.csv`` convention), ``f_tip_w_n = -f_c_w_n`` the force on the chaser's tip
    (what a wrist force sensor reads).
    """

    t_s: float
    """Time of the sample, s."""
    r_b_w_m: np.ndarray
    """Base CoM position, inertial, m (3)."""
    quat_b_w: np.ndarray
    """Base attitude, base -> inertial, unit quaternion (w, x, y, z) (4)."""
    v_b_w_m_s: np.ndarray
    """Base CoM velocity, inertial, m/s (3)."""
    omega_b_w_rad_s: np.ndarray
    """Base angular velocity, inertial, rad/s (3)."""
    q_rad: np.ndarray
    """Joint positions, rad (m for prismatic joints) (n)."""
    qd_rad_s: np.ndarray
    """Joint rates, rad/s (m/s for prismatic joints) (n)."""
    r_t_w_m: np.ndarray
    """Target CoM position, inertial, m (3)."""
    quat_t_w: np.ndarray
    """Target attitude, target -> inertial, (w, x, y, z) (4)."""
    v_t_w_m_s: np.ndarray
    """Target CoM velocity, inertial, m/s (3)."""
    omega_t_w_rad_s: np.ndarray
    """Target angular velocity, inertial, rad/s (3)."""
    f_c_w_n: np.ndarray
    """Contact force on the target, inertial, N (3) (= -f_tip_w_n)."""
    f_tip_w_n: np.ndarray
    """Contact force on the chaser's tip, inertial, N (3)."""
    m_tip_w_nm: np.ndarray
    """Contact moment on the tip about the tip point, inertial, N m (3)."""


class Command(TypedDict, total=False):
    """What a Python controller may return instead of a torque array. Only ``tau`` is
    required; every field not given is zero for this sample."""

    tau: Any
    """Joint torques, N m (N for prismatic joints) (n)."""
    base_force_w_n: Any
    """Thruster force on the base at its CoM, inertial, N (3)."""
    base_torque_w_nm: Any
    """Thruster torque on the base, inertial, N m (3)."""
    wheel_torque_b_nm: Any
    """Reaction-wheel torque on the base, base frame, N m (3)."""
    phase: str
    """Phase label for the CSV ``phase`` column (1-40 of ``A-Z a-z 0-9 _ -``; ``PYTHON``
    until the controller names one). The built-in labels (``PASSIVE``, ``HOLD``,
    ``APPROACH``, ``DETUMBLE``, ``FINISHED``, ``ABORT``) mean the built-in phases, e.g. the
    summary's tracking errors count in ``DETUMBLE``. Each distinct label is interned for the
    life of the process (at most 256)."""
    end: str
    """``"finished"``, ``"stalled"`` or ``"aborted"``: the run's end, reported once (the
    simulation goes on to the scenario's duration, as for the built-in controllers)."""
    reason: str
    """Why, for ``end = "stalled"`` or ``"aborted"`` (the summary's ``abort_reason``)."""


#: A Python controller: called at the control rate with the measurement, returns the joint
#: torques (a sequence of n numbers) or a :class:`Command` dict.
Controller = Callable[[Measurement], Union[np.ndarray, Command, Sequence[float]]]


class Scenario(Mapping):  # type: ignore[type-arg]
    """A loaded, validated scenario: a read-only mapping of its document (the TOML file, with
    the edits applied, as nested dicts and lists; SI units as the keys name them).

    ``scenario["sim"]`` is a top-level table; a dotted path reads one value,
    ``scenario["target.initial.omega_deg_s[2]"]``. Values are copies: edit with
    :meth:`with_`. The resolved numbers are attributes (``dt_s``, ``duration_s``,
    ``control_period_s``, ``steps``, ``n_joints``, ...).
    """

    __slots__ = ("_raw", "_doc")

    def __init__(self, raw: _detumble.RawScenario) -> None:
        self._raw = raw
        self._doc: Dict[str, Any] = raw.document()

    def __getitem__(self, key: str) -> Any:
        if key in self._doc:
            return copy.deepcopy(self._doc[key])
        if isinstance(key, str) and ("." in key or "[" in key):
            return self._raw.lookup(key)
        raise KeyError(key)

    def __iter__(self) -> Iterator[str]:
        return iter(self._doc)

    def __len__(self) -> int:
        return len(self._doc)

    def __repr__(self) -> str:
        edits = f", edits={len(self._raw.edits)}" if self._raw.edits else ""
        return f"Scenario(name={self.name!r}, path={str(self.path)!r}{edits})"

    def __reduce__(self) -> Tuple[Any, Tuple[str, List[Tuple[str, Any]]]]:
        # Pickled as its file (absolute) and edits: Ray and multiprocessing can ship it.
        return (_rebuild, (os.path.abspath(self.path), self.edits))

    def with_(self, edits: Union[Mapping[str, Any], Sequence[Tuple[str, Any]]]) -> "Scenario":
        """A copy with ``edits`` applied: dotted key path -> value, the paths of campaigns
        (``{"target.initial.omega_deg_s[2]": 3.0, "contact.stiffness_n_m": 2.0e4}``).
        Setting one form of a value removes its alternatives (``omega_deg_s`` replaces
        ``omega_rad_s``). The copy is loaded and validated again.

        Raises ``ValueError`` naming the key (an unknown key, a bad value, a non-finite
        number, an index past the end of an array). A sequence of (key, value) pairs is
        applied in its order."""
        if isinstance(edits, Mapping):
            edits = dict(edits)
        else:
            edits = [(k, v) for k, v in edits]
        return Scenario(self._raw.with_(edits))

    def to_dict(self) -> Dict[str, Any]:
        """The document as a new dict."""
        return copy.deepcopy(self._doc)

    @property
    def path(self) -> pathlib.Path:
        """The scenario file (files it names are relative to it)."""
        return pathlib.Path(self._raw.path)

    @property
    def edits(self) -> List[Tuple[str, Any]]:
        """The edits applied, in order, as (dotted path, value)."""
        return list(self._raw.edits)

    @property
    def name(self) -> str:
        """The scenario's name (``name =``, else the file stem)."""
        return self._raw.name

    @property
    def controller(self) -> str:
        """The built-in controller the scenario names."""
        return self._raw.controller

    @property
    def dt_s(self) -> float:
        """Integration step, s."""
        return self._raw.dt_s

    @property
    def duration_s(self) -> float:
        """Simulated duration, s."""
        return self._raw.duration_s

    @property
    def control_period_s(self) -> float:
        """Control period (a controller is called once per period), s."""
        return self._raw.control_period_s

    @property
    def log_every(self) -> int:
        """Steps per CSV row."""
        return self._raw.log_every

    @property
    def steps(self) -> int:
        """Number of integration steps."""
        return self._raw.steps

    @property
    def n_joints(self) -> int:
        """The chaser's joint count n."""
        return self._raw.n_joints

    @property
    def joint_names(self) -> List[str]:
        """The chaser's joint names, base to tip."""
        return list(self._raw.joint_names)

    @property
    def warnings(self) -> List[str]:
        """Accuracy warnings found at load."""
        return list(self._raw.warnings)


def load_scenario(path: PathLike) -> Scenario:
    """Loads and validates a scenario TOML file; the files it names are relative to it.

    Raises ``FileNotFoundError`` for a missing file and ``ValueError`` (the message of
    ``detumble run``: file, line or key, reason) for a bad one."""
    return Scenario(_detumble.load_scenario(os.fspath(path)))


def _rebuild(path: str, edits: List[Tuple[str, Any]]) -> Scenario:
    """A pickled :class:`Scenario` loaded again."""
    sc = load_scenario(path)
    return sc.with_(edits) if edits else sc


class Result:
    """What :func:`run` returns.

    - ``summary``: the ``summary.json`` dict (``outcome``, ``spin_ratio``, ``t_finished_s``,
      ``wall_time_s``, ``checks``, ...; JSON's ``null`` as None).
    - ``timeseries``: ``timeseries.csv`` as column name -> 1-D array (float64, NaN for an
      empty field; ``phase`` is an array of str), the exact numbers of the file (with
      ``out=`` read back from it; without, the same values kept in memory).
    - ``diagnostics``: ``diagnostics.csv`` likewise.
    - ``out_dir``: the output directory, or None for a run without ``out=``.
    """

    __slots__ = ("summary", "timeseries", "diagnostics", "out_dir")

    def __init__(
        self,
        summary: Dict[str, Any],
        timeseries: Dict[str, np.ndarray],
        diagnostics: Dict[str, np.ndarray],
        out_dir: Optional[pathlib.Path],
    ) -> None:
        self.summary = summary
        self.timeseries = timeseries
        self.diagnostics = diagnostics
        self.out_dir = out_dir

    @property
    def outcome(self) -> str:
        """``finished``, ``stalled``, ``aborted``, ``timeout``, ``invalid`` or
        ``interrupted``."""
        return str(self.summary["outcome"])

    def to_pandas(self, which: str = "timeseries") -> "pandas.DataFrame":
        """``timeseries`` (or ``which="diagnostics"``) as a pandas DataFrame, one column per
        CSV column. Raises ``ImportError`` without pandas."""
        import pandas

        if which not in ("timeseries", "diagnostics"):
            raise ValueError(f"which: '{which}' is not 'timeseries' or 'diagnostics'")
        return pandas.DataFrame(getattr(self, which))

    def __repr__(self) -> str:
        n = len(next(iter(self.timeseries.values()), ()))
        where = f", out_dir={str(self.out_dir)!r}" if self.out_dir is not None else ""
        return f"Result(outcome={self.outcome!r}, rows={n}{where})"


def run(
    scenario_or_path: Union[Scenario, PathLike],
    *,
    controller: Union[None, str, Controller] = None,
    out: Optional[PathLike] = None,
    allow_large: bool = False,
) -> Result:
    """Simulates a scenario, in Rust with the GIL released, exactly as ``detumble run``.

    ``controller``: None (the scenario's ``[controller] kind``), a built-in name
    (``"hybrid"``, ``"pid"``, ``"impedance"``, ``"none"``, ``"joint_hold"``), or a Python
    callable ``f(measurement) -> tau`` called at the control rate with a
    :class:`Measurement` dict, returning the joint torques (n numbers, N m or N) or a
    :class:`Command` dict. Its summary's ``controller`` is ``"python"``.

    ``out``: a directory to write every file of ``detumble run`` into (``timeseries.csv``,
    ``diagnostics.csv``, ``summary.json``, the plots, ``animation.gif``, ``replay.html``);
    claimed like the CLI's ``--out`` (refused while another run holds it, or when it holds
    files that are not a previous run's). Without it nothing is written: the rows the CSV
    files would hold are kept in memory (the same numbers), and no pictures are drawn.

    ``allow_large``: a run whose CSV files would exceed 2 GB (with or without ``out``: kept
    in memory, the rows take about as much) is refused (``ValueError`` naming
    ``sim.log_every``, with the ``log_every`` that would fit) unless this is True, the CLI's
    ``--allow-large``.

    An exception inside the controller (or a bad command: wrong length, unknown key,
    non-finite value, a ``ValueError`` naming the field) stops the run; the outputs so far
    are kept (``summary.json`` says ``interrupted``) and the exception is raised with its
    traceback. Ctrl-C stops the run the same way and raises ``KeyboardInterrupt``. Either
    exception carries the partial :class:`Result` as ``exc.detumble_result``.

    Raises ``ValueError`` for bad input (an unknown controller, a locked or foreign ``out``,
    a controller the scenario cannot support), ``OSError`` when files cannot be written.
    """
    sc = scenario_or_path if isinstance(scenario_or_path, Scenario) else load_scenario(scenario_or_path)
    out_arg = None if out is None else os.fspath(out)
    summary, ts, diag, out_dir, err = _detumble.run(sc._raw, controller, out_arg, allow_large)
    result = Result(summary, ts, diag, None if out_dir is None else pathlib.Path(out_dir))
    if err is not None:
        try:
            err.detumble_result = result  # type: ignore[attr-defined]
        except (AttributeError, TypeError):  # pragma: no cover - exceptions with __slots__
            pass
        raise err
    return result


def sweep(
    campaign_path: PathLike,
    jobs: Optional[int] = None,
    *,
    controller: Optional[str] = None,
    out: Optional[PathLike] = None,
    keep_timeseries: bool = False,
    allow_large: bool = False,
) -> Dict[str, np.ndarray]:
    """Runs a campaign file, exactly as ``detumble sweep``: every run realised and validated
    before the first starts, then the runs in parallel on ``jobs`` threads (None: every core),
    in Rust with the GIL released. Returns the results table: column name -> 1-D numpy array,
    the columns and rows of ``results.csv`` (``index``, ``seed``, every varied key under its
    dotted path, ``outcome``, ``reason``, ``success``, ``spin_ratio``, ...,
    ``wall_time_s``), one row per run by index.

    Column types are those of ``campaign.json``: ``int64``, ``float64`` (NaN for an empty
    cell: not applicable), ``bool``, ``str`` (``""`` for an empty cell). An ``int64`` or
    ``bool`` column with empty cells (the measures of a run that failed with outcome
    ``error``) is a ``numpy.ma.MaskedArray`` masking them. ``pandas.DataFrame(table)`` makes
    a data frame of it.

    ``controller``: a built-in controller's name for every run (the CLI's ``--controller``);
    None: each run's scenario's. ``out``: a directory that receives the files of
    ``detumble sweep --out`` (``results.csv``, ``campaign.json``, ``summary.txt``,
    ``plots/``; not ``results.parquet``, which the wheel leaves out to build faster:
    ``pandas.DataFrame(table).to_parquet(...)``), claimed like ``run``'s ``out``, so
    ``detumble merge`` joins it with the CLI's shards. ``keep_timeseries`` (needs ``out``):
    each run's files under ``out/runs/K/``, refused over 2 GB of CSV unless ``allow_large``
    (the CLI's ``--allow-large``).

    A failing or invalid run is a row (its ``outcome`` and ``reason``), never an exception
    (where the CLI exits 3 or 4 after writing the rows, the ``outcome`` column says it).
    Bad campaign input (a missing file, an unknown key path, a distribution outside a key's
    range, ``jobs < 1``) raises ``ValueError`` (``FileNotFoundError``) naming the file and
    the key, before any run. Ctrl-C stops the runs under way and starts no new one; the rows
    of the runs done are kept (and written with ``out``), and ``KeyboardInterrupt`` is
    raised with that partial table as ``exc.detumble_result``.
    """
    out_arg = None if out is None else os.fspath(out)
    table, _interrupted, err = _detumble.sweep(
        os.fspath(campaign_path), jobs, controller, out_arg, keep_timeseries, allow_large
    )
    if err is not None:
        try:
            err.detumble_result = table  # type: ignore[attr-defined]
        except (AttributeError, TypeError):  # pragma: no cover - exceptions with __slots__
            pass
        raise err
    return table


def read_results(campaign_dir: PathLike) -> Dict[str, np.ndarray]:
    """The results table of a campaign directory written by ``detumble sweep --out``,
    ``detumble merge`` or :func:`sweep` with ``out=`` (its ``campaign.json`` and
    ``results.csv``, read as ``detumble merge`` reads them): the columns and types
    :func:`sweep` returns. ``FileNotFoundError`` when a file is missing, ``ValueError``
    naming the file when it is not a campaign's."""
    return _detumble.read_results(os.fspath(campaign_dir))
