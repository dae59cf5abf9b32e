"""nhtrack: adaptive tracking control of differential-drive robots, from Python.

A thin layer over the C++ library (the same code the ``nhtrack`` command runs):

Run and analyse
    load(scenario, set=None, plant=None) -> Scenario
        a built-in name (scenarios()) or a YAML path, with ``--set``-style overrides.
    simulate(scenario_or_name, set=None, plant=None, trace=True) -> Result
        ``result.summary`` is the dict of summary.json, ``result.trace`` a dict of NumPy
        arrays named like trace.csv's columns, ``result.to_pandas()`` a DataFrame.
    sweep(scenario, runs=, seed=, vary={key: dist}, threads=0) -> dict of arrays
        the columns of the command's runs.csv; the GIL is released while it runs.
    plot(result) -> matplotlib Figure with the four panels of the command's figure.

Step API (your own simulator or robot loop)
    PaperVelocityController, KanayamaVelocityController, PolarVelocityController (parking) and
    HandoverVelocityController: ``compute(t, pose, velocity, ref)`` -> VelocityCommand (v*, w*,
    dv*/dt, dw*/dt); AdaptiveTorqueController: ``compute``, ``rates`` and ``clamp_to_box``;
    Reference: ``sample(t)`` for every reference type (line, circle, garage, parallel parking,
    fixed pose, piecewise, expression, samples, waypoints, maneuver); Robot: the wheel map (22)
    and the dynamics (6);
    Disturbance; Pose, Velocity, ReferenceSample; tracking_error, pose_rate, wrap_angle.
    Scenario.reference(), .velocity_controller(), .torque_controller(), .robot() and
    .disturbance() give these objects with a scenario's parameters.

Your own loop around the library's plant
    Controller(scenario, set=None): the controller a robot runs (the one simulate() runs):
    ``update(measurement)`` -> WheelTorques; ``state``, ``set_state``.
    Plant(scenario, set=None, plant=None): the sampled-data loop's plant (ideal or MuJoCo) with
    the scenario's actuators and sensing; ``step(wheels)`` -> Measurement (what the controller
    reads), ``truth`` -> PlantTruth (for judging only).
    write_run(dir, scenario, trace, plant=None): a run directory (trace.csv, summary.json) of
    such a loop's trace, for ``nhtrack replay``, ``compare`` and ``animate``.

Errors
    Bad input raises InvalidInput (a ValueError) whose message is exactly the command's.

Units are in the names (``mass_kg``, ``t_s``, ``tau_right_n_m``) or stated in the docstrings.
See docs/python.md.
"""
from __future__ import annotations

import json as _json
import os as _os
import sys as _sys
import warnings as _warnings
from dataclasses import dataclass as _dataclass
import typing as _typing
from collections.abc import Mapping as _Mapping

import numpy as _np

from . import _nhtrack
from ._nhtrack import (
    AdaptiveTorqueController,
    Disturbance,
    HandoverVelocityController,
    InvalidInput,
    KanayamaVelocityController,
    Measurement,
    PaperVelocityController,
    PlantTruth,
    PolarVelocityController,
    Pose,
    Reference,
    ReferenceSample,
    Robot,
    Scenario,
    TorqueOutput,
    TrackingError,
    Velocity,
    VelocityCommand,
    WheelTorques,
    have_mujoco,
    pose_rate,
    scenario_dir,
    scenarios,
    trace_columns,
    tracking_error,
    wrap_angle,
)
from ._plot import plot

# documented as part of this package (help(nhtrack)), where they are used from
for _cls in (AdaptiveTorqueController, Disturbance, HandoverVelocityController, InvalidInput,
             KanayamaVelocityController, PaperVelocityController, PolarVelocityController,
             Reference, Robot, Scenario):
    _cls.__module__ = __name__
del _cls


