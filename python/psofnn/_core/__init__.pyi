"""
psofnn core: robot model, dynamics, fuzzy neural network, adaptive PSO, control loop
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import os
import typing
from . import benchmarks
__all__: list[str] = ['AdaptivePso', 'BSplineTrajectory', 'BenchmarkFunction', 'CaseResult', 'ComputedTorque', 'ComputedTorqueOptions', 'ControlLoop', 'Controller', 'CostBreakdown', 'CostWeights', 'DisturbanceOptions', 'EncoderFilter', 'FaultCode', 'FnnController', 'FnnControllerOptions', 'FnnNetworkOptions', 'FuzzyNeuralNetwork', 'LearningRule', 'LimitViolation', 'LoopLog', 'LoopOptions', 'LoopStatus', 'MAX_DOF', 'METHODS', 'Metrics', 'ModelWarning', 'Move', 'Pid', 'PidOptions', 'Plan', 'PlanWarning', 'Planner', 'PlannerOptions', 'Plant', 'PlantOptions', 'PlantStatus', 'PsoProgress', 'PsoResult', 'QuinticTrajectory', 'RUN_ON', 'Robot', 'RobustnessReport', 'RobustnessSummary', 'SCurveTrajectory', 'SafetyOptions', 'ScenarioFamily', 'ScenarioPerturbation', 'SensorOptions', 'ShapedTrajectory', 'Trajectory', 'benchmarks', 'check_limits', 'evaluate', 'held_out_cases', 'held_out_moves', 'load_perturbations', 'parse_perturbations', 'perturbations_to_yaml', 'serve_robot']
class PlanWarning(UserWarning):
    """
    A plan came back, with something its user should know.
    """
class ModelWarning(UserWarning):
    """
    A robot was built, with something left out.
    """
class LearningRule:
    """
    What keeps online learning bounded: leakage (sigma-modification towards the parameters last set),
    a normalized rate (step rate / (1 + |g|^2)) and a dead zone on the output error. Keywords set the
    fields, e.g. LearningRule(leakage=0.01, normalized=True, dead_zone=0.0).
    """
    normalized: bool
    def __init__(self, leakage: typing.SupportsFloat | typing.SupportsIndex = 0.0, normalized: bool = False, dead_zone: typing.SupportsFloat | typing.SupportsIndex = 0.0, memberships: bool = True) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def dead_zone(self) -> float:
        ...
    @dead_zone.setter
    def dead_zone(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def leakage(self) -> float:
        ...
    @leakage.setter
    def leakage(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def memberships(self) -> bool:
        """
        steps move centres and widths too
        """
    @memberships.setter
    def memberships(self, arg0: bool) -> None:
        ...
class FuzzyNeuralNetwork:
    """
    The paper's five-layer fuzzy neural network: N inputs, M rules, K outputs.
    
    y_k(x) = sum_j w_jk O_j(x), O_j the normalized product of Gaussian memberships
    exp(-((x_i - a_ij) / sigma_ij)^2). Parameters are one flat array: centres (N x M, rule-major),
    widths (same layout), weights (M x K, rule-major).
    """
    learning_rule: LearningRule
    @staticmethod
    def from_yaml(text: str) -> FuzzyNeuralNetwork:
        ...
    def __call__(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        y(x) for a 1-D input, or a k x outputs array for a k x inputs batch.
        """
    def __copy__(self) -> FuzzyNeuralNetwork:
        ...
    def __deepcopy__(self, memo: dict) -> FuzzyNeuralNetwork:
        ...
    def __init__(self, inputs: typing.SupportsInt | typing.SupportsIndex, rules: typing.SupportsInt | typing.SupportsIndex, outputs: typing.SupportsInt | typing.SupportsIndex, seed: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def gradient(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], target: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        dE/dp of E = 1/2 |y(x) - target|^2, in the layout of parameters.
        """
    def initialize_from_ranges(self, lower: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], upper: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> None:
        ...
    def set_learning_bounds(self, lower: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], upper: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> None:
        """
        box every training step projects the parameters onto
        """
    def set_parameters(self, p: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> None:
        ...
    def to_yaml(self) -> str:
        ...
    def train_step(self, x: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], target: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], learning_rate: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        One gradient-descent step; returns E before the step.
        """
    def train_with_output_error(self, x: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], output_error: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], learning_rate: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        A step with dE/dy given directly (feedback-error learning).
        """
    @property
    def centres(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        Centres a_ij, inputs x rules.
        """
    @property
    def inputs(self) -> int:
        ...
    @property
    def learning_lower(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def learning_upper(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def outputs(self) -> int:
        ...
    @property
    def parameter_count(self) -> int:
        ...
    @property
    def parameters(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Flat parameters (a copy): centres, widths, weights.
        """
    @property
    def rules(self) -> int:
        ...
    @property
    def seed(self) -> int:
        ...
    @property
    def weights(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        Weights w_jk, outputs x rules.
        """
    @property
    def width_floor(self) -> float:
        ...
    @width_floor.setter
    def width_floor(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def widths(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        Widths sigma_ij, inputs x rules.
        """
class BenchmarkFunction:
    """
    A built-in test function evaluated in C++ (in parallel, without the GIL, when given to
    AdaptivePso.minimize). Minimum 0 at its textbook minimum (the origin; Rosenbrock and Levy: ones;
    Schwefel: 420.97...), or, with a shift and/or an orthogonal rotation, at x = shift (the textbook
    function at rotation @ (x - shift) + its minimum). BenchmarkFunction.shifted_rotated(name,
    dimension, seed) draws both from a seed.
    """
    names: typing.ClassVar[list] = ['sphere', 'rosenbrock', 'rastrigin', 'ackley', 'griewank', 'ellipsoid', 'schwefel', 'levy']
    @staticmethod
    def shifted_rotated(name: str, dimension: typing.SupportsInt | typing.SupportsIndex, seed: typing.SupportsInt | typing.SupportsIndex) -> BenchmarkFunction:
        """
        Instance `seed`: shift uniform in the central 80 % of the domain, rotation uniform over the orthogonal matrices.
        """
    def __call__(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
        """
        f(x) for a point, or the k costs of a k x d array.
        """
    def __init__(self, name: str, shift: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None = None, rotation: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"] | None = None) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def shifted(self, shift: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> BenchmarkFunction:
        """
        The same function with its minimum moved to shift.
        """
    @property
    def domain(self) -> tuple[float, float]:
        """
        The usual (lower, upper) per coordinate.
        """
    @property
    def name(self) -> str:
        ...
    @property
    def rotation(self) -> typing.Any:
        ...
    @property
    def shift(self) -> typing.Any:
        ...
class PsoProgress:
    """
    What a minimize callback sees after each iteration.
    """
    def __repr__(self) -> str:
        ...
    @property
    def best(self) -> float:
        ...
    @property
    def evaluations(self) -> int:
        ...
    @property
    def iteration(self) -> int:
        ...
    @property
    def mean(self) -> float:
        ...
class PsoResult:
    def __repr__(self) -> str:
        ...
    @property
    def converged_iteration(self) -> int:
        """
        first iteration (1-based) whose best is within 1 % of the final best
        """
    @property
    def evaluations(self) -> int:
        """
        objective calls made
        """
    @property
    def f(self) -> float:
        ...
    @property
    def history(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        best cost after each iteration
        """
    @property
    def iterations(self) -> int:
        """
        iterations done
        """
    @property
    def nan_evaluations(self) -> int:
        ...
    @property
    def parallel_iterations(self) -> int:
        """
        iterations whose evaluations ran on more than one thread
        """
    @property
    def stop(self) -> str:
        """
        why the run ended: iterations, target, stall or callback
        """
    @property
    def stopped_by_callback(self) -> bool:
        ...
    @property
    def x(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class AdaptivePso:
    """
    The paper's adaptive-inertia particle swarm optimizer over the box [lower, upper].
    
    minimize(f) accepts a pf.benchmarks function (evaluated in C++ on `threads` OpenMP threads without
    the GIL), a batch callable (k x d positions -> k costs, one call per iteration; the default), or,
    with batch=False, a callable of one point. callback(progress) runs after every iteration; returning
    False stops the run with the best so far. Exceptions from f or the callback, and Ctrl-C, stop the
    run and reach the caller.
    """
    def __init__(self, lower: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], upper: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], particles: typing.SupportsInt | typing.SupportsIndex = 30, iterations: typing.SupportsInt | typing.SupportsIndex = 1500, inertia: str = 'linear', w_max: typing.SupportsFloat | typing.SupportsIndex = 0.9, w_min: typing.SupportsFloat | typing.SupportsIndex = 0.4, c1: typing.SupportsFloat | typing.SupportsIndex = 1.49618, c2: typing.SupportsFloat | typing.SupportsIndex = 1.49618, seed: typing.SupportsInt | typing.SupportsIndex = 0, threads: typing.SupportsInt | typing.SupportsIndex = 1, target: typing.SupportsFloat | typing.SupportsIndex | None = None, velocity_clamp: typing.SupportsFloat | typing.SupportsIndex = 0.5, bounds: str = 'clamp', stall_iterations: typing.SupportsInt | typing.SupportsIndex = 0, stall_tolerance: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def clear_initial_guess(self) -> None:
        ...
    def minimize(self, f: typing.Any, *, batch: bool = True, callback: typing.Any = None) -> PsoResult:
        ...
    def set_initial_guess(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    @property
    def dimension(self) -> int:
        ...
    @property
    def lower(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def max_workers(self) -> int:
        ...
    @property
    def upper(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class Robot:
    """
    A serial manipulator: geometry (a KDL chain), link inertias, joint limits and optional joint
    flexibility, with kinematics (KDL) and dynamics (RNEA/CRBA) queries. Immutable; build it with
    Robot.from_yaml, Robot.from_dict, Robot.from_urdf or a preset from psofnn.robots. Every query takes
    one state (1-D arrays) or a batch (k x dof arrays, one state per row) and returns numpy arrays.
    """
    @staticmethod
    def from_dict(d: dict) -> Robot:
        """
        Robot from a dict with the robot file's keys (lists or numpy arrays).
        """
    @staticmethod
    def from_urdf(path: str | os.PathLike | str | bytes, base: str, tip: str, **kwargs) -> Robot:
        """
        Chain from link `base` to link `tip` of a URDF file; fixed joints are merged into their parent. Links branching off the chain are left out with their mass, with a ModelWarning naming them. Keywords overlay what the URDF lacks, as with_flexibility and with_limits take them: stiffness, damping, rotor_inertia, q_min, q_max, qd_max, qdd_max, jerk_max, tau_max.
        """
    @staticmethod
    def from_urdf_string(xml: str, base: str, tip: str) -> Robot:
        ...
    @staticmethod
    def from_yaml(path: str | os.PathLike | str | bytes) -> Robot:
        """
        Robot file (YAML: DH rows, joint frames or a URDF reference with overlays; docs/file-formats.md). A URDF it refers to is found relative to the file.
        """
    @staticmethod
    def from_yaml_string(text: str) -> Robot:
        """
        Robot file content as a YAML string (a URDF reference relative to the working directory).
        """
    def __repr__(self) -> str:
        ...
    def describe(self) -> str:
        ...
    def fk(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        Tool pose in the base frame: 4x4 (or k x 4 x 4).
        """
    def forward_dynamics(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], qd: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], tau: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        qdd = M^-1 (tau - C qd - g) [rad/s^2].
        """
    def gravity_torques(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        g(q) [N m].
        """
    def ik(self, pose: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"], q_init: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], position_only: typing.Any = None, max_attempts: typing.SupportsInt | typing.SupportsIndex = 20, seed: typing.SupportsInt | typing.SupportsIndex = 0) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Joint values (within the limits) placing the tool at `pose` (4x4). position_only defaults to dof < 6. Raises RuntimeError when no solution is found after max_attempts seeded restarts; Ctrl-C stops the search between two attempts (KeyboardInterrupt).
        """
    def inverse_dynamics(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], qd: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], qdd: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        tau = M(q) qdd + C(q, qd) qd + g(q) (RNEA) [N m].
        """
    def jacobian(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        Geometric Jacobian of the tool point in the base frame, rows (v; omega): 6 x dof.
        """
    def kinetic_energy(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], qd: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> float:
        """
        1/2 qd' M(q) qd [J].
        """
    def link_pose(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], i: typing.SupportsInt | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        """
        Pose of link frame i (0 = base, dof = last link) in the base frame.
        """
    def link_positions(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        Origins of link frames 1..dof (the distal link ends) in the base frame: dof x 3 [m].
        """
    def mass_matrix(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        Joint-space mass matrix M(q) (CRBA): dof x dof [kg m^2].
        """
    def nonlinear_effects(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], qd: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        C(q, qd) qd + g(q) [N m].
        """
    def potential_energy(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> float:
        """
        Gravitational potential energy, zero at the base [J].
        """
    def rigid(self) -> Robot:
        """
        A copy without joint flexibility.
        """
    def to_yaml(self) -> str:
        """
        Robot file text that from_yaml_string reads back to the same robot, bit for bit (DH rows for a DH robot, joint frames for any other).
        """
    def with_flexibility(self, **kwargs) -> Robot:
        """
        A copy with joint flexibility replaced: stiffness [N m/rad], damping [N m s/rad], rotor_inertia [kg m^2], each a number for every joint or one value per joint (absent: the robot's). A stiffness of 0 makes a joint rigid; a flexible joint needs a rotor inertia > 0.
        """
    def with_limits(self, **kwargs) -> Robot:
        """
        A copy with joint limits replaced: q_min, q_max, qd_max, qdd_max, jerk_max, tau_max, each a number for every joint or one value per joint (absent: the robot's; inf: unlimited).
        """
    def with_payload(self, mass: typing.SupportsFloat | typing.SupportsIndex) -> Robot:
        """
        A copy with a point mass [kg] at the tool point.
        """
    @property
    def dof(self) -> int:
        """
        Number of joints.
        """
    @property
    def flexibility(self) -> dict:
        """
        Per-joint stiffness [N m/rad], damping [N m s/rad], rotor_inertia [kg m^2].
        """
    @property
    def gravity(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Gravity in the base frame [m/s^2].
        """
    @property
    def is_flexible(self) -> bool:
        ...
    @property
    def limits(self) -> dict:
        """
        Per-joint limits: dict of arrays q_min, q_max, qd_max, qdd_max, jerk_max, tau_max.
        """
    @property
    def link_names(self) -> list[str]:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def tool(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Tool point in the last link frame [m].
        """
class Trajectory:
    """
    Joint-space reference; holds the start before t = 0 and the goal after its duration.
    """
    def clone(self) -> Trajectory:
        """
        Independent copy.
        """
    def sample(self, t: typing.SupportsFloat | typing.SupportsIndex) -> dict:
        """
        Sample at time t [s]: dict of q, qd, qdd, jerk, snap arrays (length dof).
        """
    def sample_many(self, times: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> dict:
        """
        Sample at each of k times [s]: dict of q, qd, qdd, jerk, snap arrays (k x dof).
        """
    @property
    def dof(self) -> int:
        ...
    @property
    def duration(self) -> float:
        """
        Move duration [s].
        """
class QuinticTrajectory(Trajectory):
    """
    Quintic rest-to-rest move per joint.
    """
    def __init__(self, q0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], qf: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], duration: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def __repr__(self) -> str:
        ...
class BSplineTrajectory(Trajectory):
    """
    Clamped quintic B-spline per joint: fixed ends at rest, k x dof free interior control points.
    """
    @staticmethod
    def quintic_interior(q0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], qf: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], count: typing.SupportsInt | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        The count x dof interior control points that reproduce the quintic move.
        """
    def __init__(self, q0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], qf: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], duration: typing.SupportsFloat | typing.SupportsIndex, interior: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def set_interior(self, points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        """
        Replaces the interior control points (same k x dof shape).
        """
    @property
    def interior(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        Interior control points, k x dof [rad or m].
        """
    @property
    def interior_count(self) -> int:
        ...
class SCurveTrajectory(Trajectory):
    """
    Jerk-limited (double-S) rest-to-rest move, joints synchronized; minimum time unless a longer duration is given.
    """
    def __init__(self, q0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], qf: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], qd_max: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], qdd_max: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], jerk_max: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], duration: typing.SupportsFloat | typing.SupportsIndex | None = None) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def minimum_duration(self) -> float:
        """
        Shortest duration the limits allow [s].
        """
class ShapedTrajectory(Trajectory):
    """
    Input shaping of a base trajectory for one mode (frequency, damping): shaper 'zvd' or 'ei' (extra-insensitive, 5 % vibration at the design frequency, at most 5 % over about 0.8 to 1.2 times it).
    """
    def __init__(self, base: Trajectory, frequency_hz: typing.SupportsFloat | typing.SupportsIndex, damping_ratio: typing.SupportsFloat | typing.SupportsIndex, shaper: str = 'zvd') -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def amplitudes(self) -> typing.Annotated[list[float], "FixedSize(3)"]:
        """
        Impulse amplitudes (sum 1).
        """
    @property
    def depth(self) -> int:
        """
        shapers in this reference, itself included (at most 4)
        """
    @property
    def impulse_times(self) -> typing.Annotated[list[float], "FixedSize(3)"]:
        """
        Impulse times [s].
        """
    @property
    def shaper(self) -> str:
        ...
class LimitViolation:
    """
    A joint limit a trajectory exceeds.
    """
    def __repr__(self) -> str:
        ...
    @property
    def joint(self) -> int:
        """
        Joint index (0-based).
        """
    @property
    def limit(self) -> float:
        """
        The bound it crosses (signed).
        """
    @property
    def quantity(self) -> str:
        """
        'q', 'qd', 'qdd' or 'jerk'.
        """
    @property
    def time(self) -> float:
        """
        First sample time beyond the limit [s].
        """
    @property
    def value(self) -> float:
        """
        Sampled value there.
        """
class Metrics:
    """
    Every docs/design.md §6 metric of one run (lengths in mm, times in s).
    """
    def __repr__(self) -> str:
        ...
    def to_dict(self) -> dict:
        """
        {name: value} of every metric (arrays as copies).
        """
    @property
    def drift_mm(self) -> typing.Any:
        """
        largest slow creep of the tool in the hold window [mm]
        """
    @property
    def hold_samples(self) -> typing.Any:
        """
        rows in the hold window
        """
    @property
    def jitter_peak_mm(self) -> typing.Any:
        """
        peak hold-window vibration [mm]; inf when the hold is empty
        """
    @property
    def jitter_rms_mm(self) -> typing.Any:
        """
        RMS hold-window vibration [mm]
        """
    @property
    def link_peak_mm(self) -> typing.Any:
        """
        peak end displacement error of each link [mm]
        """
    @property
    def link_rms_mm(self) -> typing.Any:
        """
        RMS end displacement error of each link [mm]
        """
    @property
    def oscillation_pp_mm(self) -> typing.Any:
        """
        peak-to-peak vibration in the hold's first 0.5 s [mm]
        """
    @property
    def peak_error(self) -> typing.Any:
        """
        peak |q_ref - q| per joint [rad]
        """
    @property
    def rms_error(self) -> typing.Any:
        """
        RMS of q_ref - q per joint [rad]
        """
    @property
    def samples(self) -> typing.Any:
        """
        rows evaluated
        """
    @property
    def settled(self) -> typing.Any:
        """
        the tool stayed in the settling band until the end
        """
    @property
    def settling_time(self) -> typing.Any:
        """
        after hold_start [s]; inf when not settled
        """
    @property
    def static_error_mm(self) -> typing.Any:
        """
        the trend's final offset from the goal [mm]
        """
    @property
    def tool_peak_mm(self) -> typing.Any:
        """
        peak tool displacement error [mm]
        """
    @property
    def tool_rms_mm(self) -> typing.Any:
        """
        RMS tool displacement error [mm]
        """
    @property
    def torque_peak(self) -> typing.Any:
        """
        peak |tau| per joint [N m]
        """
    @property
    def torque_rate_mean(self) -> typing.Any:
        """
        mean |d tau / dt| per joint [N m/s]
        """
class PidOptions:
    """
    The PID's gains and options.
    """
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def derivative_cutoff_hz(self) -> float:
        """
        filter on the error derivative [Hz]
        """
    @derivative_cutoff_hz.setter
    def derivative_cutoff_hz(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def flatness_feedforward(self) -> bool:
        """
        feed the reference's inverse dynamics through the spring
        """
    @flatness_feedforward.setter
    def flatness_feedforward(self, arg1: bool) -> None:
        ...
    @property
    def gravity_feedforward(self) -> bool:
        """
        add g_nom(q_ref) and its spring deflection
        """
    @gravity_feedforward.setter
    def gravity_feedforward(self, arg1: bool) -> None:
        ...
    @property
    def kd(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] | None:
        """
        motor-side derivative gain [N m s/rad]
        """
    @kd.setter
    def kd(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None) -> None:
        ...
    @property
    def ki(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] | None:
        """
        integral gain on the link-side error [N m/(rad s)]
        """
    @ki.setter
    def ki(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None) -> None:
        ...
    @property
    def kp(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] | None:
        """
        motor-side proportional gain [N m/rad]
        """
    @kp.setter
    def kp(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None) -> None:
        ...
    @property
    def link_kd(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] | None:
        """
        link-side derivative gain [N m s/rad]; given with link_kp
        """
    @link_kd.setter
    def link_kd(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None) -> None:
        ...
    @property
    def link_kp(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] | None:
        """
        link-side proportional gain [N m/rad]; None: no link-side PD
        """
    @link_kp.setter
    def link_kp(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None) -> None:
        ...
    @property
    def payload_estimate(self) -> bool:
        """
        estimate a tool payload online for the feed-forward
        """
    @payload_estimate.setter
    def payload_estimate(self, arg1: bool) -> None:
        ...
    @property
    def payload_max(self) -> float:
        """
        the payload estimate's upper bound [kg]
        """
    @payload_max.setter
    def payload_max(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def payload_rate(self) -> float:
        """
        the payload estimator's bandwidth [1/s]
        """
    @payload_rate.setter
    def payload_rate(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def torque_kd(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] | None:
        """
        joint-torque rate feedback gain [s]; given with torque_kp
        """
    @torque_kd.setter
    def torque_kd(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None) -> None:
        ...
    @property
    def torque_kp(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] | None:
        """
        joint-torque feedback gain [-]; None: none
        """
    @torque_kp.setter
    def torque_kp(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None) -> None:
        ...
class ComputedTorqueOptions:
    """
    The computed torque's gains.
    """
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def kd(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] | None:
        """
        outer-loop damping [1/s]
        """
    @kd.setter
    def kd(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None) -> None:
        ...
    @property
    def kp(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] | None:
        """
        outer-loop stiffness [1/s^2]
        """
    @kp.setter
    def kp(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None) -> None:
        ...
    @property
    def motor_kd(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] | None:
        """
        motor-side PD of flexible joints [N m s/rad]
        """
    @motor_kd.setter
    def motor_kd(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None) -> None:
        ...
    @property
    def motor_kp(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] | None:
        """
        motor-side PD of flexible joints [N m/rad]
        """
    @motor_kp.setter
    def motor_kp(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None) -> None:
        ...
class FnnControllerOptions:
    """
    The FNN controller's gains and learning.
    """
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def flatness_feedforward(self) -> bool:
        """
        feed the reference's inverse dynamics through the spring
        """
    @flatness_feedforward.setter
    def flatness_feedforward(self, arg1: bool) -> None:
        ...
    @property
    def gravity_feedforward(self) -> bool:
        """
        add g_nom(q_ref) and its spring deflection
        """
    @gravity_feedforward.setter
    def gravity_feedforward(self, arg1: bool) -> None:
        ...
    @property
    def kd(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] | None:
        """
        motor-side PD [N m s/rad]
        """
    @kd.setter
    def kd(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None) -> None:
        ...
    @property
    def ki(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] | None:
        """
        link-side integral gains [N m/(rad s)]; None: no integral action
        """
    @ki.setter
    def ki(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None) -> None:
        ...
    @property
    def kp(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] | None:
        """
        motor-side PD [N m/rad]
        """
    @kp.setter
    def kp(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None) -> None:
        ...
    @property
    def learning(self) -> LearningRule:
        """
        leakage, normalized rate, dead zone, memberships
        """
    @learning.setter
    def learning(self, arg0: LearningRule) -> None:
        ...
    @property
    def learning_rate(self) -> float:
        """
        feedback-error learning rate (0: none) [-]
        """
    @learning_rate.setter
    def learning_rate(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def payload_estimate(self) -> bool:
        """
        estimate a tool payload online for the feed-forward
        """
    @payload_estimate.setter
    def payload_estimate(self, arg1: bool) -> None:
        ...
    @property
    def payload_max(self) -> float:
        """
        the payload estimate's upper bound [kg]
        """
    @payload_max.setter
    def payload_max(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def payload_rate(self) -> float:
        """
        the payload estimator's bandwidth [1/s]
        """
    @payload_rate.setter
    def payload_rate(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def projection(self) -> bool:
        """
        project the learned network onto its box
        """
    @projection.setter
    def projection(self, arg0: bool) -> None:
        ...
    @property
    def projection_weight_range(self) -> float:
        """
        a learned weight stays within this x tau_max of its configured value [-]
        """
    @projection_weight_range.setter
    def projection_weight_range(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def rate_cutoff_hz(self) -> float:
        """
        first-order low-pass on the network's rate inputs (0: none) [Hz]
        """
    @rate_cutoff_hz.setter
    def rate_cutoff_hz(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def torque_kd(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] | None:
        """
        joint-torque rate feedback gain [s]; given with torque_kp
        """
    @torque_kd.setter
    def torque_kd(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None) -> None:
        ...
    @property
    def torque_kp(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] | None:
        """
        joint-torque feedback gain [-]; None: none
        """
    @torque_kp.setter
    def torque_kp(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None) -> None:
        ...
class FnnNetworkOptions:
    """
    How the FNN controller's network starts.
    """
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def error_range(self) -> float:
        """
        centres span +-error_range on the angle errors [rad]
        """
    @error_range.setter
    def error_range(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def per_joint(self) -> bool:
        """
        one network per joint (its error and rate in, its torque out); false: the paper's coupled network
        """
    @per_joint.setter
    def per_joint(self, arg0: bool) -> None:
        ...
    @property
    def rate_range(self) -> float:
        """
        and +-rate_range on the rate errors [rad/s]
        """
    @rate_range.setter
    def rate_range(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def rules(self) -> int:
        """
        fuzzy rules
        """
    @rules.setter
    def rules(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def seed(self) -> int:
        """
        the Latin hypercube's stream
        """
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class PlantOptions:
    """
    The simulated arm's payload, friction, brakes and integration.
    """
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def brake_frequency_hz(self) -> float:
        """
        an engaged brake's compliance, critically damped [Hz]
        """
    @brake_frequency_hz.setter
    def brake_frequency_hz(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def brake_torque(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] | None:
        """
        rated holding torque of each joint's brake [N m]; None: 2 tau_max
        """
    @brake_torque.setter
    def brake_torque(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None) -> None:
        ...
    @property
    def coulomb_friction(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] | None:
        """
        motor-side Coulomb friction per joint [N m]; None: none
        """
    @coulomb_friction.setter
    def coulomb_friction(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None) -> None:
        ...
    @property
    def coulomb_velocity(self) -> float:
        """
        tanh smoothing speed of the Coulomb term [rad/s]
        """
    @coulomb_velocity.setter
    def coulomb_velocity(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def payload(self) -> float:
        """
        point mass at the tool point [kg]
        """
    @payload.setter
    def payload(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def substeps(self) -> int:
        """
        RK4 steps per control period
        """
    @substeps.setter
    def substeps(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def velocity_limit(self) -> float:
        """
        |speed| beyond which the plant counts as diverged [rad/s]
        """
    @velocity_limit.setter
    def velocity_limit(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def viscous_friction(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] | None:
        """
        motor-side viscous friction per joint [N m s/rad]; None: none
        """
    @viscous_friction.setter
    def viscous_friction(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None) -> None:
        ...
class SensorOptions:
    """
    The encoders: noise, resolution, delay, speed estimates.
    """
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def delay_cycles(self) -> int:
        """
        the loop reads the samples of this many cycles before (0 to 100)
        """
    @delay_cycles.setter
    def delay_cycles(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def link_noise(self) -> float:
        """
        noise sigma of the link encoders [rad]
        """
    @link_noise.setter
    def link_noise(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def motor_noise(self) -> float:
        """
        noise sigma of the motor encoders [rad]
        """
    @motor_noise.setter
    def motor_noise(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def quantization(self) -> float:
        """
        encoder resolution [rad per count]; 0: continuous
        """
    @quantization.setter
    def quantization(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def seed(self) -> int:
        """
        noise stream
        """
    @seed.setter
    def seed(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def velocity_cutoff_hz(self) -> float:
        """
        low-pass of the speed estimates [Hz]
        """
    @velocity_cutoff_hz.setter
    def velocity_cutoff_hz(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class DisturbanceOptions:
    """
    Torques and payload changes added to the plant.
    """
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def payload_changes(self) -> list[tuple[float, float]]:
        """
        (time [s], mass [kg]): the tool payload from then on
        """
    @payload_changes.setter
    def payload_changes(self, arg1: collections.abc.Sequence[tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex]]) -> None:
        ...
    @property
    def seed(self) -> int:
        """
        noise disturbances' stream
        """
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def torques(self) -> list:
        """
        dicts with the loop config's keys (type, amplitude, frequency_hz, phase, joint, start, stop, side)
        """
    @torques.setter
    def torques(self, arg1: list) -> None:
        ...
class SafetyOptions:
    """
    What the loop watches and does after a fault.
    """
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def brake_delay(self) -> float:
        """
        the hold hands every joint to its brake after this [s]
        """
    @brake_delay.setter
    def brake_delay(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def deflection_limit(self) -> float:
        """
        implausible deflection, x tau_max / K [-]
        """
    @deflection_limit.setter
    def deflection_limit(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def hold_growth_limit(self) -> float:
        """
        a growing oscillation once the reference is at rest: the link speed's RMS over 0.5 s, x the one before [-]
        """
    @hold_growth_limit.setter
    def hold_growth_limit(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def hold_growth_time(self) -> float:
        """
        ... growing in every window this long [s]
        """
    @hold_growth_time.setter
    def hold_growth_time(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def hold_motion_limit(self) -> float:
        """
        a sustained oscillation once the reference is at rest: the link speed's RMS, x qd_max [-]
        """
    @hold_motion_limit.setter
    def hold_motion_limit(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def hold_motion_time(self) -> float:
        """
        ... in most cycles, their share low-passed over this [s]
        """
    @hold_motion_time.setter
    def hold_motion_time(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def hold_speed_limit(self) -> float:
        """
        over-speed in most cycles once the reference is at rest, x qd_max [-]
        """
    @hold_speed_limit.setter
    def hold_speed_limit(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def hold_speed_time(self) -> float:
        """
        ... low-passed over this [s]
        """
    @hold_speed_time.setter
    def hold_speed_time(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def joint_limit_margin(self) -> float:
        """
        slack beyond the joint limits [rad]
        """
    @joint_limit_margin.setter
    def joint_limit_margin(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def kd(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] | None:
        """
        hold damping per joint [N m s/rad]; None: 1
        """
    @kd.setter
    def kd(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None) -> None:
        ...
    @property
    def kp(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] | None:
        """
        hold stiffness per joint [N m/rad]; None: 20
        """
    @kp.setter
    def kp(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None) -> None:
        ...
    @property
    def mode(self) -> str:
        """
        hold or zero_torque
        """
    @mode.setter
    def mode(self, arg1: str) -> None:
        ...
    @property
    def monitor_angle(self) -> float:
        """
        the hold brakes a joint leaving its target by this [rad]
        """
    @monitor_angle.setter
    def monitor_angle(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def monitor_speed(self) -> float:
        """
        ... or moving faster than this x qd_max [-]
        """
    @monitor_speed.setter
    def monitor_speed(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def saturation_time(self) -> float:
        """
        saturation fault after this long at +-tau_max [s]
        """
    @saturation_time.setter
    def saturation_time(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def speed_limit(self) -> float:
        """
        over-speed, x qd_max [-]
        """
    @speed_limit.setter
    def speed_limit(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def stuck_time(self) -> float:
        """
        an encoder repeating its value this long is stuck [s]
        """
    @stuck_time.setter
    def stuck_time(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def stuck_torque(self) -> float:
        """
        ... while |tau| beyond gravity >= this x tau_max [-]
        """
    @stuck_torque.setter
    def stuck_torque(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def torque_tolerance(self) -> float:
        """
        slack before a command counts as beyond tau_max [-]
        """
    @torque_tolerance.setter
    def torque_tolerance(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def tracking_limit(self) -> float:
        """
        tracking error fault [rad]
        """
    @tracking_limit.setter
    def tracking_limit(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class LoopOptions:
    """
    The control loop's options, the keys of a loop config (ControlLoop takes them as dicts). Keywords set
    the attributes, e.g. LoopOptions(period=2e-3); nested options change in place (o.plant.payload = 0.2).
    """
    disturbances: DisturbanceOptions
    plant: PlantOptions
    safety: SafetyOptions
    sensors: SensorOptions
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def validate(self, dof: typing.SupportsInt | typing.SupportsIndex, prefix: str = '') -> None:
        ...
    @property
    def faults(self) -> list:
        """
        injected sensor faults: dicts with the loop config's keys (type, encoder, joint, start, stop)
        """
    @faults.setter
    def faults(self, arg1: list) -> None:
        ...
    @property
    def hold_start(self) -> float | None:
        """
        metrics' hold window start [s]; None: the reference's duration
        """
    @hold_start.setter
    def hold_start(self, arg0: typing.SupportsFloat | typing.SupportsIndex | None) -> None:
        ...
    @property
    def period(self) -> float:
        """
        control period [s]
        """
    @period.setter
    def period(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def steps(self) -> int:
        """
        log capacity (cycles)
        """
    @steps.setter
    def steps(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class PlantStatus:
    """
    Outcome of Plant.advance.
    
    Members:
    
      OK
    
      DIVERGED
    
      INVALID_INPUT
    """
    DIVERGED: typing.ClassVar[PlantStatus]
    INVALID_INPUT: typing.ClassVar[PlantStatus]
    OK: typing.ClassVar[PlantStatus]
    __members__: typing.ClassVar[dict[str, PlantStatus]]
    @typing.overload
    def __eq__(self, other: PlantStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: PlantStatus) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class Plant:
    """
    Rigid or flexible-joint (Spong) arm with friction, saturation and payload; RK4.
    """
    def __init__(self, robot: Robot, payload: typing.SupportsFloat | typing.SupportsIndex = 0.0, viscous_friction: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, coulomb_friction: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, coulomb_velocity: typing.SupportsFloat | typing.SupportsIndex = 0.001, substeps: typing.SupportsInt | typing.SupportsIndex = 1, velocity_limit: typing.SupportsFloat | typing.SupportsIndex = 1000.0) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def advance(self, tau: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], dt: typing.SupportsFloat | typing.SupportsIndex, tau_motor: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, tau_link: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None) -> PlantStatus:
        """
        Integrate over dt [s] with actuator torque tau [N m] (saturated), plus motor/link disturbances.
        """
    def energy(self) -> float:
        """
        Total mechanical energy [J].
        """
    def engage_brake(self, joint: typing.SupportsInt | typing.SupportsIndex) -> None:
        """
        Engage the joint's holding brake (until reset or set_state).
        """
    def reset(self, q0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        """
        Rest at link angles q0 [rad], springs deflected to carry gravity.
        """
    def set_state(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], qd: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], theta: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], thetad: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
    @property
    def applied_torque(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Last actuator torque after saturation [N m].
        """
    @property
    def braked(self) -> numpy.typing.NDArray[numpy.bool]:
        """
        Per joint: its brake is engaged (a copy).
        """
    @property
    def dof(self) -> int:
        ...
    @property
    def is_flexible(self) -> bool:
        ...
    @property
    def q(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Link angles [rad] (a copy).
        """
    @property
    def qd(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def theta(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def thetad(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
class Controller:
    """
    Torque controller; its tunable numbers form one flat vector.
    """
    def __repr__(self) -> str:
        ...
    def compute(self, q_ref: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], qd_ref: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], qd: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], theta: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, thetad: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, qdd_ref: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, dt: typing.SupportsFloat | typing.SupportsIndex = 0.001) -> numpy.typing.NDArray[numpy.float64]:
        """
        One torque command [N m] (theta defaults to q: a rigid arm).
        """
    def reset(self) -> None:
        ...
    def set_parameters(self, p: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    def to_yaml(self) -> str:
        """
        The `controller:` map of a loop config.
        """
    @property
    def dof(self) -> int:
        ...
    @property
    def parameter_names(self) -> list[str]:
        ...
    @property
    def parameters(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        The decision vector (a copy).
        """
class Pid(Controller):
    """
    Per-joint PID: motor-side P and D, link-side I, optional link-side PD, anti-windup.
    """
    def __init__(self, robot: Robot, kp: typing.Any, kd: typing.Any, ki: typing.Any = 0.0, derivative_cutoff_hz: typing.SupportsFloat | typing.SupportsIndex = 100.0, gravity_feedforward: bool = True, link_kp: typing.Any = None, link_kd: typing.Any = None, **kwargs) -> None:
        """
        Keywords of the motor-side law: flatness_feedforward (the reference's inverse dynamics through the spring), torque_kp [-] / torque_kd [s] (joint-torque feedback), payload_estimate, payload_rate [1/s], payload_max [kg] (an online tool payload estimate for the feed-forward).
        """
    @property
    def payload(self) -> float:
        """
        The payload estimate [kg] (0 without an estimator).
        """
class ComputedTorque(Controller):
    """
    Computed torque on the nominal model, through the motor when flexible.
    """
    def __init__(self, robot: Robot, kp: typing.Any, kd: typing.Any, motor_kp: typing.Any = None, motor_kd: typing.Any = None) -> None:
        ...
class FnnController(Controller):
    """
    Collocated PD plus the FNN's torque, learning by feedback-error learning.
    """
    def __init__(self, robot: Robot, kp: typing.Any, kd: typing.Any, learning_rate: typing.SupportsFloat | typing.SupportsIndex = 0.0, network: typing.Any = None, rules: typing.SupportsInt | typing.SupportsIndex = 15, seed: typing.SupportsInt | typing.SupportsIndex = 0, error_range: typing.SupportsFloat | typing.SupportsIndex = 0.05, rate_range: typing.SupportsFloat | typing.SupportsIndex = 0.5, per_joint: bool = False, gravity_feedforward: bool = True, learning: LearningRule | None = None, projection: bool = True, ki: typing.Any = None, rate_cutoff_hz: typing.SupportsFloat | typing.SupportsIndex = 0.0, **kwargs) -> None:
        """
        network: a FuzzyNeuralNetwork (2 dof inputs, dof outputs), a list of one per joint (2 inputs, 1 output), or None: rules, seed, error_range, rate_range and per_joint make it; learning: a LearningRule (None: the default robust rule); projection: keep the learned network in its box; ki: link-side integral gains [N m/(rad s)] (None: no integral action); rate_cutoff_hz: a first-order low-pass on the network's rate inputs [Hz] (0: none). Keywords of the motor-side law: flatness_feedforward (the reference's inverse dynamics through the spring), torque_kp [-] / torque_kd [s] (joint-torque feedback), payload_estimate, payload_rate [1/s], payload_max [kg] (an online tool payload estimate for the feed-forward).
        """
    @property
    def fnn_torque(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The network's last output [N m].
        """
    @property
    def network_parameters(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        The live (learned) networks' parameters, in the layout of parameters' network part.
        """
    @property
    def networks(self) -> list[FuzzyNeuralNetwork]:
        """
        Copies of the live networks: one coupled network, or one per joint.
        """
    @property
    def payload(self) -> float:
        """
        The payload estimate [kg] (0 without an estimator).
        """
class FaultCode:
    """
    Faults the loop detects (bits of LoopLog.faults).
    
    Members:
    
      NONE
    
      SENSOR_NAN
    
      SENSOR_MISSING
    
      CONTROLLER_NAN
    
      CONTROLLER_LIMIT
    
      PLANT_DIVERGED
    
      JOINT_LIMIT
    
      SENSOR_STUCK
    
      SENSOR_IMPLAUSIBLE
    
      OVER_SPEED
    
      TRACKING_ERROR
    
      SATURATION
    
      HARDWARE_LOST
    """
    CONTROLLER_LIMIT: typing.ClassVar[FaultCode]
    CONTROLLER_NAN: typing.ClassVar[FaultCode]
    HARDWARE_LOST: typing.ClassVar[FaultCode]
    JOINT_LIMIT: typing.ClassVar[FaultCode]
    NONE: typing.ClassVar[FaultCode]
    OVER_SPEED: typing.ClassVar[FaultCode]
    PLANT_DIVERGED: typing.ClassVar[FaultCode]
    SATURATION: typing.ClassVar[FaultCode]
    SENSOR_IMPLAUSIBLE: typing.ClassVar[FaultCode]
    SENSOR_MISSING: typing.ClassVar[FaultCode]
    SENSOR_NAN: typing.ClassVar[FaultCode]
    SENSOR_STUCK: typing.ClassVar[FaultCode]
    TRACKING_ERROR: typing.ClassVar[FaultCode]
    __members__: typing.ClassVar[dict[str, FaultCode]]
    @typing.overload
    def __eq__(self, other: FaultCode) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: FaultCode) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class LoopLog:
    """
    The loop's record, one row per cycle, as numpy views.
    """
    @staticmethod
    def from_arrays(robot: Robot, q_ref: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], qd: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], tau: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], period: typing.SupportsFloat | typing.SupportsIndex, qd_ref: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, theta: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None) -> LoopLog:
        """
        A log of a run recorded elsewhere (another simulator, a robot), so that psofnn.evaluate gives its metrics: arrays of shape (cycles, dof), row k at t = k period [s]; qd_ref and theta default to zeros. The tool point and link origins come from the robot's kinematics at q. A wrong shape or a value that is not finite is a ValueError naming the array.
        """
    @staticmethod
    def from_csv(path: str | os.PathLike | str | bytes, drop_partial: bool = False) -> LoopLog:
        """
        A log read back from such a CSV file, streamed (period from t; first fault from the faults column). A last row cut short while the file was written (the writer was killed) is an error, or, with drop_partial, left out with a UserWarning saying so.
        """
    def __repr__(self) -> str:
        ...
    def to_csv(self, path: str | os.PathLike | str | bytes) -> None:
        """
        Writes the log as CSV, the columns of psofnn_rt --csv (docs/file-formats.md); numbers read back exactly.
        """
    @property
    def capacity(self) -> int:
        ...
    @property
    def dof(self) -> int:
        ...
    @property
    def fault_cycle(self) -> int:
        ...
    @property
    def faults(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
    @property
    def first_fault(self) -> FaultCode:
        ...
    @property
    def links(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        Origins of link frames 1..dof [m], shape (size, dof, 3).
        """
    @property
    def period(self) -> float:
        ...
    @property
    def q(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
    @property
    def q_ref(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
    @property
    def qd(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
    @property
    def qd_ref(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
    @property
    def size(self) -> int:
        ...
    @property
    def t(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
    @property
    def tau(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
    @property
    def theta(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
    @property
    def tool(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
class EncoderFilter:
    """
    The loop's encoder filter on its own: each cycle's link and motor encoder values become usable
    values (a NaN or missing one holds the previous reading's, flagged), repetition counts and speed
    estimates (low-passed differences at velocity_cutoff_hz), exactly as ControlLoop makes them.
    """
    def __init__(self, robot: Robot, velocity_cutoff_hz: typing.SupportsFloat | typing.SupportsIndex = 200.0, period: typing.SupportsFloat | typing.SupportsIndex = 0.001) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def read(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None, theta: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None) -> dict:
        """
        One cycle: q and theta [rad] (dof values each, NaN for a failed value, None when nothing arrived; a rigid joint's theta is not read). Returns a dict: q, qd, theta, thetad (usable values [rad] and speed estimates [rad/s]), faults (FaultCode bits: sensor_nan, sensor_missing), link_ok, motor_ok.
        """
    def reset(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], theta: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        """
        Starts afresh at link angles q and motor angles theta [rad], at rest.
        """
class LoopStatus:
    """
    Outcome of ControlLoop.step().
    
    Members:
    
      OK
    
      FAULT
    
      SAFE
    
      HALTED
    
      LOG_FULL
    """
    FAULT: typing.ClassVar[LoopStatus]
    HALTED: typing.ClassVar[LoopStatus]
    LOG_FULL: typing.ClassVar[LoopStatus]
    OK: typing.ClassVar[LoopStatus]
    SAFE: typing.ClassVar[LoopStatus]
    __members__: typing.ClassVar[dict[str, LoopStatus]]
    @typing.overload
    def __eq__(self, other: LoopStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: LoopStatus) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class ControlLoop:
    """
    Fixed-period cycle: reference -> sensors -> controller -> safety -> actuator -> plant.
    
    ControlLoop(robot, reference, controller, hardware=None, hardware_timeout=1.0, **options): options are
    the loop keys of a config file (period, steps, hold_start, plant, sensors, disturbances, faults,
    safety) as plain dicts/lists. hardware: None for the simulated world of those options; an endpoint,
    "udp:HOST:PORT" or "shm:NAME", for a robot in another process that answers the hardware packets
    (psofnn_rt --serve, or a real robot's bridge; each request waits up to hardware_timeout s for its
    reply, and one that does not come is a missing sample, or an unconfirmed command that halts the
    loop); or a Python object with
    reset(q_start) -> (q, theta), read(t) -> (q, theta), write(t, period, tau, brake) and
    state() -> (q, qd, theta), which the loop's speed filter and safety supervisor then stand in front
    of (its plant, sensor noise, faults and disturbances options are not used; sensors.velocity_cutoff_hz
    and sensors.quantization are). What it raises stops the loop in its safe state and is raised from
    the call that ran the cycle.
    """
    @staticmethod
    def from_yaml(source: typing.Any) -> ControlLoop:
        """
        A loop from a config file path or YAML text (relative robot paths from its folder).
        """
    def __init__(self, robot: Robot, reference: Trajectory, controller: Controller, *, hardware: typing.Any = None, hardware_timeout: typing.SupportsFloat | typing.SupportsIndex = 1.0, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def evaluate(self, settle_band_mm: typing.SupportsFloat | typing.SupportsIndex = 0.1, vibration_cutoff_hz: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> Metrics:
        """
        Metrics of the log so far (hold window from hold_start).
        """
    def reset(self) -> None:
        ...
    def run(self, steps: typing.SupportsInt | typing.SupportsIndex | None = None) -> LoopLog:
        """
        Runs up to `steps` cycles (default: until the log is full) and returns the log. Ctrl-C stops it
        between two cycles (KeyboardInterrupt; the log keeps the cycles run).
        """
    def step(self) -> LoopStatus:
        """
        One cycle; its status. What a Python hardware object raised in it is raised here (the loop has halted in its safe state).
        """
    @property
    def controller(self) -> Controller:
        ...
    @property
    def cycle(self) -> int:
        ...
    @property
    def dof(self) -> int:
        ...
    @property
    def halted(self) -> bool:
        """
        The plant diverged; nothing is integrated until reset().
        """
    @property
    def hold_start(self) -> float:
        ...
    @property
    def in_safe_state(self) -> bool:
        ...
    @property
    def log(self) -> LoopLog:
        ...
    @property
    def period(self) -> float:
        ...
    @property
    def plant(self) -> Plant:
        """
        The simulated arm the loop drives (its state and brakes).
        """
    @property
    def reference(self) -> Trajectory:
        ...
class Move:
    """
    A rest-to-rest joint move, e.g. Move(q_start=[0, 0.3, -0.6], q_goal=[1, 0.9, -1.2], duration=1.5).
    """
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def validate(self, robot: Robot) -> None:
        """
        raises ValueError naming the field unless the move is finite and within the robot's joint limits
        """
    @property
    def duration(self) -> float:
        """
        time from start to goal [s]
        """
    @duration.setter
    def duration(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def q_goal(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] | None:
        """
        joint positions at the goal [rad or m]
        """
    @q_goal.setter
    def q_goal(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None) -> None:
        ...
    @property
    def q_start(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] | None:
        """
        joint positions at the start [rad or m]
        """
    @q_start.setter
    def q_start(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None) -> None:
        ...
class ScenarioPerturbation:
    """
    One change of a plan's scenario; unset (None) fields keep the scenario's value. Keywords set the
    attributes, e.g. ScenarioPerturbation(name="heavy", payload=0.3, stiffness_scale=[0.8, 0.8, 0.8]).
    """
    name: str
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def validate(self, dof: typing.SupportsInt | typing.SupportsIndex, where: str = 'perturbation') -> None:
        ...
    @property
    def bump(self) -> tuple[float, float, int, float] | None:
        """
        (time after the move's end [s], duration [s], joint, amplitude [N m]) of a link-side torque pulse, or None
        """
    @bump.setter
    def bump(self, arg1: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex, typing.SupportsInt | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex] | None) -> None:
        ...
    @property
    def coulomb_friction(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] | None:
        """
        motor-side Coulomb friction [N m]
        """
    @coulomb_friction.setter
    def coulomb_friction(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None) -> None:
        ...
    @property
    def damping_scale(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] | None:
        """
        factor on each joint's spring damping
        """
    @damping_scale.setter
    def damping_scale(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None) -> None:
        ...
    @property
    def delay_cycles(self) -> int | None:
        """
        measurement delay [cycles]
        """
    @delay_cycles.setter
    def delay_cycles(self, arg0: typing.SupportsInt | typing.SupportsIndex | None) -> None:
        ...
    @property
    def encoder_counts(self) -> int | None:
        """
        encoder counts per revolution (quantization 2 pi / counts)
        """
    @encoder_counts.setter
    def encoder_counts(self, arg0: typing.SupportsInt | typing.SupportsIndex | None) -> None:
        ...
    @property
    def extra_hold(self) -> float:
        """
        added to the hold [s]
        """
    @extra_hold.setter
    def extra_hold(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def move(self) -> Move | None:
        """
        another move in place of the plan's (its reference by the plan's method), or None
        """
    @move.setter
    def move(self, arg0: Move | None) -> None:
        ...
    @property
    def noise_scale(self) -> float:
        """
        factor on the encoder noise sigma
        """
    @noise_scale.setter
    def noise_scale(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def payload(self) -> float | None:
        """
        tool payload [kg]
        """
    @payload.setter
    def payload(self, arg0: typing.SupportsFloat | typing.SupportsIndex | None) -> None:
        ...
    @property
    def payload_change(self) -> tuple[float, float] | None:
        """
        (time after the move's end [s], mass [kg]): the payload from then on (an instrument swap), or None
        """
    @payload_change.setter
    def payload_change(self, arg1: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex] | None) -> None:
        ...
    @property
    def ripple_frequency_scale(self) -> float:
        """
        factor on the ripple frequency
        """
    @ripple_frequency_scale.setter
    def ripple_frequency_scale(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def ripple_phase(self) -> float:
        """
        added to the ripple phase [rad]
        """
    @ripple_phase.setter
    def ripple_phase(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def ripple_scale(self) -> float:
        """
        factor on the ripple amplitude
        """
    @ripple_scale.setter
    def ripple_scale(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def sensor_seed(self) -> int | None:
        """
        sensor noise stream (disturbances: + 1)
        """
    @sensor_seed.setter
    def sensor_seed(self, arg0: typing.SupportsInt | typing.SupportsIndex | None) -> None:
        ...
    @property
    def stiffness_scale(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] | None:
        """
        factor on each joint's stiffness
        """
    @stiffness_scale.setter
    def stiffness_scale(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None) -> None:
        ...
    @property
    def viscous_friction(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] | None:
        """
        motor-side viscous friction [N m s/rad]
        """
    @viscous_friction.setter
    def viscous_friction(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] | None) -> None:
        ...
class CostBreakdown:
    """
    The PSO cost of one run and its weighted terms.
    """
    def __repr__(self) -> str:
        ...
    def to_dict(self) -> dict:
        ...
    @property
    def end_displacement(self) -> float:
        """
        [-]
        """
    @property
    def fault(self) -> float:
        """
        fault penalty [-]
        """
    @property
    def jitter_peak(self) -> float:
        """
        [-]
        """
    @property
    def jitter_rms(self) -> float:
        """
        [-]
        """
    @property
    def limit(self) -> float:
        """
        joint-limit penalty [-]
        """
    @property
    def saturation(self) -> float:
        """
        torque-saturation penalty [-]
        """
    @property
    def static_error(self) -> float:
        """
        [-]
        """
    @property
    def torque_smoothness(self) -> float:
        """
        [-]
        """
    @property
    def total(self) -> float:
        """
        the PSO's cost [-]
        """
    @property
    def tracking(self) -> float:
        """
        weighted normalized tracking term [-]
        """
class RobustnessSummary:
    """
    Mean or worst over the cases of the tool metrics.
    """
    def __repr__(self) -> str:
        ...
    def to_dict(self) -> dict:
        ...
    @property
    def jitter_peak_mm(self) -> float:
        """
        [mm]
        """
    @property
    def jitter_rms_mm(self) -> float:
        """
        [mm]
        """
    @property
    def max_rms_error(self) -> float:
        """
        largest per-joint RMS tracking error [rad]
        """
    @property
    def static_error_mm(self) -> float:
        """
        [mm]
        """
    @property
    def tool_peak_mm(self) -> float:
        """
        [mm]
        """
    @property
    def tool_rms_mm(self) -> float:
        """
        [mm]
        """
class CaseResult:
    """
    One perturbed case of a robustness evaluation.
    """
    def __repr__(self) -> str:
        ...
    def to_dict(self) -> dict:
        """
        name, description, faulted, first_fault, fault_time, metrics, end_speed, end_range, run_on_fault and limit_excess as a dict
        """
    @property
    def description(self) -> str:
        ...
    @property
    def end_range(self) -> float:
        """
        largest peak-to-peak q of any joint over that run's last 0.5 s [rad]
        """
    @property
    def end_speed(self) -> float:
        """
        largest |qd| of any joint over the last 0.1 s of the run left to itself: 6 s past its end, and a faulted one until its brake's delay and 1.5 s have passed [rad/s]
        """
    @property
    def fault_time(self) -> float:
        """
        its time [s]; -1 when none
        """
    @property
    def faulted(self) -> bool:
        """
        the loop entered its safe state
        """
    @property
    def first_fault(self) -> str:
        """
        the fault that did it ('none' when none)
        """
    @property
    def limit_excess(self) -> float:
        """
        largest excursion of any joint beyond its position limits [rad]; 0 inside
        """
    @property
    def metrics(self) -> Metrics:
        """
        the metrics of the whole run
        """
    @property
    def name(self) -> str:
        ...
    @property
    def perturbation(self) -> ScenarioPerturbation:
        """
        what was changed
        """
    @property
    def run_on_fault(self) -> str:
        """
        a first fault in that run-on ('none' when none; not counted in faulted)
        """
class RobustnessReport:
    """
    A plan's robustness evaluation: its cases, faults, mean and worst.
    """
    def __repr__(self) -> str:
        ...
    def to_dict(self) -> dict:
        """
        cases (each CaseResult.to_dict()), faults, mean and worst as plain dicts
        """
    @property
    def cases(self) -> list[CaseResult]:
        """
        one result per case, in the order given
        """
    @property
    def faults(self) -> int:
        """
        cases that faulted
        """
    @property
    def mean(self) -> RobustnessSummary:
        """
        over every case (faulted ones included)
        """
    @property
    def worst(self) -> RobustnessSummary:
        """
        the largest value of each field
        """
class ScenarioFamily:
    """
    The randomized scenario set a plan is tuned on: count scenarios, the nominal first, the others drawn
    once per plan from seed. Ranges are (min, max) tuples drawn uniformly; stiffness, damping and friction
    per joint. Each quality term of the PSO cost is (mean + worst_weight * worst) / (1 + worst_weight)
    over the set, each penalty (limits, saturation, faults) its worst scenario.
    """
    MAX_COUNT: typing.ClassVar[int] = 256
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def draw(self, robot: Robot, planned: Move) -> list[ScenarioPerturbation]:
        """
        the scenario set (nominal first) of a plan of `planned`
        """
    def validate(self, dof: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def count(self) -> int:
        """
        scenarios K, the nominal one included
        """
    @count.setter
    def count(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def damping_scale(self) -> tuple[float, float]:
        """
        (min, max)
        """
    @damping_scale.setter
    def damping_scale(self, arg1: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def extra_hold(self) -> float:
        """
        longer hold of every drawn scenario [s]
        """
    @extra_hold.setter
    def extra_hold(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def move_spread(self) -> float:
        """
        how far a drawn move reaches beyond the planned move's span [rad]
        """
    @move_spread.setter
    def move_spread(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def moves(self) -> int:
        """
        drawn scenarios tuning_1 .. tuning_<moves> also make another move (0 .. count - 1)
        """
    @moves.setter
    def moves(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def payload(self) -> tuple[float, float]:
        """
        (min, max)
        """
    @payload.setter
    def payload(self, arg1: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def ripple_frequency_scale(self) -> tuple[float, float]:
        """
        (min, max)
        """
    @ripple_frequency_scale.setter
    def ripple_frequency_scale(self, arg1: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def ripple_phase(self) -> tuple[float, float]:
        """
        (min, max)
        """
    @ripple_phase.setter
    def ripple_phase(self, arg1: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def ripple_scale(self) -> tuple[float, float]:
        """
        (min, max)
        """
    @ripple_scale.setter
    def ripple_scale(self, arg1: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def seed(self) -> int:
        """
        stream of the draws
        """
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def stiffness_scale(self) -> tuple[float, float]:
        """
        (min, max)
        """
    @stiffness_scale.setter
    def stiffness_scale(self, arg1: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def viscous_friction(self) -> tuple[float, float]:
        """
        (min, max)
        """
    @viscous_friction.setter
    def viscous_friction(self, arg1: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def worst_weight(self) -> float:
        """
        weight of the worst scenario in the aggregate
        """
    @worst_weight.setter
    def worst_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class CostWeights:
    """
    Weights of the PSO cost. Each quality term is divided by the same term of the untuned baseline (the
    default PID on the quintic reference, same scenario), so 1.0 means "as good as the untuned PID".
    """
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def end_displacement(self) -> float:
        ...
    @end_displacement.setter
    def end_displacement(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def fault_penalty(self) -> float:
        ...
    @fault_penalty.setter
    def fault_penalty(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def jitter_peak(self) -> float:
        ...
    @jitter_peak.setter
    def jitter_peak(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def jitter_rms(self) -> float:
        ...
    @jitter_rms.setter
    def jitter_rms(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def limit_penalty(self) -> float:
        ...
    @limit_penalty.setter
    def limit_penalty(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def saturation_penalty(self) -> float:
        ...
    @saturation_penalty.setter
    def saturation_penalty(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def static_error(self) -> float:
        ...
    @static_error.setter
    def static_error(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def torque_smoothness(self) -> float:
        ...
    @torque_smoothness.setter
    def torque_smoothness(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def tracking(self) -> float:
        ...
    @tracking.setter
    def tracking(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class PlannerOptions:
    """
    Everything a Planner does. Keywords set the attributes of the same name, e.g.
    PlannerOptions(method="pid", particles=10, iterations=20); a dict for a nested option sets its
    fields (psofnn.options_from_dict). The controllers' options are nested (pid, computed_torque, fnn,
    network); their empty gains (None) are derived per joint from the inertia J = M_jj(q_start) + rotor
    inertia and w = 2 pi bandwidth_hz: kp = J w^2, kd = 2 damping_ratio J w, ki = kp / integral_time;
    the computed torque's kp = w^2, kd = 2 damping_ratio w.
    """
    weights: CostWeights
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def validate(self, dof: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def bandwidth_hz(self) -> float:
        """
        closed-loop bandwidth of the default gains [Hz]
        """
    @bandwidth_hz.setter
    def bandwidth_hz(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def bounds(self) -> str:
        """
        clamp, reflect or periodic
        """
    @bounds.setter
    def bounds(self, arg1: str) -> None:
        ...
    @property
    def c1(self) -> float:
        """
        PSO option
        """
    @c1.setter
    def c1(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def c2(self) -> float:
        """
        PSO option
        """
    @c2.setter
    def c2(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def computed_torque(self) -> ComputedTorqueOptions:
        """
        the computed torque's options (empty gains derived)
        """
    @computed_torque.setter
    def computed_torque(self, arg0: ComputedTorqueOptions) -> None:
        ...
    @property
    def controller(self) -> str:
        """
        fnn, pid, pid_link or computed_torque
        """
    @controller.setter
    def controller(self, arg1: str) -> None:
        ...
    @property
    def damping_ratio(self) -> float:
        """
        damping ratio of the default gains
        """
    @damping_ratio.setter
    def damping_ratio(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def family(self) -> ScenarioFamily:
        """
        the randomized set the PSO tunes on (count 1: the loop only)
        """
    @family.setter
    def family(self, arg0: ScenarioFamily) -> None:
        ...
    @property
    def flexible(self) -> bool:
        """
        plant with the robot's joint flexibility
        """
    @flexible.setter
    def flexible(self, arg0: bool) -> None:
        ...
    @property
    def fnn(self) -> FnnControllerOptions:
        """
        the FNN controller's options (empty gains: the PID's)
        """
    @fnn.setter
    def fnn(self, arg0: FnnControllerOptions) -> None:
        ...
    @property
    def fnn_integral(self) -> bool:
        """
        the FNN controller gets the PID's link-side integral action (ki)
        """
    @fnn_integral.setter
    def fnn_integral(self, arg0: bool) -> None:
        ...
    @property
    def fnn_search(self) -> str:
        """
        all, membership or gains: the FNN parameters the PSO searches
        """
    @fnn_search.setter
    def fnn_search(self, arg1: str) -> None:
        ...
    @property
    def fnn_weight_range(self) -> float:
        """
        FNN output weights box, fraction of the controller's +-tau_max
        """
    @fnn_weight_range.setter
    def fnn_weight_range(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gain_range(self) -> float:
        """
        gain search box: [0, gain_range x default]
        """
    @gain_range.setter
    def gain_range(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def inertia(self) -> str:
        """
        paper, adaptive or linear
        """
    @inertia.setter
    def inertia(self, arg1: str) -> None:
        ...
    @property
    def integral_range(self) -> float:
        """
        search box of the PID's integral gains: [0, integral_range x default]
        """
    @integral_range.setter
    def integral_range(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def integral_time(self) -> float:
        """
        integral time of the default PID [s]
        """
    @integral_time.setter
    def integral_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def interior_points(self) -> int:
        ...
    @interior_points.setter
    def interior_points(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def interior_range(self) -> float:
        """
        interior search half-width, fraction of each joint's travel
        """
    @interior_range.setter
    def interior_range(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def iterations(self) -> int:
        """
        PSO iterations
        """
    @iterations.setter
    def iterations(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def loop(self) -> LoopOptions:
        """
        period, plant, sensors, further disturbances, faults and safety of every move; steps and hold_start are the move's (leave them 0 and None)
        """
    @loop.setter
    def loop(self, arg0: LoopOptions) -> None:
        ...
    @property
    def method(self) -> str:
        """
        a preset (METHODS: pso_nn, ...) or 'controller+reference' (tuned); sets controller, reference and tuned
        """
    @method.setter
    def method(self, arg1: str) -> None:
        ...
    @property
    def network(self) -> FnnNetworkOptions:
        """
        the FNN's default initialization
        """
    @network.setter
    def network(self, arg0: FnnNetworkOptions) -> None:
        ...
    @property
    def particles(self) -> int:
        """
        PSO swarm size
        """
    @particles.setter
    def particles(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def pid(self) -> PidOptions:
        """
        the PID's options (empty gains derived)
        """
    @pid.setter
    def pid(self, arg0: PidOptions) -> None:
        ...
    @property
    def pso_seed(self) -> int:
        """
        PSO seed
        """
    @pso_seed.setter
    def pso_seed(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def reference(self) -> str:
        """
        quintic, bspline (interior points searched by the PSO), scurve or zvd
        """
    @reference.setter
    def reference(self, arg1: str) -> None:
        ...
    @property
    def ripple(self) -> list[tuple[float, float]]:
        """
        (amplitude [N m], frequency [Hz]) sines on every joint while moving (they stop at the duration)
        """
    @ripple.setter
    def ripple(self, arg1: collections.abc.Sequence[tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex]]) -> None:
        ...
    @property
    def settle_band_mm(self) -> float:
        ...
    @settle_band_mm.setter
    def settle_band_mm(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def stall_iterations(self) -> int:
        """
        stop the PSO once the best cost improved by at most stall_tolerance (relative) over this many iterations; 0: never
        """
    @stall_iterations.setter
    def stall_iterations(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def stall_tolerance(self) -> float:
        """
        relative improvement that counts as a stall
        """
    @stall_tolerance.setter
    def stall_tolerance(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def target(self) -> float | None:
        """
        stop once the cost <= target
        """
    @target.setter
    def target(self, arg1: typing.SupportsFloat | typing.SupportsIndex | None) -> None:
        ...
    @property
    def threads(self) -> int:
        """
        PSO threads, 0 = OpenMP default
        """
    @threads.setter
    def threads(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def tuned(self) -> bool:
        """
        the PSO tunes the controller; False: its default initialization (fnn on the quintic only)
        """
    @tuned.setter
    def tuned(self, arg1: bool) -> None:
        ...
    @property
    def velocity_clamp(self) -> float:
        """
        PSO option
        """
    @velocity_clamp.setter
    def velocity_clamp(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def vibration_cutoff_hz(self) -> float:
        """
        drift/vibration cut-off of the hold metrics [Hz]; 0: linear detrend
        """
    @vibration_cutoff_hz.setter
    def vibration_cutoff_hz(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def w_max(self) -> float:
        """
        PSO option
        """
    @w_max.setter
    def w_max(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def w_min(self) -> float:
        """
        PSO option
        """
    @w_min.setter
    def w_min(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Plan:
    """
    A planned move: reference trajectory, tuned controller, scenario, PSO history, metrics and cost.
    simulate() reruns it (numpy log); save(path) writes the loop config psofnn_rt runs, bit for bit the same.
    """
    @staticmethod
    def load(path: str | os.PathLike | str | bytes, preset_dirs: collections.abc.Sequence[str] = []) -> Plan:
        """
        reads a saved plan (no PSO history; metrics re-simulated); robot presets are searched in preset_dirs, $PSOFNN_DATA_DIR, then the package's, as psofnn_rt searches them
        """
    def __repr__(self) -> str:
        ...
    def reference_for(self, move: Move) -> Trajectory:
        """
        the reference the plan's method makes for another move (a B-spline keeps its tuned offsets, scaled per joint by the travels; the other references are made afresh)
        """
    def robustness(self, cases: collections.abc.Sequence[ScenarioPerturbation] | None = None, settle_band_mm: typing.SupportsFloat | typing.SupportsIndex = 0.1, vibration_cutoff_hz: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> RobustnessReport:
        """
        Re-simulates the plan, unchanged, in each perturbed scenario (default: held_out_cases()); a case
        with a move (held_out_moves()) tracks reference_for(move). Returns a
        RobustnessReport: its cases (name, description, faulted, first_fault, fault_time, metrics), faults,
        and the mean and worst over the cases of the tool metrics (tool_rms_mm, tool_peak_mm,
        jitter_peak_mm, jitter_rms_mm, static_error_mm) and max_rms_error (worst joint) [rad]; to_dict() for
        plain dicts.
        """
    def save(self, path: str | os.PathLike | str | bytes) -> None:
        """
        writes the loop config psofnn_rt runs
        """
    def simulate(self, disturbances: typing.Any = None, *, hardware: typing.Any = None, hardware_timeout: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> LoopLog:
        """
        Runs the plan and returns its LoopLog (numpy arrays t, q_ref, qd_ref, q, qd, theta, tau, tool, links,
        faults; first_fault, fault_cycle). disturbances: None for the plan's own,
        or a dict in the loop config's format, e.g. {"seed": 3, "torques": [{"type": "step", "amplitude": 0.2,
        "joint": 1, "start": 2.0}]}. hardware: a robot object or an endpoint for the plan's loop to run on
        instead of its simulated world (as ControlLoop's hardware= and hardware_timeout=; the plan's safety and sensor filter options apply, its
        disturbances do not, so it takes no disturbances). Ctrl-C stops it (KeyboardInterrupt).
        """
    def to_yaml(self) -> str:
        ...
    @property
    def baseline(self) -> Metrics:
        """
        the untuned PID's metrics, which normalize the cost
        """
    @property
    def baseline_cost(self) -> CostBreakdown:
        """
        the untuned PID's cost: each quality term equals its weight
        """
    @property
    def controller(self) -> Controller:
        """
        the tuned controller (a copy, before online learning)
        """
    @property
    def converged_iteration(self) -> int:
        """
        first iteration (1-based) whose best is within 1 % of the final best
        """
    @property
    def cost(self) -> CostBreakdown:
        """
        the plan's cost and its terms
        """
    @property
    def decision(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def decision_lower(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        lower end of the PSO box of each decision entry
        """
    @property
    def decision_names(self) -> list[str]:
        ...
    @property
    def decision_upper(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        upper end of the PSO box of each decision entry
        """
    @property
    def disturbances(self) -> dict:
        ...
    @property
    def duration(self) -> float:
        """
        [s]
        """
    @property
    def evaluations(self) -> int:
        """
        objective calls made
        """
    @property
    def history(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        best cost after each iteration
        """
    @property
    def hold(self) -> float:
        """
        [s]
        """
    @property
    def hold_start(self) -> float:
        """
        [s]
        """
    @property
    def iterations(self) -> int:
        """
        iterations done
        """
    @property
    def method(self) -> str:
        ...
    @property
    def metrics(self) -> Metrics:
        """
        the plan's metrics in its own scenario
        """
    @property
    def period(self) -> float:
        ...
    @property
    def pso_stop(self) -> str:
        """
        why the PSO ended: iterations, target, stall or callback
        """
    @property
    def q_goal(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def q_start(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def robot(self) -> Robot:
        ...
    @property
    def scenario_costs(self) -> list[CostBreakdown]:
        """
        the plan's cost in each tuning scenario
        """
    @property
    def scenarios(self) -> list[ScenarioPerturbation]:
        """
        the tuning scenarios, nominal first (read back by load)
        """
    @property
    def seconds(self) -> float:
        """
        wall time of the planning [s]
        """
    @property
    def steps(self) -> int:
        ...
    @property
    def stopped_early(self) -> bool:
        ...
    @property
    def trajectory(self) -> Trajectory:
        """
        the reference (a copy)
        """
    @property
    def warnings(self) -> list[str]:
        """
        what the planner found wrong with the plan, one sentence each (Planner.plan also issues each as a PlanWarning); not saved: a loaded plan has none
        """
class Planner:
    """
    Planner(robot, options=None, **keywords): plans a move with the adaptive PSO on whole simulated moves
    (one control loop per worker thread, deterministic for a seed whatever the thread count). Keywords set
    PlannerOptions attributes, e.g. Planner(robot, method="pid", iterations=50).
    """
    def __init__(self, robot: Robot, options: PlannerOptions | None = None, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def default_gains(self, q_start: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> dict:
        """
        the untuned motor-side PID gains for a move from q_start (see PlannerOptions)
        """
    def first_mode(self, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> dict:
        """
        lowest elastic mode at q with the motors held (nominal model)
        """
    def plan(self, q_start: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], q_goal: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], duration: typing.SupportsFloat | typing.SupportsIndex, hold: typing.SupportsFloat | typing.SupportsIndex, progress: typing.Any = None) -> Plan:
        """
        Plans q_start -> q_goal in duration [s], then hold [s]. q_goal: joint values, or a 4 x 4 tool pose
        reached by IK within the joint limits (RuntimeError when unreachable). progress: optional callable
        taking a PsoProgress after each PSO iteration (psofnn.TqdmProgress draws a bar); returning False
        stops the search.
        Ctrl-C stops it too; either way the best plan so far is returned (plan.stopped_early is True).
        """
    def reference(self, q0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], qf: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], duration: typing.SupportsFloat | typing.SupportsIndex) -> Trajectory:
        """
        the method's untuned reference
        """
    @property
    def model(self) -> Robot:
        """
        the plant's robot (rigid when options.flexible is False)
        """
    @property
    def options(self) -> PlannerOptions:
        """
        a copy of the options
        """
@typing.overload
def check_limits(trajectory: Trajectory, limits: Robot, dt: typing.SupportsFloat | typing.SupportsIndex) -> list[LimitViolation]:
    ...
@typing.overload
def check_limits(trajectory: Trajectory, limits: dict, dt: typing.SupportsFloat | typing.SupportsIndex) -> list[LimitViolation]:
    """
    First violation per joint and quantity (q, qd, qdd, jerk) sampling every dt [s]; limits is a Robot or a dict of arrays q_min, q_max, qd_max, qdd_max, jerk_max (missing = unlimited; tau_max is accepted, as in Robot.limits, and not checked: a trajectory has no torque).
    """
def evaluate(log: LoopLog, robot: Robot, hold_start: typing.SupportsFloat | typing.SupportsIndex, settle_band_mm: typing.SupportsFloat | typing.SupportsIndex = 0.1, vibration_cutoff_hz: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> Metrics:
    """
    Every docs/design.md §6 metric of a log (lengths in mm, times in s).
    """
def held_out_cases(dof: typing.SupportsInt | typing.SupportsIndex) -> list[ScenarioPerturbation]:
    """
    the documented held-out perturbation set (disjoint from the default ScenarioFamily)
    """
def held_out_moves(robot: Robot, planned: Move, count: typing.SupportsInt | typing.SupportsIndex = 5, seed: typing.SupportsInt | typing.SupportsIndex = 1, spread: typing.SupportsFloat | typing.SupportsIndex = 0.3) -> list[ScenarioPerturbation]:
    """
    count other moves around `planned` (move_1, ...), from a stream no tuning family draws from
    """
def load_perturbations(path: str | os.PathLike | str | bytes, dof: typing.SupportsInt | typing.SupportsIndex) -> list[ScenarioPerturbation]:
    """
    reads a cases file
    """
def parse_perturbations(text: str, dof: typing.SupportsInt | typing.SupportsIndex, source: str = 'cases') -> list[ScenarioPerturbation]:
    """
    perturbations from the YAML list of a cases file
    """
def perturbations_to_yaml(cases: collections.abc.Sequence[ScenarioPerturbation]) -> str:
    """
    the cases file text
    """
def serve_robot(robot: Robot, hardware: typing.Any, endpoint: str, *, watchdog: typing.SupportsFloat | typing.SupportsIndex = 1.0, spin: typing.SupportsFloat | typing.SupportsIndex = 2e-05, ready: typing.Any = None) -> int:
    """
    Serves `hardware`, a Python robot object of `robot`'s dof (reset, read, write, state: as ControlLoop's
    hardware=), to a loop in another process at `endpoint` ("udp:HOST:PORT", port 0 for any free one, or
    "shm:NAME") in the hardware packets' lock step, until Ctrl-C (or a SIGTERM the caller turns into
    KeyboardInterrupt). ready(endpoint) is called once it listens, with the port it bound. A loop silent
    for `watchdog` s mid-run gets the robot braked; `spin` [s]: how long a shared-memory end polls before
    it sleeps. Returns the requests answered; what the object raised is raised.
    """
MAX_DOF: int = 12
METHODS: tuple = ('pso_nn', 'pid', 'pid_link', 'computed_torque', 'fnn', 'scurve', 'zvd', 'ei')
RUN_ON: float = 6.0
__version__: str = '0.1.0'
