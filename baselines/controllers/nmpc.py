"""The adaptive pure-pursuit NMPC of the source paper (eq. 7) as a policy for InlineMooring-v0.

Formulation (multiple shooting, stage-wise). Stage state z = [x, y, ψ, u_r, v_r, r, F_T⁻, F_B⁻,
α⁻]: the vessel state of ``mooring_gym.dynamics`` augmented with the previous input, so that the
input-change cost and the azimuth rate limit couple only neighbouring stages (which keeps the
problem stage-wise for fatrop and sparse for IPOPT). Stage input u = [F_T, F_B, α]. Predicting
with a plant that has a thrust lag or a dead time (``prediction_model="plant"``) appends the
actual thrusts and the pending commands to z.

    min  Σ_{i=1..N} e_iᵀ Q e_i + Σ_{i=0..N-1} Δu_iᵀ S Δu_i,   e = [x − x_r, y − y_r, ψ − ψ_r]
    s.t. z_0 = [x(k), u(k−1)],  x_{i+1} = F_RK4(x_i, u_i),  |α_i − α_{i−1}| ≤ α̇_max T_s,
         |F_T| ≤ F_T,max, |F_B| ≤ F_B,max, α ∈ [−π, π]

with the prediction model F_RK4 = the package's one ``rk4_step`` evaluated on CasADi symbols,
``stage_substeps`` RK4 steps per 0.8 s stage: the default 1 is the paper's single RK4 step;
2 is the plant's own 0.4 s discretisation, so that a prediction equals the env's step exactly
(it doubles the Hessian's cost: 6.5 ms instead of 3.5 ms median per solve).

Weights. Q = diag(1e6, 1e6, 1e8) [1/m², 1/m², 1/rad²] (velocity entries 0) and
S = diag(1e3, 1e3, 1e6) as the paper prints them, with the force entries of S read per kN² (per
N² they would make a 10 kN thrust change cost as much as 316 m of position error, and the vessel
crawls). For conditioning the forces are decision variables in units of 1e5 N and the objective
is multiplied by 1e-6; neither changes the optimum.

Heading. The reference heading is unwrapped around the measured heading before it enters the
cost, so the cost is smooth across ±π; the predicted heading is not wrapped either.

Azimuth at ±π. The paper's Table 1 bounds α to [−π, π] with F_T ∈ [−7e5, 7e5] N. Any bound on
α is a cut the rate-limited angle cannot cross: measured with [−π, π], IPOPT drifted to α = −π with
F_T < 0 in scenario "none", the bound then blocked the lateral thrust of one sign, the vessel
tracked with 15° of heading error and touched the quay (2 of 2 episodes); with [−π/2, π/2] the
same happened in 5 of 30 heavy episodes when braking in a beam current needed α to pass ±90°. The
thruster is fully rotatable, so by default (``azimuth_limit=None``) α is a continuous, unbounded
angle in the NMPC: the measured angle is unwrapped next to the previous plan, only the rate
limit |Δα| ≤ α̇_max T_s constrains it, and the command sent to the env is wrapped to [−π, π)
(the env turns the shorter way, which is the same move since |Δα| ≤ 12°).
``azimuth_limit=math.pi`` restores the paper's bounds.

What the policy reads beside the observation (``env.unwrapped.measurement()``): the physical
state, the last applied input, the env's closest-point parameter s*, and the episode's wind,
current and wind coefficients: the paper's ideal measurements, with the disturbance known to the
predictor (``know_disturbance=False`` hides it: the predictor then assumes still air and water).

Without the oracle (``estimator="ekf"``): an extended Kalman filter on the same model
(``mooring_gym.estimation``) estimates the state, the current and a lumped body force and
moment
from the sensors' position, heading and yaw rate; the predictor starts from the estimated state,
moves the vessel in the estimated current and adds the estimated force over the horizon (an
offset-free NMPC: a constant disturbance the model lacks is integrated into the force, so the
steady tracking error goes to zero). The wind enters the model from an anemometer
(``anemometer=True``) or through the lumped force; the wind coefficients are the env's nominal
ones, not the episode's draws.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import hashlib
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import casadi
import gymnasium as gym
import numpy as np

from baselines.common.batching import act_on_each
from baselines.controllers.approach import (
    alongside_length,
    alongside_speed,
    planned_profile,
    with_alongside,
)
from baselines.controllers.hold import Holding, HoldPose, hold_pose, station_ramp
from mooring_gym.berth import hook_positions, hull_outline
from mooring_gym.dynamics import (
    ModelCoefficients,
    VesselState,
    control_interval,
    station_keeping,
)
from mooring_gym.estimation import DisturbanceEKF, feed
from mooring_gym.governor import NO_FLOOR, SpeedProfile, reference_horizon
from mooring_gym.ops import smooth_max, wrap_angle
from mooring_gym.propulsion import axial_inflow
from mooring_gym.task import MAX_EPISODE_STEPS
from mooring_gym.thrusters import lag_constants
from mooring_gym.validation import as_count, as_flag, as_number, require_choice, require_numbers

if TYPE_CHECKING:
    from mooring_gym.envs.inline_mooring import Measurement
    from mooring_gym.task import Task
    from mooring_gym.world import World

__all__ = [
    "NMPC_PRESETS",
    "NMPCConfig",
    "NMPCPolicy",
    "build_policy",
    "cache_dir",
    "check_policy",
    "compiled_library",
    "nmpc_config",
]

SOLVERS = ("ipopt", "fatrop")
PREDICTION_MODELS = ("paper", "plant")
ESTIMATORS = ("none", "ekf")
NMPC_CREEP = ("env", "on", "off")
APPROACHES = ("paper", "planned")
NMPC_PRESETS: dict[str, dict[str, Any]] = {
    # The paper's NMPC: eq. (7) with the ideal measurements and its model.
    "paper": {},
    # The realistic world's reference, work in progress (docs/nmpc.md, "Presets").
    "realistic": {
        "estimator": "ekf",
        "prediction_model": "plant",
        "approach": "planned",
        "crab": True,
        "quay_clearance": 1.0,
        "hook_clearance": 0.5,
        "hold_offset": 0.5,
        "hold_station": True,
        "turning_heading_weight": 7.5e8,
        "compiled": True,
    },
}
"""``NMPCConfig.preset(name)``: the named settings (``--nmpc-preset NAME`` on every command)."""
SMOOTHING = 0.1
"""ε [m] of the soft quay clearance's smooth maxima: max(a, b) ≈ (a + b + √((a − b)² + ε²))/2."""
# Stage state z = [x (6), u_prev (3), then with the plant's thruster dynamics: the actual thrusts
# (2) and the pending commands (3 per step of dead time)], input u, parameters (disturbance, q).
_NX, _NU, _NP = 6, 3, 7