# what the objects without a C++ __repr__ print: their parameters, not an address
def _fields_repr(obj: object, fields: _typing.Sequence[str]) -> str:
    def show(v: object) -> str:
        return _np.array2string(v, separator=", ") if isinstance(v, _np.ndarray) else repr(v)
    return f"{type(obj).__name__}(" + ", ".join(f"{k}={show(getattr(obj, k))}" for k in fields) + ")"


for _cls in (PaperVelocityController, KanayamaVelocityController, PolarVelocityController):
    _cls.__repr__ = lambda self: (f"{type(self).__name__}("
                                  + ", ".join(f"{k}={v!r}" for k, v in self.params.items()) + ")")
HandoverVelocityController.__repr__ = lambda self: (
    f"HandoverVelocityController(primary={self.primary!r}, polar={self.polar!r}, "
    f"start_s={self.start_s!r}, end_s={self.end_s!r})")
AdaptiveTorqueController.__repr__ = lambda self: _fields_repr(
    self, ("adaptive", "num_params", "theta_hat0", "tau_m_hat0"))
Disturbance.__repr__ = lambda self: (
    f"Disturbance(tau_m(0)={_np.array2string(self.tau_m(0.0), separator=', ')}, "
    f"tau_l(0)={_np.array2string(self.tau_l(0.0), separator=', ')})")
del _cls

if _typing.TYPE_CHECKING:  # pragma: no cover
    import pandas

__all__ = [
    "AdaptiveTorqueController", "Controller", "Disturbance", "HandoverVelocityController", "InvalidInput",
    "KanayamaVelocityController", "Measurement", "Note", "PaperVelocityController", "Plant",
    "PlantTruth", "PolarVelocityController", "Pose", "Reference", "ReferenceSample", "Result",
    "Robot",
    "Scenario", "TorqueOutput", "TrackingError", "Velocity", "VelocityCommand", "WheelTorques",
    "have_mujoco", "load", "load_text", "plot", "pose_rate", "scenario_dir", "scenarios",
    "simulate", "sweep", "trace_columns", "tracking_error", "wrap_angle", "write_run",
]

__version__ = "0.1.0"

# An installed package reads its own prefix's share/nhtrack/ (built-ins and models) first.
_here = _os.path.dirname(_os.path.abspath(__file__))
if _os.path.isfile(_os.path.join(_here, "_install.py")):
    from . import _install

    _nhtrack._set_program_prefix(
        _os.path.normpath(_os.path.join(_here, _install.PREFIX_FROM_PACKAGE)))


class Note(UserWarning):
    """A note the command prints on stderr, e.g. that a MuJoCo plant runs at 1000 Hz because the
    scenario sets no control rate, or that a file in the current directory shadows a built-in."""


ScenarioLike = _typing.Union[Scenario, str, "_os.PathLike[str]"]


def _yaml_value(key: str, v: _typing.Any) -> str:
    """A Python value as the YAML text of a --set VALUE."""
    if isinstance(v, str):
        return v
    if isinstance(v, (bool, _np.bool_)):
        return "true" if v else "false"
    if isinstance(v, (int, _np.integer)):
        return str(int(v))
    if isinstance(v, (float, _np.floating)):
        return repr(float(v))
    if isinstance(v, (list, tuple, _np.ndarray)):
        return "[" + ", ".join(_yaml_value(key, x) for x in v) + "]"
    if isinstance(v, _Mapping):
        return "{" + ", ".join(f"{k}: {_yaml_value(key, x)}" for k, x in v.items()) + "}"
    raise TypeError(f"set: {key}: a {type(v).__name__} cannot be written as a YAML value "
                    "(use a number, bool, str, list or dict)")


def _sets(set: _typing.Optional[_typing.Mapping[str, _typing.Any]]) -> list:
    if set is None:
        return []
    if not isinstance(set, _Mapping):
        raise TypeError(f"set must be a dict of dotted keys, e.g. {{'robot.mass_kg': 12}}, "
                        f"not {type(set).__name__}")
    # a str holding bytes that are not UTF-8 (surrogateescape, as in os.fsdecode) goes down as
    # those bytes, so the message shows them instead of a UnicodeEncodeError
    return [_bytes(f"{k}={_yaml_value(k, v)}") for k, v in set.items()]


