"""fmpy driver for the WmrTracking FMU: simulation, Algorithm 1 gain tuning, global tuning
(multi-start and CMA-ES), robust tuning over an uncertainty set, and plots.

The FMU (built by `cargo xtask bundle`) is the model; this package only drives it, so the
Python and Rust sides always simulate the same thing. See docs/OPTIMIZER.md for the tuning
algorithm, which `wmr_fmu.optimizer` implements operation for operation.
"""

from .config import Config, load_config
from .fmu import Runner, RunResult, WmrFmu, final_metrics, locate_fmu
from .global_search import GlobalResult, GlobalSettings
from .optimizer import GridSearch, Optimizer, Outcome, Result, Settings, grid_scheme2, round_scheme2
from .robust import RobustEvaluator, RobustRun
from .scenarios import CONTROLLERS, GAIN_NAMES, PAPER_GAINS, SCENARIOS, Scenario
from .tuner import FmuEvaluator, GlobalReport, TuningReport, scenario_parameters, tune, tune_global
from .uncertainty import DEFAULT_UNCERTAINTY, Range, Uncertainty

__all__ = [
    "CONTROLLERS",
    "DEFAULT_UNCERTAINTY",
    "GAIN_NAMES",
    "PAPER_GAINS",
    "SCENARIOS",
    "Config",
    "FmuEvaluator",
    "GlobalReport",
    "GlobalResult",
    "GlobalSettings",
    "GridSearch",
    "Optimizer",
    "Outcome",
    "Range",
    "Result",
    "RobustEvaluator",
    "RobustRun",
    "RunResult",
    "Runner",
    "Scenario",
    "Settings",
    "TuningReport",
    "Uncertainty",
    "WmrFmu",
    "final_metrics",
    "grid_scheme2",
    "load_config",
    "locate_fmu",
    "round_scheme2",
    "scenario_parameters",
    "tune",
    "tune_global",
]
