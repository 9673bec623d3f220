"""The tracking task of RotorManeuver-v0: reference, action and observation encoding, reward,
termination (the Task of dm_control's Physics/Task split; the plant is the Physics).

:class:`TrackingTask` knows nothing of the plant and can be tested without one: given the
physical outputs and controls of a window it says what the agent observes, what the window
earns and whether the episode ends. The env (:mod:`rotorgym.envs.rotor_maneuver`) composes a
plant with a task; agents that work in physical units (the MPC) read the same task object
(:class:`rotorgym.interfaces.TaskView`) instead of decoding observations.

Action: float32 in [-1, 1], flat, shape (5 K,) with K = :attr:`TrackingTask.action_nodes`
(``action_mode="hold"``: K = 1, the controls at the window end, reached by a first-order hold
from the previous command; ``"profile"``: the controls at K nodes inside the window, node after
node, ``[u_1 (5) | u_2 (5) | ...]``). The space is flat in every mode because RL libraries
expect a vector action (SB3's action noise, squashing and replay buffers are built on
``prod(shape)`` or on the last axis). Physical control = ``u_trim + action x ACTION_HALF_RANGE``,
clipped to the vehicle's control limits; ``u_trim`` is the reference's starting trim.

Observation (float32, clipped to +-:data:`OBS_LIMIT`)::

    [ (y - y*(t)) / S (7) | (y - y_trim)[1:] / OBS_STATE_SCALES (6) | (u - u_trim) / ACTION_HALF_RANGE (5)
    | preview: (y*(t + k dt) - y*(t)) / S, k = 1..K (7 K) | t / T (1) ]

with S the tracking-weight deviation scales (:class:`rotorgym.mpc.tracking_cost.TrackingWeights`).

Reward: minus the paper's tracking cost ``integral of ||y - y*||^2_S + ||udot||^2_R dt`` over
the window (the MPC's objective, so RL and MPC optimize the same thing); on termination an
extra ``-termination_penalty_per_s`` times the maneuver time left, so that ending early never pays.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property, lru_cache

import numpy as np
from gymnasium import spaces
from numpy.typing import ArrayLike, NDArray

from rotorgym.checks import positive, real
from rotorgym.interfaces import Reference
from rotorgym.mpc.horizon import ColumnInterpolation, reference_on_horizon
from rotorgym.mpc.tracking_cost import TrackingWeights, window_cost
from rotorgym.reduced.conventions import IOMEGA, ITHETA, IZ, N_U, N_Y
from rotorgym.vehicle import Vehicle

# Half ranges of the normalized action around the episode's trim controls (rad, rad, rad,
# rad, W): +-12 deg collective, +-15 deg tail collective, +-10 deg lateral and +-12 deg
# longitudinal cyclic, +-1.5 MW power. Wide enough for the library's aggressive maneuvers
# (a minimum-time plan rides the vehicle's control limits); the vehicle's absolute control
# limits clip on top.
ACTION_HALF_RANGE = np.array([np.radians(12.0), np.radians(15.0), np.radians(10.0), np.radians(12.0), 1.5e6])
# Scales of the observation's state deviations from trim (z, vx, vz, theta, q, Omega).
OBS_STATE_SCALES = np.array([20.0, 10.0, 5.0, 0.2, 0.3, 1.0])
OBS_LIMIT = 100.0
ACTION_MODES = ("hold", "profile")
# window grids whose reference rows a task keeps (TrackingTask.step_references): a maneuver's
# episodes fly the same grids, a few hundred of them; the cap bounds a plant whose grid drifts
REFERENCE_MEMO_WINDOWS = 4096


def _pair(value: object, name: str) -> tuple[float, float]:
    if not isinstance(value, (tuple, list)) or len(value) != 2:
        raise ValueError(f"{name} must be a pair of numbers, got {value!r}")
    return real(value[0], name), real(value[1], name)


def observation_size(preview_nodes: int) -> int:
    """Length of the observation vector with ``preview_nodes`` preview nodes."""
    return N_Y + (N_Y - 1) + N_U + preview_nodes * N_Y + 1


@dataclass(frozen=True)
class TerminationLimits:
    """Limits that end an episode (``info["termination"]`` names the one crossed).

    Attributes
    ----------
    ground_clearance_m : minimum height z (m).
    rotor_speed_fraction : (min, max) of Omega / Omega_nominal.
    max_abs_pitch_rad : attitude limit (rad).
    load_factor : (min, max) of the window-mean load factor (the maneuver load; a
        comprehensive plant's N/rev vibration, reported in ``info["diagnostics"]``, averages out).
    max_position_error_m : (along-track, height) distance from the reference that counts as lost (m).
    """

    ground_clearance_m: float = 0.0
    rotor_speed_fraction: tuple[float, float] = (0.85, 1.12)
    max_abs_pitch_rad: float = float(np.radians(45.0))
    load_factor: tuple[float, float] = (-0.5, 3.5)
    max_position_error_m: tuple[float, float] = (200.0, 60.0)

    def __post_init__(self) -> None:
        real(self.ground_clearance_m, "limits.ground_clearance_m")
        positive(self.max_abs_pitch_rad, "limits.max_abs_pitch_rad")
        for name in ("rotor_speed_fraction", "load_factor"):
            lo, hi = _pair(getattr(self, name), f"limits.{name}")
            if not lo < hi:
                raise ValueError(f"limits.{name} must be (min, max) with min < max, got {(lo, hi)}")
        along, height = _pair(self.max_position_error_m, "limits.max_position_error_m")
        positive(along, "limits.max_position_error_m")
        positive(height, "limits.max_position_error_m")

    def check(self, y: NDArray[np.float64], y_ref: NDArray[np.float64], load_factor: float,
              omega_nominal_rad_s: float) -> str | None:
        """Name of the first limit crossed by outputs ``y`` (7,) against ``y_ref`` (7,), or None."""
        if y[IZ] < self.ground_clearance_m:
            return "ground_contact"
        frac = y[IOMEGA] / omega_nominal_rad_s
        if not self.rotor_speed_fraction[0] <= frac <= self.rotor_speed_fraction[1]:
            return "rotor_speed"
        if abs(y[ITHETA]) > self.max_abs_pitch_rad:
            return "attitude"
        if not self.load_factor[0] <= load_factor <= self.load_factor[1]:
            return "load_factor"
        if abs(y[0] - y_ref[0]) > self.max_position_error_m[0] or abs(y[IZ] - y_ref[IZ]) > self.max_position_error_m[1]:
            return "off_track"
        return None

    def first_crossed(self, y: NDArray[np.float64], y_ref: NDArray[np.float64], load_factor: float,
                      omega_nominal_rad_s: float) -> str | None:
        """:meth:`check` on every row of ``y``, ``y_ref`` (n, 7): the first limit crossed at the
        earliest row that crosses one, or None. The rows are screened at once; only a row
        that crosses is checked again to name the limit in :meth:`check`'s order."""
        frac = y[:, IOMEGA] / omega_nominal_rad_s
        crossed = ((y[:, IZ] < self.ground_clearance_m)
                   | ~((self.rotor_speed_fraction[0] <= frac) & (frac <= self.rotor_speed_fraction[1]))
                   | (np.abs(y[:, ITHETA]) > self.max_abs_pitch_rad)
                   | (np.abs(y[:, 0] - y_ref[:, 0]) > self.max_position_error_m[0])
                   | (np.abs(y[:, IZ] - y_ref[:, IZ]) > self.max_position_error_m[1]))
        if not self.load_factor[0] <= load_factor <= self.load_factor[1]:
            crossed[:] = True
        rows = np.flatnonzero(crossed)
        return self.check(y[rows[0]], y_ref[rows[0]], load_factor, omega_nominal_rad_s) if rows.size else None


def control_profile(u_prev: NDArray[np.float64], nodes_u: NDArray[np.float64],
                    n_substeps: int) -> NDArray[np.float64]:
    """Piecewise-linear control profile (n_substeps + 1, 5) over one window.

    ``nodes_u`` (K, 5) are the controls at ``t0 + (k + 1) T / K``; the profile starts at
    ``u_prev`` (the last applied control: continuity across windows) and interpolates
    linearly between nodes (first-order hold). ``n_substeps`` must be a multiple of K.
    """
    k = nodes_u.shape[0]
    if n_substeps % k:
        raise ValueError(f"the plant's {n_substeps} substeps per window are not a multiple of {k} profile nodes")
    return _profile_interpolation(k, n_substeps)(np.vstack([u_prev, nodes_u]))


@lru_cache(maxsize=16)
def _profile_interpolation(k: int, n_substeps: int) -> ColumnInterpolation:
    """The first-order hold's grid: the same every window, so its knot search is done once
    (``interpolate_columns`` on these grids gives the same numbers)."""
    return ColumnInterpolation(np.linspace(0.0, 1.0, n_substeps + 1), np.linspace(0.0, 1.0, k + 1))


@dataclass(frozen=True)
class TrackingTask:
    """Track ``reference`` window by window (module docstring for the encodings and the reward).

    Parameters
    ----------
    reference : the trajectory to track (:class:`rotorgym.interfaces.Reference`).
    control_min, control_max : (5,) absolute control limits (the vehicle's; power 0 to its limit).
    omega_nominal_rad_s : nominal rotor speed (rad/s), the scale of the rotor-speed limit.
    action_mode : "hold" or "profile"; profile_nodes : K for "profile" (1 for "hold").
    preview_s, preview_nodes : reference preview in the observation.
    weights : tracking weights (shared with the MPC).
    limits : termination limits; termination_penalty_per_s : penalty per second of maneuver
        left at termination.
    window_s : steering window (s).
    """

    reference: Reference
    control_min: NDArray[np.float64]
    control_max: NDArray[np.float64]
    omega_nominal_rad_s: float
    action_mode: str = "hold"
    profile_nodes: int = 1
    preview_s: float = 2.0
    preview_nodes: int = 10
    weights: TrackingWeights = field(default_factory=TrackingWeights)
    limits: TerminationLimits = field(default_factory=TerminationLimits)
    termination_penalty_per_s: float = 50.0
    window_s: float = 0.2

    def __post_init__(self) -> None:
        if self.action_mode not in ACTION_MODES:
            raise ValueError(f"action_mode must be 'hold' or 'profile', got {self.action_mode!r}")
        if self.action_mode == "hold" and self.profile_nodes != 1:
            object.__setattr__(self, "profile_nodes", 1)

    # ------------------------------------------------------------------ derived quantities
    @property
    def y_trim(self) -> NDArray[np.float64]:
        """(7,) the reference's starting state."""
        return np.array(self.reference.y[0], float)

    @property
    def u_trim(self) -> NDArray[np.float64]:
        """(5,) the action centre: the reference's starting trim controls."""
        return np.array(self.reference.u[0], float)

    @property
    def duration_s(self) -> float:
        return float(self.reference.duration_s)

    @property
    def n_y(self) -> int:
        """Number of states of ``y`` and ``y*`` (7; 13 in :class:`rotorgym.envs.task6.TrackingTask6`)."""
        return N_Y

    @property
    def dof(self) -> int:
        """Degrees of freedom of the task (3: longitudinal; 6 in the 6-DOF task)."""
        return 3

    @cached_property
    def n_steps(self) -> int:
        """Windows until the maneuver's end (the episode truncates there; read every step)."""
        return int(np.ceil(self.duration_s / self.window_s - 1e-9))

    @property
    def action_nodes(self) -> int:
        """K, the control nodes per window an action holds (1 in hold mode)."""
        return self.profile_nodes

    @property
    def action_shape(self) -> tuple[int, ...]:
        """``(5 K,)``: the K nodes' five controls, node after node."""
        return (self.profile_nodes * N_U,)

    @property
    def preview_times_s(self) -> NDArray[np.float64]:
        return self._observation_times_s[1:]

    @cached_property
    def _observation_times_s(self) -> NDArray[np.float64]:
        """0 and the preview's offsets (s): the times an observation reads the reference at."""
        return np.linspace(0.0, self.preview_s, self.preview_nodes + 1)

    # Arrays the step reads every window, built once per task (the task is frozen; a new
    # reference makes a new task): converting the tuples and copying the reference's rows
    # each step cost more than the arithmetic they feed. Never handed out (the properties
    # above return copies).
    @cached_property
    def _u_centre(self) -> NDArray[np.float64]:
        return self.u_trim

    @cached_property
    def _y_start(self) -> NDArray[np.float64]:
        return self.y_trim

    @cached_property
    def _error_scales(self) -> NDArray[np.float64]:
        """S, the deviation scales of the observation's tracking error."""
        return np.asarray(self.weights.state_scales, float)

    def action_space(self) -> spaces.Box:
        return spaces.Box(-1.0, 1.0, shape=self.action_shape, dtype=np.float32)

    def observation_space(self) -> spaces.Box:
        return spaces.Box(-OBS_LIMIT, OBS_LIMIT, shape=(observation_size(self.preview_nodes),), dtype=np.float32)

    def with_reference(self, reference: Reference) -> TrackingTask:
        """The same task on another reference (e.g. a re-plan)."""
        return replace(self, reference=reference)

    # ------------------------------------------------------------------ actions
    def encode_action(self, u_nodes: ArrayLike) -> NDArray[np.float32]:
        """Normalized action (``action_shape``) for physical controls ``u_nodes``, clipped to the box."""
        u = np.asarray(u_nodes, dtype=float)
        if u.size != int(np.prod(self.action_shape)):
            raise ValueError(f"u_nodes must hold {self.action_shape} controls, got shape {u.shape}")
        a = (u.reshape(-1, N_U) - self.u_trim) / ACTION_HALF_RANGE
        return np.clip(a, -1.0, 1.0).astype(np.float32).reshape(self.action_shape)

    def controls(self, action: ArrayLike) -> tuple[NDArray[np.float64], bool]:
        """Physical controls (K, 5) of an action, and whether the action left the box.

        Raises
        ------
        ValueError : wrong shape, NaN/inf entries, or a non-real dtype (complex, bool, text):
            an action is real numbers, and a complex one would silently lose its imaginary part.
        """
        raw = np.asarray(action)
        if raw.dtype.kind not in "fiu":
            raise ValueError(f"action must hold real numbers, got dtype {raw.dtype}")
        a = raw.astype(float)
        if a.shape != self.action_shape:
            raise ValueError(f"action must have shape {self.action_shape}, got {a.shape}")
        if not np.isfinite(a).all():
            raise ValueError("action contains NaN or infinite values")
        clipped = bool((np.abs(a) > 1.0).any())
        a = _clip(a, -1.0, 1.0).reshape(self.profile_nodes, N_U)
        return _clip(self._u_centre + a * ACTION_HALF_RANGE, self.control_min, self.control_max), clipped

    # ------------------------------------------------------------------ observation
    def reference_at(self, t_s: ArrayLike) -> NDArray[np.float64]:
        """``y*(t)`` (n, 7), continued past the maneuver's end in its final steady flight."""
        return reference_on_horizon(self.reference, np.atleast_1d(np.asarray(t_s, float)))

    def step_references(self, t_window_s: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(y*(t_window_s), y* at the next observation's times)``: the window's reference
        (n + 1, 7) for the reward and the limits, and the rows :meth:`observation_from`
        reads at the window's end, evaluated in one pass (the reference is evaluated point by
        point, so these are the numbers of two separate :meth:`reference_at` calls).

        Every episode flies the same window grids (``t`` starts at 0 and advances by the
        plant's grid), so the rows are kept per grid (:data:`REFERENCE_MEMO_WINDOWS` grids at
        most, keyed by the grid's bytes: an exact match only) and copied out: the
        interpolation cost more than the compiled window.
        """
        key = t_window_s.tobytes()
        memo = self._reference_memo
        hit = memo.get(key)
        if hit is None:
            n1 = len(t_window_s)
            y_refs = self.reference_at(np.concatenate([t_window_s, t_window_s[-1] + self._observation_times_s]))
            hit = (y_refs[:n1], y_refs[n1:])
            if len(memo) < REFERENCE_MEMO_WINDOWS:
                memo[key] = hit
        return hit[0].copy(), hit[1].copy()

    @cached_property
    def _reference_memo(self) -> dict[bytes, tuple[NDArray[np.float64], NDArray[np.float64]]]:
        return {}

    def observation(self, t_s: float, y: NDArray[np.float64], u: NDArray[np.float64]) -> NDArray[np.float32]:
        """The observation at time ``t_s`` of outputs ``y`` (7,) with applied controls ``u`` (5,)."""
        return self.observation_from(t_s, y, u, self.reference_at(t_s + self._observation_times_s))

    def observation_from(self, t_s: float, y: NDArray[np.float64], u: NDArray[np.float64],
                         y_refs: NDArray[np.float64]) -> NDArray[np.float32]:
        """:meth:`observation` given the reference at ``t_s`` and the preview times, ``y_refs``
        (1 + K, 7) (now, then the preview; :meth:`step_references`)."""
        y_now, preview = y_refs[0], y_refs[1:]
        scales = self._error_scales
        err = (y - y_now) / scales
        rel = (y[1:] - self._y_start[1:]) / OBS_STATE_SCALES
        uu = (u - self._u_centre) / ACTION_HALF_RANGE
        prev = ((preview - y_now[None, :]) / scales[None, :]).ravel()
        obs = np.concatenate([err, rel, uu, prev, [min(t_s / self.duration_s, 1.0)]])
        return _clip(obs, -OBS_LIMIT, OBS_LIMIT).astype(np.float32)

    # ------------------------------------------------------------------ reward and termination
    def window_reward(self, t_s: NDArray[np.float64], y: NDArray[np.float64], u: NDArray[np.float64],
                      y_reference: NDArray[np.float64] | None = None) -> tuple[float, float, float]:
        """``(reward, tracking_cost, rate_cost)`` of a window flown on grid ``t_s`` (n + 1,)
        with outputs ``y`` (n + 1, 7) and controls ``u`` (n + 1, 5); the termination penalty
        is separate (:meth:`termination_penalty`)."""
        y_ref = self.reference_at(t_s) if y_reference is None else y_reference
        if _plain_window(t_s, y, y_ref, u):
            track, rate = _window_cost_2d(t_s, y, y_ref, u, self._s_weights, self._r_weights)
        else:  # anything else goes through the checks of the shared definition
            track, rate = window_cost(t_s, y, y_ref, u, self.weights)
        return -(track + rate), track, rate

    @cached_property
    def _s_weights(self) -> NDArray[np.float64]:
        return self.weights.S_of(N_Y)

    @cached_property
    def _r_weights(self) -> NDArray[np.float64]:
        return self.weights.R

    def termination(self, y: NDArray[np.float64], y_reference: NDArray[np.float64],
                    load_factor: float) -> str | None:
        """The first limit crossed on the window's grid (``y``, ``y_reference`` (n + 1, 7)), or None."""
        return self.limits.first_crossed(y, y_reference, load_factor, self.omega_nominal_rad_s)

    def termination_penalty(self, t_s: float) -> float:
        """Penalty (>= 0) for an episode that ends at ``t_s``: the rate times the time left."""
        return self.termination_penalty_per_s * max(self.duration_s - t_s, 0.0)


def _plain_window(t_s: object, y: object, y_ref: object, u: object) -> bool:
    """True for the env's own window: float64 arrays (n + 1,), (n + 1, 7), (n + 1, 7), (n + 1, 5)."""
    if not (isinstance(t_s, np.ndarray) and isinstance(y, np.ndarray) and isinstance(y_ref, np.ndarray)
            and isinstance(u, np.ndarray)):
        return False
    n1 = t_s.shape[0]
    return (t_s.dtype == y.dtype == y_ref.dtype == u.dtype == np.float64 and t_s.ndim == 1 and n1 >= 2
            and y.shape == y_ref.shape == (n1, N_Y) and u.shape == (n1, N_U))


def _window_cost_2d(t: NDArray[np.float64], y: NDArray[np.float64], y_ref: NDArray[np.float64],
                    u: NDArray[np.float64], s: NDArray[np.float64], r: NDArray[np.float64]) -> tuple[float, float]:
    """:func:`rotorgym.mpc.tracking_cost.window_cost` of a checked 2-D window (:func:`_plain_window`)
    with its weights ``S`` (7,) and ``R`` (5,) built once: the same operations on the same
    arrays in the same order, so the same bits (its argument checks and weight vectors cost
    several times the arithmetic, once per step)."""
    dt = np.diff(t)
    m_track = ((y - y_ref) ** 2) @ s
    track = float(np.sum(0.5 * (m_track[1:] + m_track[:-1]) * dt))
    udot = np.diff(u, axis=0) / dt[:, None]
    rate = float(np.sum(((udot**2) @ r) * dt))
    return track, rate


def _clip(a: NDArray[np.float64], lo: ArrayLike, hi: ArrayLike) -> NDArray[np.float64]:
    """``np.clip`` without its dispatch layers (a few microseconds a call, several calls a
    step): the same numbers, NaN included (both propagate it)."""
    return np.minimum(np.maximum(a, lo), hi)


def vehicle_control_limits(vehicle: Vehicle) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Absolute control limits (5,) of a :class:`rotorgym.vehicle.Vehicle` (power 0 to the
    deliverable limit)."""
    lim = vehicle.limits
    lo = np.array([lim.collective_min_rad, lim.tail_collective_min_rad, -lim.cyclic_max_rad,
                   -lim.cyclic_max_rad, 0.0])
    hi = np.array([lim.collective_max_rad, lim.tail_collective_max_rad, lim.cyclic_max_rad,
                   lim.cyclic_max_rad, vehicle.drivetrain.power_limit_W])
    return lo, hi