@dataclass(frozen=True)
class NMPCConfig:
    """Settings of the NMPC; the paper's where it gives them.

    Attributes:
        horizon: N_p, prediction horizon in 0.8 s stages (the paper leaves it open).
        stage_substeps: RK4 steps per stage (1: the paper's single 0.8 s step).
        position_weight: Q_x = Q_y [1/m²].
        heading_weight: Q_ψ [1/rad²].
        turning_heading_weight: Q_ψ [1/rad²] where the thrusters cannot turn the route's bends
            at cruise (the planned approach's bend cap binds somewhere: ``approach="planned"``
            only); None (default): ``heading_weight`` everywhere. A vessel whose bow thruster
            has lost most of its thrust at speed and whose turn takes longer than the horizon
            corrects a cross-track error by steering, not by pushing sideways: its plan must
            value the heading it steers with (``docs/nmpc.md``).
        force_change_weight: S for F_T and F_B [1/kN²] (see the module docstring).
        azimuth_change_weight: S_α [1/rad²].
        solver: "ipopt" or "fatrop" (structure-exploiting interior point, stage-wise problem).
        max_iter: Iteration limit per solve; reaching it counts as a failure.
        tol: Solver tolerance on the scaled problem.
        know_disturbance: Whether the predictor knows wind and current (the paper: yes).
        prediction_model: "paper" (default): predict with the paper's model whatever the env's
            ``plant`` (a study of model mismatch); "plant": with the env's plant: its hull terms
            (resistance, cross-flow drag, speed-scaled lift, shallow water, bow-thruster loss)
            and its thrust lag and dead time (added stage states).
        force_unit: Scale of the force decision variables [N].
        cost_scale: Factor on the objective.
        warm_start_multipliers: Also shift the previous solution's multipliers (IPOPT).
        azimuth_limit: |α| ≤ this [rad] (the paper: π), or None for a continuous angle (default;
            see the module docstring).
        estimator: "none" (the paper: the measured state and the episode's disturbance) or
            "ekf": the state, current and a lumped disturbance force from an extended Kalman
            filter on the sensors (``mooring_gym.estimation``): the offset-free NMPC.
        anemometer: With the estimator: the measured wind enters the model (else the wind is
            part of the lumped force).
        compiled: Generate C code of the NLP's functions, compile it with the system's C compiler
            (``$CC``, default ``gcc``; about 20 s) and cache the library on disk under
            ``$MOORING_GYM_CACHE`` (default ``~/.cache/mooring-gym``), keyed by a hash of the
            code, so the compile cost is paid once per machine and problem.
        creep: The creep floor of the horizon's reference (eq. 14): "env" (default) the env's
            governor now (``surge_floor`` of the measurement, so the paper's rule in the paper
            protocol); "on" floors u_d at the profile's creep speed within L_d at every step, so
            a vessel short of the berth is always asked forward, also one drifting astern in the
            hold (the literal min(u, …) then follows it astern); "off" the literal rule. A
            teacher for distillation labels recoveries with "on" (``baselines.learning.distill``).
        approach: The surge profile of the horizon's reference: "paper" (default) the task's
            eq. (14); "planned" the approach speed planned for the vessel's thrusters: cruise,
            alongside the speed at which the bow thruster still gives 2.5 times what holding at
            the berth takes in the estimated current, a braking curve within half the azimuth's
            bollard thrust (``baselines.controllers.approach``).
        crab: Whether the reference heading is the water-relative course, the direction of
            u_d t(s) − v̂_c (the desired ground velocity along the route's tangent t less the
            current the NMPC uses), instead of the route's heading (the paper's eq. 17): the
            plan then crabs into a cross current as a skipper does. The crab angle is clipped to
            ``max_crab_angle``, nil within ``heading_blend_length`` of the berth, and faded in
            over the ship length before (a cosine in the remaining distance).
        heading_blend_length: The distance before the berth within which the reference is the
            route's heading [m]; None (default): from the berth to the quay's end the vessel
            comes from, plus a ship length, so the hull is straight before any of it is
            alongside the quay.
        max_crab_angle: The largest crab angle [rad].
        quay_clearance: Margin m [m] of the soft quay clearance: a penalty
            ``quay_clearance_weight`` · max(0, m − c)² per hull vertex and stage, c the vertex's
            distance-like clearance of the quay segment (the larger of its offset from the quay
            line and its distance past either end); None (default): no such term, the paper's.
        quay_clearance_weight: The penalty's weight [1/m²], on the scale of ``position_weight``
            (also the hooks').
        hook_clearance: Margin [m] of the hooks beyond eq. (21)'s safety distance, the same
            penalty on the hooks (their offset less s_safety in place of the offset), so the
            plan keeps the hold's lateral limit with the heading's share of it; None (default):
            no such term.
        hold_offset: Shift of the reference away from the quay at the berth [m], blended in over
            the last ship length (0, default: the route's berth point): room for the sensors'
            error on the side where eq. (21)'s safety distance ends the hold.
        hold_station: In the hold phase (the env's, ``Measurement.holding``), move the
            reference to the hold station, off the berth point by 3 position σ of the sensors
            within [``hold_offset``, the offset with the most margin of eq. (21)], and to the
            hold heading (the bow up into what the bow thruster cannot hold beam-on), over 20 s
            from arrival (``baselines.controllers.hold``). Arrival asks for the berth point
            within 1 m; the hold only for eq. (21), whose window for the hooks runs from
            s_safety = 6 m to the 15 m reach off the quay
            (default False: the berth point, as the paper).
    """

    horizon: int = 20
    stage_substeps: int = 1
    position_weight: float = 1e6
    heading_weight: float = 1e8
    turning_heading_weight: float | None = None
    force_change_weight: float = 1e3
    azimuth_change_weight: float = 1e6
    solver: str = "ipopt"
    max_iter: int = 100
    tol: float = 1e-6
    know_disturbance: bool = True
    prediction_model: str = "paper"
    force_unit: float = 1e5
    cost_scale: float = 1e-6
    warm_start_multipliers: bool = True
    azimuth_limit: float | None = None
    estimator: str = "none"
    anemometer: bool = True
    compiled: bool = False
    creep: str = "env"
    approach: str = "paper"
    crab: bool = False
    heading_blend_length: float | None = None
    max_crab_angle: float = 1.0
    quay_clearance: float | None = None
    quay_clearance_weight: float = 1e9
    hook_clearance: float | None = None
    hold_offset: float = 0.0
    hold_station: bool = False

    @classmethod
    def preset(cls, name: str = "paper", **overrides: Any) -> NMPCConfig:
        """The named settings of :data:`NMPC_PRESETS`, with ``overrides`` on top."""
        if not isinstance(name, str) or name not in NMPC_PRESETS:
            raise ValueError(f"NMPC preset must be one of {sorted(NMPC_PRESETS)}, got {name!r}")
        return cls(**{**NMPC_PRESETS[name], **overrides})

    def __post_init__(self) -> None:
        for name, choices in (
            ("approach", APPROACHES),
            ("creep", NMPC_CREEP),
            ("estimator", ESTIMATORS),
            ("prediction_model", PREDICTION_MODELS),
            ("solver", SOLVERS),
        ):
            require_choice("NMPCConfig", self, name, choices)
        for name in (
            "know_disturbance",
            "warm_start_multipliers",
            "anemometer",
            "compiled",
            "crab",
            "hold_station",
        ):
            object.__setattr__(self, name, as_flag(f"NMPCConfig.{name}", getattr(self, name)))
        for name, high in (
            ("horizon", MAX_EPISODE_STEPS),  # the whole episode
            ("stage_substeps", 100),
            ("max_iter", 100_000),
        ):
            count = as_count(f"NMPCConfig.{name}", getattr(self, name), 1, high)
            object.__setattr__(self, name, count)
        if self.azimuth_limit is not None:
            limit = as_number("NMPCConfig.azimuth_limit", self.azimuth_limit)
            if not 0.0 < limit <= math.pi:
                raise ValueError(f"NMPCConfig.azimuth_limit must lie in (0, π], got {limit!r}")
            object.__setattr__(self, "azimuth_limit", limit)
        require_numbers(
            "NMPCConfig",
            self,
            (
                "position_weight",
                "heading_weight",
                "force_change_weight",
                "azimuth_change_weight",
                "tol",
                "force_unit",
                "cost_scale",
                "max_crab_angle",
                "quay_clearance_weight",
            ),
        )
        for name in (
            "quay_clearance",
            "hook_clearance",
            "heading_blend_length",
            "turning_heading_weight",
        ):
            if getattr(self, name) is not None:
                require_numbers("NMPCConfig", self, (name,))
        require_numbers("NMPCConfig", self, ("hold_offset",), strict=False)


