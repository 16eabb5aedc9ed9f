"""psofnn: jitter-suppressed trajectory planning and tracking for medical manipulators."""
import logging

# The package logs through "psofnn.*" and leaves the handlers to the application (`psofnn --log-level`).
logging.getLogger(__name__).addHandler(logging.NullHandler())
from ._core import __version__, MAX_DOF, Robot, ModelWarning, PlanWarning  # noqa: F401
from ._core import (  # noqa: F401
    Trajectory, QuinticTrajectory, BSplineTrajectory, SCurveTrajectory, ShapedTrajectory,
    LimitViolation, check_limits,
)
from ._core import (  # noqa: F401
    Plant, PlantStatus, Controller, Pid, ComputedTorque, FnnController, ControlLoop, LoopStatus, LoopLog,
    FaultCode, evaluate, LoopOptions, PlantOptions, SensorOptions, DisturbanceOptions, SafetyOptions,
    PidOptions, ComputedTorqueOptions, FnnControllerOptions, FnnNetworkOptions, Metrics, EncoderFilter,
    serve_robot,
)
from ._core import (  # noqa: F401
    FuzzyNeuralNetwork, LearningRule, AdaptivePso, PsoResult, PsoProgress, BenchmarkFunction, benchmarks,
)
from .pso import TqdmProgress  # noqa: F401
from ._core import (  # noqa: F401
    Planner, PlannerOptions, Plan, CostWeights, CostBreakdown, RobustnessReport, RobustnessSummary, CaseResult,
    RUN_ON,
)
from ._core import (  # noqa: F401
    Move, ScenarioFamily, ScenarioPerturbation, held_out_cases, held_out_moves, load_perturbations,
    parse_perturbations, perturbations_to_yaml,
)
from .planner import PAPER3_MOVE, METHODS, plan_move  # noqa: F401
from . import robots  # noqa: F401
from .engine import run_cells  # noqa: F401
from .sweeps import sweep  # noqa: F401

__all__ = ["__version__", "MAX_DOF", "Robot", "robots", "ModelWarning", "PlanWarning"]
__all__ += ["Trajectory", "QuinticTrajectory", "BSplineTrajectory", "SCurveTrajectory",
            "ShapedTrajectory", "LimitViolation", "check_limits"]
__all__ += ["Plant", "PlantStatus", "Controller", "Pid", "ComputedTorque", "FnnController", "ControlLoop",
            "LoopStatus", "LoopLog", "FaultCode", "evaluate", "LoopOptions", "PlantOptions", "SensorOptions",
            "DisturbanceOptions", "SafetyOptions", "PidOptions", "ComputedTorqueOptions", "FnnControllerOptions",
            "FnnNetworkOptions", "Metrics", "EncoderFilter", "serve_robot"]
__all__ += ["FuzzyNeuralNetwork", "LearningRule", "AdaptivePso", "PsoResult", "PsoProgress", "BenchmarkFunction", "benchmarks",
            "TqdmProgress"]
__all__ += ["Planner", "PlannerOptions", "Plan", "CostWeights", "CostBreakdown", "RobustnessReport",
            "RobustnessSummary", "CaseResult", "RUN_ON", "PAPER3_MOVE", "METHODS", "plan_move"]
__all__ += ["Move", "ScenarioFamily", "ScenarioPerturbation", "held_out_cases", "held_out_moves",
            "load_perturbations", "parse_perturbations", "perturbations_to_yaml"]
__all__ += ["run_cells", "sweep"]
