"""fuzzytrack: robust trajectory-tracking control of robot manipulators, from Python.

The paper's fuzzy controller (FLC), PD, computed torque (CTC) and sliding mode (SMC) on a
digital twin of its DC-motor rig; MATLAB-compatible fuzzy inference; rigid-body dynamics of
any serial arm. Everything runs in the Rust library; results are NumPy arrays, time-major
(rows are samples, columns joints), float64, and the measures are the dicts of the command
line's ``results.json``.

>>> import fuzzytrack as ft
>>> cmp = ft.Scenario.load("paper").compare()       # fuzzytrack compare
>>> cmp["FLC"].e.shape                               # (10001, 2)
>>> ft.Flc.paper()([0.1, -0.1], [0.0, 0.0])          # the law on errors
>>> ft.Fis.from_file("fis/tipper.fis").eval([[2, 1], [4, 5]])
>>> ft.Robot.builtin("panda").crba([0.0] * 7)

Bad input raises a subclass of ``fuzzytrack.Error`` (itself a ``ValueError``) with the
command line's message.
"""

from ._fuzzytrack import (
    Comparison,
    Controller,
    Ctc,
    Error,
    Fis,
    FisError,
    Flc,
    FuzzyPd,
    ParameterError,
    Pd,
    PdGravity,
    Robot,
    RobotError,
    RunResult,
    Scenario,
    ScenarioError,
    ShapeError,
    Smc,
    Study,
    StudyError,
    StudyResult,
    __version__,
    load_study,
)

__all__ = [
    "Comparison",
    "Controller",
    "Ctc",
    "Error",
    "Fis",
    "FisError",
    "Flc",
    "FuzzyPd",
    "ParameterError",
    "Pd",
    "PdGravity",
    "Robot",
    "RobotError",
    "RunResult",
    "Scenario",
    "ScenarioError",
    "ShapeError",
    "Smc",
    "Study",
    "StudyError",
    "StudyResult",
    "__version__",
    "load_study",
]