def _bytes(text: str) -> bytes:
    return text.encode("utf-8", "surrogateescape")


def _warn(message: str, category: type) -> None:
    """warnings.warn() attributed to the first caller outside this package."""
    frame, level = _sys._getframe(0), 1
    while frame is not None and frame.f_globals.get("__name__", "").split(".")[0] == __name__:
        frame, level = frame.f_back, level + 1
    _warnings.warn(message, category, stacklevel=level)


def _notes(notes: _typing.Sequence[str]) -> None:
    for n in notes:
        _warn(n, Note)


def load(scenario: ScenarioLike, set: _typing.Optional[_typing.Mapping[str, _typing.Any]] = None,
         plant: _typing.Optional[str] = None) -> Scenario:
    """Load a scenario as ``nhtrack run``/``show`` do.

    scenario: a built-in name (see scenarios()), the path of a YAML file, or a Scenario (to
        apply further overrides to a copy).
    set: dotted keys and values, like ``--set KEY=VALUE``: ``{"robot.mass_kg": 12,
        "torque_controller.kp": [30, 5]}``. Values are written as YAML (str values verbatim).
    plant: ``"ideal"``, ``"mujoco"`` or ``"mujoco:PATH.xml"``, like ``--plant``. A MuJoCo plant
        on a scenario without ``control.rate_hz`` runs at 1000 Hz; a Note warning says so.

    Raises InvalidInput with the command's message for a bad name, file, key or value.
    """
    sets = _sets(set)
    p = "" if plant is None else str(plant)
    if isinstance(scenario, Scenario):
        sc, notes = _nhtrack._with_overrides(scenario, sets, p)
    elif isinstance(scenario, (str, _os.PathLike)):
        sc, notes = _nhtrack._load(_os.fspath(scenario), sets, p)
    else:
        raise TypeError(f"scenario must be a built-in name, a path or a Scenario, "
                        f"not {type(scenario).__name__}")
    _notes(notes)
    return sc


def load_text(text: str, source: str = "(text)") -> Scenario:
    """A scenario from YAML text; ``source`` names it in messages."""
    return _nhtrack._load_text(_bytes(text), _bytes(source))


@_dataclass(frozen=True)
class Result:
    """One simulation.

    summary: the dict of summary.json (README, "summary.json").
    trace: dict of 1-D float64 NumPy arrays named like trace.csv's columns (units in the
        names, e.g. ``t_s``, ``x_m``, ``tau_right_n_m``; ``theta_e_rad`` wrapped to (-pi, pi];
        ``saturated`` is 1.0 or 0.0), one entry per output-grid point; None when simulated with
        ``trace=False``.
    outcome_line: the command's first line, e.g. "parallel: not converged: ...".
    scenario: the Scenario that was run.
    """

    summary: _typing.Dict[str, _typing.Any]
    trace: _typing.Optional[_typing.Dict[str, _np.ndarray]]
    outcome_line: str
    scenario: Scenario

    @property
    def outcome(self) -> str:
        """``converged``, ``not_converged``, ``collided`` or ``diverged``."""
        return self.summary["outcome"]

    def to_pandas(self) -> "pandas.DataFrame":
        """The trace as a pandas DataFrame (one column per trace.csv column)."""
        try:
            import pandas
        except ImportError as e:
            raise ImportError("Result.to_pandas() needs pandas (Debian: apt-get install "
                              "python3-pandas); result.trace is the same data as NumPy "
                              "arrays") from e
        if self.trace is None:
            raise ValueError("this result has no trace: simulate(..., trace=True) records one")
        return pandas.DataFrame(self.trace)