def nmpc_config(options: Mapping[str, Any]) -> NMPCConfig:
    """An :class:`NMPCConfig` from options: an optional ``preset`` name and field overrides.

    The command lines' and sweep specs' form (``{"preset": "realistic", "horizon": 30}``).
    """
    fields = dict(options)
    return NMPCConfig.preset(fields.pop("preset", "paper"), **fields)


def cache_dir() -> Path:
    """Where compiled NMPC libraries are kept (``$MOORING_GYM_CACHE`` or ~/.cache/mooring-gym)."""
    root = os.environ.get("MOORING_GYM_CACHE")
    return Path(root) if root else Path.home() / ".cache" / "mooring-gym"


def _generated_code(solver: casadi.Function) -> str:
    """C code of the NLP's functions (what ``generate_dependencies`` writes), as a string.

    Built with a ``CodeGenerator`` in memory, so that nothing changes the process's working
    directory (``generate_dependencies`` writes into it).
    """
    generator = casadi.CodeGenerator("nmpc.c")
    generator.add(solver.oracle())
    for name in solver.get_function():
        generator.add(solver.get_function(name))
    return str(generator.dump())


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _trusted(library: Path, record: Path) -> str | None:
    """None if ``library`` is this user's, not writable by others and has its recorded hash."""
    if not library.exists():
        return "missing"
    info = library.stat()
    if hasattr(os, "getuid") and info.st_uid != os.getuid():
        return "owned by another user"
    if info.st_mode & 0o022:
        return "writable by others"
    if not record.exists():
        return "no recorded hash"
    if record.read_text().strip() != _sha256(library):
        return "its hash differs from the one recorded at build (truncated or altered)"
    return None


def compiled_library(solver: casadi.Function, name: str) -> Path:
    """C code of ``solver``'s NLP functions, compiled once and cached by the code's hash.

    The cache folder is the user's only (mode 700). Beside each library its SHA-256 is recorded
    when it is built and checked before it is loaded: a truncated, altered or foreign entry is
    rebuilt, with a message, instead of being loaded (a truncated library kills the process).
    """
    directory = cache_dir() / "nmpc"
    directory.mkdir(parents=True, exist_ok=True, mode=0o700)
    directory.chmod(0o700)
    code = _generated_code(solver)
    version = str(getattr(casadi, "__version__", ""))  # the library is for this CasADi
    key = hashlib.sha256(code.encode() + version.encode()).hexdigest()[:16]
    library = directory / f"{name}_{key}.so"
    record = library.with_suffix(".sha256")
    problem = _trusted(library, record)
    if problem is None:
        return library
    # One build per library: the processes of a run (a pool's workers, a sweep's cells) that
    # need it at once wait for the first one's instead of compiling the same code side by side.
    with _build_lock(library.with_suffix(".lock")):
        problem = _trusted(library, record)
        if problem is None:
            return library
        if problem != "missing":
            print(f"NMPC cache: rebuilding {library} ({problem})", file=sys.stderr, flush=True)
        _build(code, library, record)
    return library