def simulate(scenario_or_name: ScenarioLike, set: _typing.Optional[_typing.Mapping[str, _typing.Any]] = None,
             plant: _typing.Optional[str] = None, trace: bool = True) -> Result:
    """Simulate a scenario as ``nhtrack run`` does (without writing files).

    scenario_or_name, set, plant: as for load(). trace=False keeps only the summary (faster,
    as a sweep runs). The GIL is released while the simulation runs.
    """
    if isinstance(scenario_or_name, Scenario) and not set and plant is None:
        sc = scenario_or_name
    else:
        sc = load(scenario_or_name, set, plant)
    summary_text, tr, line = _nhtrack._simulate(sc, bool(trace))
    return Result(summary=_json.loads(summary_text), trace=tr, outcome_line=line, scenario=sc)


def sweep(scenario: ScenarioLike, runs: _typing.Optional[int] = None, seed: _typing.Optional[int] = None,
          vary: _typing.Optional[_typing.Mapping[str, str]] = None, threads: int = 0,
          set: _typing.Optional[_typing.Mapping[str, _typing.Any]] = None,
          plant: _typing.Optional[str] = None
          ) -> "_typing.Union[pandas.DataFrame, _typing.Dict[str, _np.ndarray]]":
    """Many runs of a scenario with some fields drawn per run, as ``nhtrack sweep``.

    vary: ``{dotted key: distribution}``, with ``uniform(LO, HI)``, ``rel(F)`` or ``rel(50%)``,
        ``normal(MEAN, SD)`` or ``grid(V1, V2, ...)`` (README, "Sweeps").
    runs: N; may be omitted only when every distribution is a grid (then the grid size).
    seed: required when a distribution draws random values; run i draws from
        splitmix64(seed, i), so results do not depend on ``threads`` (0 = all cores).

    Returns a pandas DataFrame when pandas can be imported, else a dict of arrays, with the
    columns of the command's runs.csv and the same numbers: ``run`` (int64),
    ``seed`` (uint64), one float64 array per varied key, ``status``, ``outcome``, ``warnings``
    and ``message`` (str arrays), and the float64 metrics (``final_position_error_m``, ...;
    NaN for a run rejected as bad input, whose runs.csv fields are empty). The GIL is released
    while the runs compute. The runs stream in: no more rows are held than the columns.
    """
    base = load(scenario, set, plant)
    if vary is None:
        vary = {}
    if not isinstance(vary, _Mapping):
        raise TypeError("vary must be a dict {dotted key: distribution}, e.g. "
                        "{'robot.mass_kg': 'rel(50%)'}")
    texts = [f"{k}={v}" for k, v in vary.items()]
    cols, notes, _wall, _threads = _nhtrack._sweep(
        base, texts, 0 if runs is None else int(runs), None if seed is None else int(seed),
        int(threads))
    for n in notes:
        _warn(n, UserWarning)
    out = {k: (v if isinstance(v, _np.ndarray) else _np.array(v, dtype=str))
           for k, v in cols.items()}
    try:
        import pandas as _pd
    except ImportError:
        return out
    return _pd.DataFrame(out)


class Plant(_nhtrack.Plant):
    """The plant of the sampled-data loop with the scenario's actuators and sensing, for a
    controller of one's own (docs/python.md, "Your own loop").

    Plant(scenario, set=None, plant=None): scenario, set, plant as for load(); the scenario
    must have ``control.rate_hz`` > 0 (else InvalidInput naming it). The Plant copies it.

    ``measurement`` is what the controller reads at the current sample ``t_s`` (Measurement:
    t_s, pose, velocity, encoder_angles_rad, encoder_counts); ``step(wheels)`` applies the wheel
    torques (right, left) [N m] for one control period ``period_s`` and returns the next
    Measurement; ``truth`` is the plant's true state (PlantTruth), for judging only. The
    commands pass through the scenario's actuator (clamped to ``torque_limit_n_m``, quantised,
    delayed by control.latency_s, lagged, opposed by wheel friction) as in simulate().
    """

    def __init__(self, scenario: ScenarioLike, set: _typing.Optional[_typing.Mapping[str, _typing.Any]] = None,
                 plant: _typing.Optional[str] = None) -> None:
        if isinstance(scenario, Scenario) and not set and plant is None:
            sc = scenario
        else:
            sc = load(scenario, set, plant)
        super().__init__(sc)