@contextlib.contextmanager
def _build_lock(path: Path) -> Iterator[None]:
    """An exclusive advisory lock on ``path`` while a library is built (POSIX ``flock``)."""
    try:
        import fcntl
    except ImportError:  # no flock (Windows): parallel builds stay correct, only wasteful
        yield
        return
    with open(path, "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def _build(code: str, library: Path, record: Path) -> None:
    """Compile ``code`` into ``library`` and record its hash, both by atomic renames."""
    directory = library.parent
    compiler = os.environ.get("CC", "gcc")
    if shutil.which(compiler) is None:
        raise RuntimeError(
            f"NMPCConfig(compiled=True) needs a C compiler: {compiler!r} not found (set $CC)"
        )
    with tempfile.TemporaryDirectory(dir=directory) as tmp:
        source = Path(tmp) / "nmpc.c"
        source.write_text(code)
        partial = Path(tmp) / library.name
        done = subprocess.run(
            [compiler, "-fPIC", "-shared", "-O1", str(source), "-o", str(partial), "-lm"],
            capture_output=True,
            text=True,
        )
        if done.returncode != 0:
            raise RuntimeError(
                f"NMPC compile failed ({compiler} exit {done.returncode}):\n"
                + (done.stderr or done.stdout)[-4000:]
            )
        partial.chmod(0o700)
        digest = _sha256(partial)
        pending = Path(tmp) / record.name
        pending.write_text(digest + "\n")
        pending.chmod(0o600)
        # Atomic renames: parallel workers never load a half-written file.
        pending.replace(record)
        partial.replace(library)


def _solve_interruptibly(solver: casadi.Function, args: dict[str, Any]) -> dict[str, np.ndarray]:
    """``solver(**args)`` with its results as NumPy arrays, re-raising a Ctrl-C after the solve.

    CasADi's IPOPT interface catches a KeyboardInterrupt raised in its callbacks and ends the
    solve as failed ("NonIpopt_Exception_Thrown"); the policy would then fall back to its previous
    plan and finish the episode with a perturbed result, which an interrupted sweep would keep.
    And an interrupt that lands while CasADi converts a result to NumPy surfaces as a
    SystemError. So our own SIGINT handler only records the signal during the solve (a few
    milliseconds) and the conversion, and once they are done the signal goes to the handler
    that was in place: Python's default raises the KeyboardInterrupt, a process that ignores
    SIGINT (a job started in the background, a worker its parent stops) still ignores it.
    (Signal handlers belong to the main thread; elsewhere the solve runs as it is.)
    """

    def solve() -> dict[str, np.ndarray]:
        return {k: np.array(v) for k, v in solver(**args).items()}

    if threading.current_thread() is not threading.main_thread():
        return solve()
    interrupted: list[int] = []

    def on_interrupt(signum: int, frame: Any) -> None:
        interrupted.append(signum)

    previous = signal.signal(signal.SIGINT, on_interrupt)
    try:
        result = solve()
    finally:
        signal.signal(signal.SIGINT, previous)
    if interrupted:
        signal.raise_signal(signal.SIGINT)
    return result


@dataclass
class SolveStats:
    """Counters of one episode."""

    solves: int = 0
    failures: int = 0
    times_ms: list[float] = field(default_factory=list)
    iterations: list[int] = field(default_factory=list)


class NMPCPolicy:
    """The paper's NMPC behind stable-baselines3's ``predict`` signature.

    Build it from the env it controls: ``NMPCPolicy(env)``; it reads the vessel, actuators, port,
    route and surge profile once, and the measurement (state, last input, s*, disturbance) at
    every call (see the module docstring). The NLP is built once; each call solves it from the
    shifted previous solution. On a solver failure it applies the next input of the previous plan
    (shifted), counts the failure and carries on. ``last_info`` holds the solver status,
    iterations, solve time and failure count of the latest call, ``last_applied`` its input
    (F_T [N], F_B [N], α [rad], α continuous).

    On a batched env (``gymnasium.make_vec(..., vectorization_mode="vector_entry_point")``) it
    acts on every vessel: ``predict`` takes the (N, 28) observations and gives (N, 3) actions,
    one NLP per vessel on the vessel's ``measurement(i)``, warm-started per vessel
    (``members[i]`` holds each vessel's plan, statistics and estimator; a vessel's episode
    restart, seen from its clock, resets its member). ``NMPCPolicy.from_values(task, world)``
    builds one on no env, which acts on the measurements it is given (:meth:`act`).

    Args:
        env: An InlineMooring env, single or batched (wrapped or not).
        config: NMPC settings.
    """

    def __init__(self, env: Any, config: NMPCConfig | None = None) -> None:
        # The env whose measurement() predict() acts on (None: from_values, act() only).
        self.env: Any = env.unwrapped
        self._setup(self.env.task, self.env.world, config)
        # On a batched env: one policy per vessel, sharing this NLP and solver, each with its
        # own plan, warm start and estimator.
        self.members: list[NMPCPolicy] | None = None
        if isinstance(self.env, gym.vector.VectorEnv):
            self.members = [self._fresh() for _ in range(self.env.num_envs)]

    @classmethod
    def from_values(cls, task: Task, world: World, config: NMPCConfig | None = None) -> NMPCPolicy:
        """A policy for a task and world (``mooring_gym.world.resolve_options``), on no env.

        It acts on measurements it is given (:meth:`act`); ``predict`` needs an env.
        """
        policy = cls.__new__(cls)
        policy.env, policy.members = None, None
        policy._setup(task, world, config)  # noqa: SLF001  (its own class's)
        return policy

    def _fresh(self) -> NMPCPolicy:
        """A policy on this one's NLP and solver, with its own plan, warm start and estimator."""
        other = copy.copy(self)
        other.env, other.members = None, None
        other._unstarted()  # noqa: SLF001  (a copy of this policy)
        other.estimator = None if self.estimator is None else self.estimator.fresh()
        return other

    def _unstarted(self) -> None:
        """No plan, no warm start, no statistics: a policy that has not acted yet."""
        self.stats = SolveStats()
        self.last_info: dict[str, Any] = {}
        self._plan: np.ndarray | None = None  # (N, 3) inputs in physical units
        self._warm: dict[str, np.ndarray] | None = None
        self._last_time = -math.inf
        self.last_applied: np.ndarray | None = None
        self._last_alpha = 0.0  # the continuous azimuth angle of the last applied input [rad]
        self._previous: Any = None  # the last measurement the estimator saw
        self._holding_since: float | None = None  # the first hold-phase measurement's time [s]
        self._hold_pose: HoldPose | None = None  # the hold station and heading chosen then

    def _setup(self, task: Task, world: World, config: NMPCConfig | None) -> None:
        self.config = config = NMPCConfig() if config is None else config
        self.task, self.world = task, world  # read, never written
        self.route = task.route
        self.profile: SpeedProfile = task.surge_profile
        self._planned = None
        if config.approach == "planned":
            self.profile = self._planned = planned_profile(task, world)
        # The static balance at the berth with the NMPC's own model (nominal wind constants):
        # the planned approach's alongside speed and the hold heading read it.
        self._berth_model = ModelCoefficients.from_params(
            world.vessel, world.wind_coefficients, world.plant
        )
        if not 0.0 <= config.hold_offset < task.criterion.arrival_distance:
            raise ValueError(
                f"NMPCConfig.hold_offset must lie in [0, {task.criterion.arrival_distance:g}) m "
                f"(the arrival distance: the offset reference must still arrive), got "
                f"{config.hold_offset!r}"
            )
        self.actuators = world.actuators
        self._blend = config.heading_blend_length or alongside_length(task)
        vessel = world.vessel
        self._n = config.horizon
        self._dt = self.task.control_dt
        self._build(vessel)
        self._unstarted()
        self.estimator: DisturbanceEKF | None = None
        if config.estimator == "ekf":
            plant = world.plant if config.prediction_model == "plant" else None
            self.estimator = DisturbanceEKF(
                self, plant, config.anemometer, substeps=config.stage_substeps
            )
        nominal = ModelCoefficients.from_params(world.vessel, world.wind_coefficients)
        self._q_nominal = (nominal.q_x, nominal.q_y, nominal.q_n)  # the estimator's wind model

    # ------------------------------------------------------------------ build
    def _build(self, vessel: Any) -> None:
        """The stage model, the NLP over the horizon, and the solver (compiled if configured)."""
        plant = self.world.plant if self.config.prediction_model == "plant" else None
        self._lag = plant is not None and plant.thrust_time_constant > 0.0
        self._delay = 0 if plant is None else plant.dead_time_steps
        hull = None if plant is None else plant.hull_forces(vessel, self.actuators)
        self._envelope = None if hull is None else hull.propeller
        if hull is not None and hull.propeller is not None:
            # The plant clamps F_T to the envelope T_max(V); the clamp has no gradient beyond
            # it and a kink on it, where the optimum of a full-thrust manoeuvre lies, and IPOPT
            # stalls there (100 iterations at every solve from rest, measured). The model
            # predicts unclamped thrust, and _nlp holds the commands within the envelope.
            hull = dataclasses.replace(hull, propeller=None)
        self._model_hull = hull  # the prediction's hull terms (None: the paper's model)
        self._l_azimuth = vessel.l_azimuth
        # z = [x, u_prev, (F_T, F_B) actual if a lag, pending commands if a dead time]
        self._nz = _NX + _NU + (2 if self._lag else 0) + _NU * self._delay
        # The parameters: the disturbance and q, and the estimator's lumped force if it runs.
        self._np = _NP + (3 if self.config.estimator == "ekf" else 0)
        self.prediction = self._stage_model(vessel)
        nlp, bounds, self._equality, self._g_blocks = self._nlp(self.prediction)
        opts = self._solver_options()
        self.solver = casadi.nlpsol("nmpc", self.config.solver, nlp, opts)
        if self.config.compiled:
            library = compiled_library(self.solver, self.config.solver)
            del opts["expand"]
            self.solver = casadi.nlpsol("nmpc", self.config.solver, str(library), opts)
        self._lbw, self._ubw, self._lbg, self._ubg = (np.array(b) for b in bounds)
        self._stage = self._nz + _NU
        self._nw = nlp["x"].numel()

    def _stage_model(self, vessel: Any) -> casadi.Function:
        """One stage z⁺ = [F_RK4(x, u, v_a, v_c), u] of the augmented state z = [x, u_prev].

        The package's ``control_interval`` (``rk4_step``, with the plant's thrust lag) on CasADi
        symbols; the disturbance and the wind constants q_x, q_y, q_n are parameters, so
        episodes with other coefficients reuse the NLP. With the plant's model and its thruster
        dynamics, z also carries the actual thrusts (the lag's state) and the pending commands
        (the dead time's delay line): the input acting in a stage is the oldest pending command,
        and u joins the line.
        """
        cfg = self.config
        z = casadi.SX.sym("z", self._nz)
        u = casadi.SX.sym("u", _NU)
        env_p = casadi.SX.sym("env", self._np)  # wind (2), current (2), q_x, q_y, q_n[, d (3)]
        plant = self.world.plant if cfg.prediction_model == "plant" else None
        # (q_x, q_y, q_n are parameters: the wind coefficients here only fill their places)
        base = ModelCoefficients.from_params(vessel, self.world.wind_coefficients, plant)
        coeffs = dataclasses.replace(
            base,
            q_x=env_p[4],  # type: ignore[arg-type]
            q_y=env_p[5],  # type: ignore[arg-type]
            q_n=env_p[6],  # type: ignore[arg-type]
        )
        x = VesselState(*(z[i] for i in range(6)))
        fu = cfg.force_unit
        k = _NX + _NU
        thrust: tuple[Any, Any] = (0.0, 0.0)
        lag = None
        if self._lag:
            assert plant is not None
            thrust = (z[k] * fu, z[k + 1] * fu)
            lag = lag_constants(plant.thrust_time_constant, self._dt / cfg.stage_substeps)
            k += 2
        pending = [z[k + 3 * j : k + 3 * j + 3] for j in range(self._delay)]
        acting = pending[0] if pending else u
        inputs = (acting[0] * fu, acting[1] * fu, acting[2])
        wind, current = (env_p[0], env_p[1]), (env_p[2], env_p[3])
        h = self._dt / cfg.stage_substeps
        hull = self._model_hull
        extra = (env_p[7], env_p[8], env_p[9]) if self._np > _NP else None
        x_next, f_t, f_b = control_interval(
            x,
            inputs,
            thrust,
            wind,
            current,
            coeffs,
            h,
            casadi,
            cfg.stage_substeps,
            hull,
            lag,
            extra,
        )
        z_next = [*x_next, u]
        if self._lag:
            z_next += [f_t / fu, f_b / fu]
        z_next += [*pending[1:], u] if pending else []
        return casadi.Function("stage", [z, u, env_p], [casadi.vertcat(*z_next)])

    def _nlp(
        self, step: casadi.Function
    ) -> tuple[dict[str, Any], tuple[list[float], ...], list[bool], list[tuple[int, int]]]:
        """The NLP of eq. (7) over the horizon: (nlp, (lbw, ubw, lbg, ubg), equality, blocks).

        ``blocks`` are the (start, stop) rows of g that belong to each stage, in the stage-wise
        order fatrop needs: the dynamics gap, then (stage 0 only) the initial condition, then the
        azimuth rate limit.
        """
        cfg, lim, n, fu = self.config, self.actuators, self._n, self.config.force_unit
        # Force entries of S per kN², forces in units of fu: per unit² that is S · (fu/1e3)².
        s_force = cfg.force_change_weight * (fu / 1e3) ** 2 * cfg.cost_scale
        s_alpha = cfg.azimuth_change_weight * cfg.cost_scale
        q_pos = cfg.position_weight * cfg.cost_scale
        q_psi = self._heading_weight() * cfg.cost_scale

        nz = self._nz
        p_z0 = casadi.SX.sym("z0", nz)
        # x_r, y_r, ψ_r at stages 1..N[, the hooks' weight there]
        p_ref = casadi.SX.sym("ref", self._reference_rows, n)
        env_p = casadi.SX.sym("env", self._np)
        zs = [casadi.SX.sym(f"z{k}", nz) for k in range(n + 1)]
        us = [casadi.SX.sym(f"u{k}", _NU) for k in range(n)]
        w: list[Any] = []
        g: list[Any] = []
        lbw: list[float] = []
        ubw: list[float] = []
        lbg: list[float] = []
        ubg: list[float] = []
        equality: list[bool] = []
        blocks: list[tuple[int, int]] = []
        cost: Any = 0
        max_turn = lim.max_azimuth_rate * self._dt
        a_max = np.inf if cfg.azimuth_limit is None else cfg.azimuth_limit
        u_low = [-lim.max_azimuth_force / fu, -lim.max_bow_force / fu, -a_max]
        u_high = [lim.max_azimuth_force / fu, lim.max_bow_force / fu, a_max]
        for k in range(n):
            w += [zs[k], us[k]]
            lbw += [-np.inf] * nz + u_low
            ubw += [np.inf] * nz + u_high
            start = len(lbg)
            g.append(zs[k + 1] - step(zs[k], us[k], env_p))
            lbg += [0.0] * nz
            ubg += [0.0] * nz
            equality += [True] * nz
            if k == 0:
                g.append(zs[0] - p_z0)
                lbg += [0.0] * nz
                ubg += [0.0] * nz
                equality += [True] * nz
            g.append(us[k][2] - zs[k][8])
            lbg.append(-max_turn)
            ubg.append(max_turn)
            equality.append(False)
            if self._envelope is not None:
                g += self._envelope_margins(zs[k], us[k])
                lbg += [-np.inf, -np.inf]
                ubg += [0.0, 0.0]
                equality += [False, False]
            blocks.append((start, len(lbg)))
            du = us[k] - zs[k][6:9]
            cost += s_force * (du[0] ** 2 + du[1] ** 2) + s_alpha * du[2] ** 2
            zn = zs[k + 1]
            ref = p_ref[:, k]
            cost += q_pos * ((zn[0] - ref[0]) ** 2 + (zn[1] - ref[1]) ** 2)
            cost += q_psi * (zn[2] - ref[2]) ** 2
            if cfg.quay_clearance is not None or cfg.hook_clearance is not None:
                cost += self._quay_penalty(zn, ref[3] if cfg.hook_clearance is not None else 0)
        w.append(zs[n])
        lbw += [-np.inf] * nz
        ubw += [np.inf] * nz
        nlp = {
            "x": casadi.vertcat(*w),
            "p": casadi.vertcat(p_z0, casadi.vec(p_ref), env_p),
            "f": cost,
            "g": casadi.vertcat(*g),
        }
        return nlp, (lbw, ubw, lbg, ubg), equality, blocks

    def _quay_penalty(self, z: Any, hooks: Any) -> Any:
        """The soft quay clearance of a stage: w Σ max(0, m − c)², smoothed (scaled).

        Over the hull's vertices: c = max(offset, beyond) in the quay's frame, with beyond =
        max(0, −along) + max(0, along − length) the vertex's distance past the segment's ends
        along it: the offset from the quay line on the quay's stretch, and never more than the
        distance to the segment elsewhere, so the term acts only where the hull can touch the
        quay segment. Over the hooks, times ``hooks`` (the stage's parameter, 0 to 1): their
        offset less s_safety against ``hook_clearance``, the hold's lateral limit of eq. (21).
        Its weight follows the reference, not the hooks' own position along the quay, so the
        term pushes the hooks out and never holds the vessel back (measured along the segment,
        it held a vessel with its bow turned 8° in still 90 m before the berth, at the quay's
        start).
        """
        cfg, quay = self.config, self.task.port.quay

        def positive(x: Any) -> Any:
            return smooth_max(x, 0.0, SMOOTHING, casadi.sqrt)

        total: Any = 0
        if cfg.quay_clearance is not None:
            for vertex in hull_outline(z[0], z[1], z[2], self.task.loa, self.task.beam, casadi):
                along, offset = quay.coordinates(*vertex)
                beyond = positive(-along) + positive(along - quay.length)
                clearance = smooth_max(offset, beyond, SMOOTHING, casadi.sqrt)
                total += positive(cfg.quay_clearance - clearance) ** 2
        if cfg.hook_clearance is not None:
            criterion = self.task.criterion
            for hook in hook_positions(z[0], z[1], z[2], criterion, casadi):
                _, offset = quay.coordinates(*hook)
                margin = cfg.hook_clearance + criterion.safety_distance
                total += hooks * positive(margin - offset) ** 2
        return cfg.quay_clearance_weight * cfg.cost_scale * total

    @property
    def _reference_rows(self) -> int:
        """Rows of the NLP's reference parameter: x_r, y_r, ψ_r[, the hooks' weight]."""
        return 3 if self.config.hook_clearance is None else 4

    def _shaped(self, ref: np.ndarray, current: tuple[float, float]) -> np.ndarray:
        """The NLP's reference rows x_r, y_r, ψ_r[, hooks] (3 or 4, N).

        The offset berth, the crab heading, and the hook clearance's weight: both of the
        latter rise from 0 to 1 over the last ship length of the reference (a cosine ramp).
        """
        cfg = self.config
        rows = ref[1:, :3].T.copy()
        remaining = self.route.length * (1.0 - ref[1:, 4])
        near = 0.5 * (1.0 + np.cos(np.pi * np.minimum(remaining / self.task.loa, 1.0)))
        if cfg.hold_offset > 0.0:
            quay = self.task.port.quay
            rows[0] += cfg.hold_offset * near * quay.nx
            rows[1] += cfg.hold_offset * near * quay.ny
        if cfg.hook_clearance is not None:
            rows = np.vstack([rows, near])
        if cfg.crab:
            psi, u_d = rows[2], ref[1:, 3]
            north = u_d * np.cos(psi) - current[0]
            east = u_d * np.sin(psi) - current[1]
            crab = np.clip(
                wrap_angle(np.arctan2(east, north) - psi), -cfg.max_crab_angle, cfg.max_crab_angle
            )
            # Nil within L_h of the berth, rising to the full crab over the ship length before.
            span = np.clip((remaining - self._blend) / self.task.loa, 0.0, 1.0)
            far = 0.5 * (1.0 - np.cos(np.pi * span))
            rows[2] = psi + crab * far
        return rows

    def _heading_weight(self) -> float:
        """Q_ψ: ``turning_heading_weight`` where the bends cap the planned speed, else Q_ψ."""
        cfg, planned = self.config, self._planned
        turning = planned is not None and bool(planned.bend_distances)
        if turning and cfg.turning_heading_weight is not None:
            return cfg.turning_heading_weight
        return cfg.heading_weight

    def _at_station(self, rows: np.ndarray, now: float, env_p: list[float]) -> np.ndarray:
        """The reference rows moved to the hold station and heading, stage by stage.

        ``hold_station`` (``baselines.controllers.hold``): the pose chosen at the first
        hold-phase decision for the disturbance the NLP predicts with then, reached from the
        reference's own offset (``hold_offset``'s) and the berth heading along the ramp.
        """
        if self._hold_pose is None:
            lim = self.actuators
            holding = Holding(
                tuple(env_p[0:2]),
                tuple(env_p[2:4]),
                self._berth_model,
                self.world.vessel,
                self._model_hull,
                lim.max_azimuth_force,
                lim.max_bow_force,
            )
            self._hold_pose = hold_pose(self.task, self.world, self.config.hold_offset, holding)
            self._holding_since = now
        pose = self._hold_pose
        assert self._holding_since is not None  # set with the pose
        ramp = station_ramp(now - self._holding_since + self._dt * np.arange(1, rows.shape[1] + 1))
        quay = self.task.port.quay
        shift = (pose.offset - self.config.hold_offset) * ramp
        moved = rows.copy()
        moved[0] += shift * quay.nx
        moved[1] += shift * quay.ny
        moved[2] += pose.yaw * ramp
        return moved

    def _envelope_margins(self, z: Any, u: Any) -> list[Any]:
        """F_T − T_max(V) and −a T_max(−V) − F_T of a stage, in force units (both ≤ 0).

        V = u_r cos α + (v_r + l_T r) sin α is the propeller's axial inflow at the stage's start
        with its commanded angle, as the plant's ``HullForces.thrust`` forms it; a the astern
        factor. With a dead time or a thrust lag the command acts later than the stage whose
        inflow bounds it: a small mismatch against the plant's clamp, which stays the truth.
        """
        envelope, fu = self._envelope, self.config.force_unit
        assert envelope is not None
        inflow = axial_inflow(z[3], z[4], z[5], casadi.cos(u[2]), casadi.sin(u[2]), self._l_azimuth)
        ahead, astern = envelope.smooth_bounds(inflow, casadi.sqrt)
        return [u[0] - ahead / fu, -astern / fu - u[0]]

    def _solver_options(self) -> dict[str, Any]:
        """CasADi's nlpsol options for the configured solver."""
        cfg = self.config
        opts: dict[str, Any] = {"expand": True, "print_time": False, "error_on_fail": False}
        if cfg.solver == "ipopt":
            opts["ipopt"] = {
                "print_level": 0,
                "max_iter": cfg.max_iter,
                "tol": cfg.tol,
                "sb": "yes",
                "warm_start_init_point": "yes" if cfg.warm_start_multipliers else "no",
                "mu_strategy": "adaptive",
                "hessian_approximation": "exact",
            }
        else:
            opts["structure_detection"] = "auto"
            opts["equality"] = self._equality
            opts["fatrop"] = {
                "print_level": 0,
                "max_iter": cfg.max_iter,
                "tol": cfg.tol,
                "mu_init": 1e-1,
            }
        return opts

    # ---------------------------------------------------------------- control
    def reset(self) -> None:
        """Forget the previous plan and the episode's counters (call at an episode start)."""
        self._plan = None
        self._warm = None
        self._last_time = -math.inf
        self.stats = SolveStats()
        self.last_info = {}
        self.last_applied = None
        self._previous = None  # the estimator restarts from the next measurement
        self._holding_since = None
        self._hold_pose = None

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, None]:
        """The first input of the optimal plan for the env's current measurement.

        SB3's convention: an observation (28,) gives an action (3,), a batch (1, 28) an action
        (1, 3). The NMPC acts on the measurement of the env it was built on, so ``observation``
        must be that env's current one; anything else (another env instance, a normalised
        observation, a batch of several vessels) raises ``ValueError``. ``episode_start`` true,
        or the env's clock going back (a new episode), resets the warm start and the counters.
        """
        obs = np.asarray(observation)
        if self.members is not None:
            return self._predict_batch(obs, episode_start), None
        if obs.ndim == 2 and obs.shape[0] != 1:
            raise ValueError(
                f"NMPCPolicy on a single env controls one vessel, got a batch of {obs.shape[0]} "
                "observations: build it on the batched env (NMPCPolicy(gym.make_vec(..., "
                "vectorization_mode='vector_entry_point'))) or one per env "
                "(NMPCPolicy(venv.envs[i]))"
            )
        if episode_start is not None and np.any(episode_start):
            self.reset()
        return act_on_each(obs, self._act, "NMPCPolicy"), None

    def _predict_batch(self, observations: np.ndarray, episode_start: Any) -> np.ndarray:
        """Every vessel's action: each member on its vessel's ``measurement(i)``."""
        assert self.members is not None
        n = len(self.members)
        size = self.env.single_observation_space.shape[0]
        if observations.shape != (n, size):
            raise ValueError(
                f"NMPCPolicy on a batched env of {n} vessels: observations of shape "
                f"({n}, {size}), got {observations.shape}"
            )
        starts = np.zeros(n, dtype=bool) if episode_start is None else np.asarray(episode_start)
        actions = []
        for i, member in enumerate(self.members):
            if starts.ndim and starts[i]:
                member.reset()
            actions.append(member.act(self.env.measurement(i)))
        return np.array(actions, dtype=np.float32)

    def _act(self, observation: np.ndarray) -> np.ndarray:
        """The normalised action for the bound env's current measurement (checked against it)."""
        if self.env is None:
            raise ValueError(
                "NMPCPolicy.from_values: no env to measure; call act(measurement) instead"
            )
        expected = self.env.observe()
        if not np.allclose(observation, expected, rtol=1e-6, atol=1e-6):
            raise ValueError(
                "NMPCPolicy: the observation is not the current one of the env this policy was "
                "built on, so its measurement would steer another vessel. Build it on the env "
                "that is stepped (for a DummyVecEnv: NMPCPolicy(venv.envs[0])) and give it the "
                "raw observations (no VecNormalize)."
            )
        return self.act(self.env.measurement())

    def act(self, measurement: Measurement) -> np.ndarray:
        """The normalised action [a_T, a_B, a_α] for a measurement (``env.measurement()``)."""
        inputs = self.solve(measurement)
        lim = self.actuators
        action = np.array(
            [
                inputs[0] / lim.max_azimuth_force,
                inputs[1] / lim.max_bow_force,
                wrap_angle(inputs[2]) / math.pi,
            ]
        )
        return np.clip(action, -1.0, 1.0)

    def solve(self, measurement: Measurement | None = None) -> np.ndarray:
        """Solve the NMPC for a measurement; returns (F_T, F_B, α) [N, N, rad].

        Without one, the bound env's current measurement.
        """
        cfg = self.config
        if measurement is None:
            if self.env is None:
                raise ValueError("NMPCPolicy.from_values: solve() needs a measurement")
            measurement = self.env.measurement()
        m = measurement
        if m.time <= self._last_time:
            self.reset()  # a new episode: the previous plan means nothing
        self._last_time = m.time
        estimate = self._estimate(m)
        x0 = np.array(m.state if estimate is None else estimate.state, dtype=float)
        u_last = np.array(m.applied_input, dtype=float)
        if self._plan is not None:
            # The env wraps α; continue the plan's continuous angle instead.
            u_last[2] = self._last_alpha + wrap_angle(u_last[2] - self._last_alpha)
        env_p = self._surroundings(m, estimate)
        if self._planned is not None:
            self.profile = self._alongside(env_p)
        ref = reference_horizon(
            self.route,
            m.path_parameter,
            m.surge,
            x0[2],
            self.profile,
            self._dt,
            self._n,
            self._floor(m.surge_floor),
        )
        z0 = self._initial_state(m, x0, u_last)
        shaped = self._shaped(ref, (env_p[2], env_p[3]))  # the current the NLP predicts with
        if cfg.hold_station and m.holding:
            shaped = self._at_station(shaped, m.time, env_p)
        p = np.concatenate([z0, shaped.ravel(order="F"), env_p])
        guess = self._initial_guess(z0, ref)
        args: dict[str, Any] = {
            "x0": guess,
            "p": p,
            "lbx": self._lbw,
            "ubx": self._ubw,
            "lbg": self._lbg,
            "ubg": self._ubg,
        }
        if self._warm is not None and cfg.warm_start_multipliers:
            args["lam_x0"] = self._warm["lam_x"]
            args["lam_g0"] = self._warm["lam_g"]
        t0 = time.perf_counter()
        sol = _solve_interruptibly(self.solver, args)
        elapsed = (time.perf_counter() - t0) * 1e3
        st = self.solver.stats()
        ok = bool(st.get("success", False))
        iters = int(st.get("iter_count", -1))
        self.stats.solves += 1
        self.stats.times_ms.append(elapsed)
        self.stats.iterations.append(iters)
        if ok:
            w = np.array(sol["x"]).ravel()
            self._store(w, np.array(sol["lam_x"]).ravel(), np.array(sol["lam_g"]).ravel())
            assert self._plan is not None  # _store has just set it
            applied = self._plan[0].copy()
        else:
            self.stats.failures += 1
            applied = self._fallback(u_last)
        self._last_alpha = float(applied[2])
        self.last_applied = applied
        self._report(st, ok, iters, elapsed, ref, estimate)
        return applied

    def _alongside(self, env_p: list[float]) -> Any:
        """The planned profile with u_side for the disturbance the NLP predicts with."""
        planned, half = self._planned, self.world.plant.bow_half_speed
        assert planned is not None
        if half is None:
            return planned
        lim = self.actuators
        hold = station_keeping(
            self.task.port.berth_heading,
            env_p[0:2],
            env_p[2:4],
            self._berth_model,
            self.world.vessel,
            self._model_hull,
            lim.max_azimuth_force,
            lim.max_bow_force,
        )
        fraction = abs(hold.bow_force) / lim.max_bow_force
        speed = alongside_speed(fraction, half, planned.cruise_speed)
        return with_alongside(planned, speed, self.task.loa)

    def _surroundings(self, m: Measurement, estimate: Any) -> list[float]:
        """The NLP's disturbance parameters: wind, current, q_x, q_y, q_n[, the lumped force].

        With the estimator: the anemometer's wind (or none), the estimated current and force
        and the nominal wind constants; else the measurement's disturbance (or calm water
        without ``know_disturbance``) and its episode's wind constants.
        """
        d = m.disturbance
        if estimate is not None:
            wind = d.wind if self.config.anemometer else (0.0, 0.0)
            return [*wind, *estimate.current, *self._q_nominal, *estimate.force]
        c = ModelCoefficients.from_params(self.world.vessel, d.coefficients)
        if self.config.know_disturbance:
            return [*d.wind, *d.current, c.q_x, c.q_y, c.q_n]
        return [0.0, 0.0, 0.0, 0.0, c.q_x, c.q_y, c.q_n]

    def _report(
        self, st: dict[str, Any], ok: bool, iters: int, elapsed: float, ref: Any, estimate: Any
    ) -> None:
        """``last_info`` of the latest solve (and of the estimate it started from)."""
        self.last_info = {
            "solver_status": st.get("return_status", "unknown"),
            "solver_success": ok,
            "solver_iterations": iters,
            "solve_time_ms": elapsed,
            "solver_failures": self.stats.failures,
            "solves": self.stats.solves,
            "reference": ref,
        }
        if estimate is not None:
            assert self.estimator is not None
            self.last_info.update(
                estimate_state=estimate.state,
                estimate_current=estimate.current,
                estimate_force=estimate.force,
                covariance_trace=estimate.covariance_trace,
                nis=estimate.nis,
                estimator_diverged=estimate.diverged,
                estimator_resets=self.estimator.resets,
            )

    def _floor(self, env_floor: float) -> float:
        """The creep floor of the reference: the env's, or the ``creep`` setting's."""
        mode = self.config.creep
        if mode == "env":
            return env_floor
        return self.profile.creep_speed if mode == "on" else NO_FLOOR

    def _estimate(self, m: Any) -> Any:
        """The estimator's update for the measurement ``m`` (None without an estimator).

        ``mooring_gym.estimation.feed``: the input that acted over the last interval, from the
        previous measurement of the episode.
        """
        if self.estimator is None:
            return None
        prev, self._previous = self._previous, m
        return feed(self.estimator, prev, m, self._q_nominal)

    # -------------------------------------------------------------- internals
    def _initial_state(self, m: Any, x0: np.ndarray, u_last: np.ndarray) -> np.ndarray:
        """z_0: the state, the last command, the actual thrusts and pending commands.

        The last two as the stage model has them; the pending angles are unwrapped next to the
        last angle. With a dead time the last command is the newest pending one, not the acting
        one.
        """
        fu = self.config.force_unit
        pending = []
        angle = u_last[2]
        for f_t, f_b, alpha in m.pending[-self._delay :] if self._delay else []:
            angle = angle + wrap_angle(alpha - angle)
            pending += [f_t / fu, f_b / fu, angle]
        last = pending[-3:] if pending else [u_last[0] / fu, u_last[1] / fu, u_last[2]]
        z0 = [*x0, *last]
        if self._lag:
            z0 += [m.thrust[0] / fu, m.thrust[1] / fu]
        return np.array(z0 + pending)

    def _initial_guess(self, z0: np.ndarray, ref: np.ndarray) -> np.ndarray:
        """Shifted previous solution, or (first call) the reference with zero-change inputs."""
        if self._warm is not None:
            return self._warm["w"]
        n, st = self._n, self._stage
        w = np.zeros(self._nw)
        for k in range(n + 1):
            zk = z0.copy()
            zk[0:3] = ref[k, :3]
            w[k * st : k * st + self._nz] = zk
            if k < n:
                w[k * st + self._nz : k * st + st] = z0[6:9]
        return w

    def _store(self, w: np.ndarray, lam_x: np.ndarray, lam_g: np.ndarray) -> None:
        """Keep the plan and a one-stage-shifted copy of the solution for the next warm start."""
        n, st, fu = self._n, self._stage, self.config.force_unit
        u = np.array([w[k * st + self._nz : k * st + st] for k in range(n)])
        self._plan = np.column_stack([u[:, 0] * fu, u[:, 1] * fu, u[:, 2]])
        self._warm = self._shifted({"w": w, "lam_x": lam_x, "lam_g": lam_g})

    def _shifted(self, warm: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """A primal-dual point moved one stage on, the last stage repeated.

        The primal point and the bound multipliers move by one stage of w. The constraint
        multipliers move by one stage block of g; the new initial condition's multipliers (the
        costate of the new z_0, which was z_1) are the old first dynamics gap's.
        """
        st = self._stage
        lam_g = warm["lam_g"]
        blocks = [lam_g[a:b] for a, b in self._g_blocks]
        if len(blocks) > 1:  # a one-stage horizon has nothing to shift
            first, second = blocks[0], blocks[1]
            nz = self._nz
            head = [second[:nz], first[:nz], second[nz:]]  # gap, initial condition, rate
            lam_g = np.concatenate([*head, *blocks[2:], blocks[-1]])
        return {
            "w": np.concatenate([warm["w"][st:], warm["w"][-st:]])[: self._nw],
            "lam_x": np.concatenate([warm["lam_x"][st:], warm["lam_x"][-st:]])[: self._nw],
            "lam_g": lam_g,
        }

    def _fallback(self, u_last: np.ndarray) -> np.ndarray:
        """Apply the next input of the previous plan and shift it; hold the last input if none."""
        if self._plan is None or len(self._plan) < 2:
            return u_last.copy()
        self._plan = np.vstack([self._plan[1:], self._plan[-1:]])
        if self._warm is not None:
            self._warm = self._shifted(self._warm)
        return self._plan[0].copy()


def check_policy(kind: str, argument: str, nmpc_options: dict[str, Any]) -> None:
    """``--policy nmpc``: its options make an :class:`NMPCConfig` (ValueError otherwise)."""
    nmpc_config(nmpc_options)


def build_policy(kind: str, argument: str, env: Any, seed: int | None, nmpc_options: Any) -> Any:
    """``--policy nmpc``: the NMPC of ``env`` with the given options (:func:`nmpc_config`)."""
    return NMPCPolicy(env, nmpc_config(nmpc_options))