class Controller(_nhtrack._Controller):
    """The controller a robot's loop calls once per control period: nhtrack::Controller, the
    same object that simulate()'s sampled-data loop runs (docs/deploy.md).

    Controller(scenario, set=None, plant=None, plant_torque_limit_n_m=inf): scenario, set,
    plant as for load(); the scenario must have ``control.rate_hz`` > 0. It holds the velocity
    law, the torque law (18)-(20) with every option of the scenario (robust laws, wheel
    friction, bounded commands, q = 1 to 4), the estimator's exact hold over the measured
    period, the regressor low-pass, the limits with frozen adaptation, the projection and the
    torque quantisation. plant_torque_limit_n_m: the plant's own limit (``Plant.torque_limit_n_m``
    for a MuJoCo model's ctrlrange); the controller saturates at the smaller of it and
    actuator_limits.wheel_torque_n_m.

    ``update(measurement)`` -> WheelTorques (right, left) [N m]: a Measurement of nhtrack.Plant
    (or any object with t_s, pose and velocity). ``state`` / ``set_state(dict)`` carry the
    estimates and filters from one run to the next; ``state_text`` / ``set_state_text(text)``
    are their small file form. The GIL is released in update().
    """

    def __init__(self, scenario: ScenarioLike, set: _typing.Optional[_typing.Mapping[str, _typing.Any]] = None,
                 plant: _typing.Optional[str] = None, plant_torque_limit_n_m: float = float("inf")) -> None:
        if isinstance(scenario, Scenario) and not set and plant is None:
            sc = scenario
        else:
            sc = load(scenario, set, plant)
        super().__init__(sc, float(plant_torque_limit_n_m))


def write_run(dir: _typing.Union[str, "_os.PathLike[str]"], scenario: ScenarioLike,
              trace: _typing.Mapping[str, _typing.Any], plant: _typing.Optional[Plant] = None) -> None:
    """Write one's own loop's trace as a run directory: ``dir/trace.csv`` and
    ``dir/summary.json`` (the library's summary and outcome, judged on the true pose), so that
    ``nhtrack replay DIR``, ``nhtrack compare DIR ...`` and ``nhtrack animate DIR`` work on it.

    trace: a dict (or DataFrame) of 1-D arrays named like trace.csv's columns, one entry per
        recorded sample, t_s increasing. Required: t_s, x_m, y_m, theta_rad (the TRUE pose),
        v_m_per_s, w_rad_per_s, tau_right_n_m, tau_left_n_m. Computed from the scenario when
        absent: the reference and error columns, tau_bar_1_n, tau_bar_2_n_m ((22) from the
        wheel torques), tau_d_1_n, tau_d_2_n_m. Written as 0 when absent: v_star_m_per_s,
        w_star_rad_per_s, the estimates (M_hat_kg, ..., tau_m_hat_2), saturated.
        x_believed_m, y_believed_m, theta_believed_rad (all three or none): the pose the
        controller read; the replay draws it as the "believed" ghost.
    plant: the Plant that ran, for summary.json's plant entries (else the scenario's robot).

    Bad input (a missing or unknown column, rows of different lengths, t_s not increasing, an
    unwritable dir) raises InvalidInput naming the field; nothing is written then.
    """
    sc = scenario if isinstance(scenario, Scenario) else load(scenario)
    if not isinstance(trace, _Mapping) and hasattr(trace, "to_dict"):  # a pandas DataFrame
        trace = {k: _np.asarray(trace[k]) for k in trace.columns}
    if not isinstance(trace, _Mapping):
        raise TypeError(f"trace must be a dict of columns, not {type(trace).__name__}")
    _nhtrack._write_run(_os.fspath(dir), sc, dict(trace), plant)
