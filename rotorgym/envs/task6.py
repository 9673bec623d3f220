"""The tracking task in six degrees of freedom (``dof=6``): the 2-D task plus the lateral and directional states.

:class:`TrackingTask6` is :class:`rotorgym.envs.task.TrackingTask` on the 13 states of
:mod:`rotorgym.reduced.conventions`, ``[x, z, vx, vz, theta, q, Omega, y, vy, phi, psi, p, r]``.
Actions are the 2-D task's (the same five controls, the same half ranges); the action centre
``u_trim`` is the *plant's* straight-flight trim at the reference's start (``action_centre``:
:func:`rotorgym.reduced.trim6.trim_straight` on the reduced 6-DOF plant, the comprehensive
plant's full-configuration periodic trim on that one), so zero action is the plant's steady
flight.

Observation (float32, clipped to +-``OBS_LIMIT``), ``31 + 13 K`` entries::

    [ e(y, y*(t)) / S (13)
    | (y_h - y_h,trim)[z, vx, vz, theta, q, Omega, vy, phi, p, r] / OBS_STATE_SCALES_6DOF (10) | sin psi, cos psi (2)
    | (u - u_trim) / ACTION_HALF_RANGE (5)
    | preview: P(t)(y*(t + k dt) - y*(t)) / S, k = 1..K (13 K) | t / T (1) ]

``e`` is the tracking error the MPC weighs, :func:`rotorgym.mpc.tracking_cost.tracking_error`:
``y - y*`` with the horizontal position error in the reference's heading frame (along and
across its nose: in a turn a timing error is not a track error) and the heading error wrapped
to ``(-pi, pi]`` (a vehicle one turn ahead of its reference is on heading); the observation
turns the ground-velocity error into that frame too (the cost weighs vx and vy errors alike by
default, so the cost of the observed error is the cost's). ``S`` is the
tracking weights' thirteen scales (:meth:`rotorgym.mpc.tracking_cost.TrackingWeights.scales`).
``y_h`` has the ground velocity ``(vx, vy)`` in the vehicle's own heading frame (forward and
left of its nose), so that the trim block reads the same on every heading; the heading itself
enters as ``(sin psi, cos psi)``, continuous through +-180 deg. ``P(t)`` turns the preview's
position and velocity changes into the reference's heading frame at ``t`` and wraps its
heading change. Positions x and y enter only as errors and changes, so the observation does
not depend on where, or in which direction, the maneuver is flown.

Reward: minus the MPC's tracking cost over the window,
:func:`rotorgym.mpc.tracking_cost.window_cost` on the thirteen states with the env's
``weights`` (the same function, frame and weights as the tracker's objective, so RL and MPC
optimize the same thing in 3-D as in 2-D); the termination penalty as in 2-D. Termination: the
2-D limits (:class:`rotorgym.envs.task.TerminationLimits`) and :class:`LateralLimits` (bank
attitude, cross-track error, heading error), whichever is crossed first on the window's grid.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np
from gymnasium import spaces
from numpy.typing import ArrayLike, NDArray

from rotorgym.checks import positive
from rotorgym.envs.task import ACTION_HALF_RANGE, OBS_LIMIT, OBS_STATE_SCALES, TrackingTask
from rotorgym.interfaces import Reference
from rotorgym.mpc.tracking_cost import tracking_error, window_cost, wrap_angle
from rotorgym.reduced.conventions import IPHI, IPSI, IVX, IVY, IVZ, IX, IY, IZ, N_Y6

# Scales of the trim deviations of vy (left of the nose), phi, p, r in the observation (as vx, theta, q).
OBS_LATERAL_SCALES = np.array([10.0, 0.2, 0.3, 0.3])
OBS_STATE_SCALES_6DOF = np.concatenate([OBS_STATE_SCALES, OBS_LATERAL_SCALES])
_TRIM_ROWS = np.array([1, 2, 3, 4, 5, 6, IVY, IPHI, 11, 12])  # z .. Omega, vy, phi, p, r


_POSITION_AND_VELOCITY = ((IX, IY), (IVX, IVY))
_VELOCITY = ((IVX, IVY),)


def _rotate_pairs(d: NDArray[np.float64], psi: ArrayLike,
                  pairs: tuple[tuple[int, int], ...] = _POSITION_AND_VELOCITY) -> NDArray[np.float64]:
    """``d`` (..., 13) with its horizontal ``pairs`` (default (x, y) and (vx, vy)) turned from
    the earth frame into the frame of heading ``psi`` (forward, left of the nose)."""
    out = np.array(d, float)
    c, s = np.cos(psi), np.sin(psi)
    for i, j in pairs:
        a, b = out[..., i].copy(), out[..., j]
        out[..., i], out[..., j] = c * a + s * b, -s * a + c * b
    return out


def _change_in_heading_frame(y_later: NDArray[np.float64], y_now: NDArray[np.float64]) -> NDArray[np.float64]:
    """``y_later - y_now`` (K, 13) with the position and velocity changes in the heading frame
    of ``y_now`` (13,) and the heading change wrapped."""
    d = _rotate_pairs(np.asarray(y_later, float) - y_now[None, :], y_now[IPSI])
    d[:, IPSI] = wrap_angle(d[:, IPSI])
    return d


def observation_size6(preview_nodes: int) -> int:
    """Length of the 6-DOF observation with ``preview_nodes`` preview nodes: ``31 + 13 K``."""
    return N_Y6 + len(_TRIM_ROWS) + 2 + len(ACTION_HALF_RANGE) + preview_nodes * N_Y6 + 1


@dataclass(frozen=True)
class LateralLimits:
    """Lateral-directional limits that end a 6-DOF episode (our choices).

    Attributes
    ----------
    max_abs_bank_rad : bank attitude limit (rad; default 60 deg, twice the library's 30 deg
        bank bands; ``info["termination"] == "attitude"``, as the pitch limit).
    max_lateral_error_m : cross-track error (across the reference's nose, as the tracking cost
        measures it) that counts as lost (m; default 60 m, the 2-D height limit; ``"off_track"``).
    max_heading_error_rad : wrapped ``|psi - psi*|`` (rad; default 45 deg, the pitch limit's
        angle; ``"heading"``).
    """

    max_abs_bank_rad: float = float(np.radians(60.0))
    max_lateral_error_m: float = 60.0
    max_heading_error_rad: float = float(np.radians(45.0))

    def __post_init__(self) -> None:
        for name in ("max_abs_bank_rad", "max_lateral_error_m", "max_heading_error_rad"):
            object.__setattr__(self, name, positive(getattr(self, name), f"lateral_limits.{name}"))

    def first_crossed(self, y: NDArray[np.float64], y_ref: NDArray[np.float64]) -> tuple[int, str] | None:
        """``(row, name)`` of the first row of ``y``, ``y_ref`` (n, 13) that crosses a limit, or None."""
        err = tracking_error(y, y_ref)
        bank = np.abs(y[:, IPHI]) > self.max_abs_bank_rad
        lateral = np.abs(err[:, IY]) > self.max_lateral_error_m
        heading = np.abs(err[:, IPSI]) > self.max_heading_error_rad
        rows = np.flatnonzero(bank | lateral | heading)
        if not rows.size:
            return None
        k = int(rows[0])
        return k, "attitude" if bank[k] else ("off_track" if lateral[k] else "heading")


def reference_on_horizon6(reference: Reference, t_s: ArrayLike) -> NDArray[np.float64]:
    """``y*(t)`` (n, 13), continued past the maneuver's end in its final steady flight: the
    position advances at the final earth velocity (x, y and z), everything else holds."""
    t = np.asarray(t_s, float).ravel()
    end = float(reference.duration_s)
    y_all = np.asarray(reference.y_at(np.append(np.minimum(t, end), end)), float).reshape(t.size + 1, N_Y6)
    y, y_end = y_all[:-1].copy(), y_all[-1]
    late = np.maximum(t - end, 0.0)
    for pos, vel in ((IX, IVX), (IY, IVY), (IZ, IVZ)):
        y[:, pos] += late * y_end[vel]
    return y


@dataclass(frozen=True)
class TrackingTask6(TrackingTask):
    """The 6-DOF tracking task (module docstring); parameters as :class:`TrackingTask`, plus

    Parameters
    ----------
    action_centre : (5,) the plant's trim controls at the reference's start (None: the
        reference's starting controls).
    lateral_limits : :class:`LateralLimits`. The thirteen deviation scales of the observation
        and the reward are the task's ``weights`` (:class:`rotorgym.mpc.tracking_cost.TrackingWeights`:
        its ``state_scales`` and ``lateral_scales``), the MPC tracker's.
    """

    action_centre: NDArray[np.float64] | None = None
    lateral_limits: LateralLimits = field(default_factory=LateralLimits)

    def __post_init__(self) -> None:
        super().__post_init__()
        if np.shape(self.reference.y)[1:] != (N_Y6,):
            raise ValueError(f"maneuver: a dof=6 reference has {N_Y6} states, got shape {np.shape(self.reference.y)}")

    @property
    def n_y(self) -> int:
        """Number of states of ``y`` and ``y*`` (13)."""
        return N_Y6

    @property
    def dof(self) -> int:
        """Degrees of freedom of the task (6)."""
        return 6

    @property
    def u_trim(self) -> NDArray[np.float64]:
        """(5,) the action centre: the plant's trim at the reference's start (``action_centre``)."""
        if self.action_centre is None:
            return np.array(self.reference.u[0], float)
        return np.array(self.action_centre, float)

    @property
    def state_scales(self) -> NDArray[np.float64]:
        """(13,) the deviation scales S of the tracking error (2-D weights, then lateral)."""
        return self.weights.scales(N_Y6)

    def observation_space(self) -> spaces.Box:
        return spaces.Box(-OBS_LIMIT, OBS_LIMIT, shape=(observation_size6(self.preview_nodes),), dtype=np.float32)

    def with_reference(self, reference: Reference, action_centre: ArrayLike | None = None) -> TrackingTask6:
        """The same task on another reference, with the plant's trim at its start as the centre."""
        centre = None if action_centre is None else np.asarray(action_centre, float)
        return replace(self, reference=reference, action_centre=centre)

    def reference_at(self, t_s: ArrayLike) -> NDArray[np.float64]:
        """``y*(t)`` (n, 13), continued past the maneuver's end (:func:`reference_on_horizon6`)."""
        return reference_on_horizon6(self.reference, np.atleast_1d(np.asarray(t_s, float)))

    def errors(self, y: NDArray[np.float64], y_ref: NDArray[np.float64]) -> NDArray[np.float64]:
        """The tracking error (n, 13) of ``y``, ``y_ref`` (n, 13) or (13,): ``y - y*`` with the
        position error in the reference's heading frame and the heading error wrapped
        (:func:`rotorgym.mpc.tracking_cost.tracking_error`, the MPC's)."""
        return tracking_error(y, y_ref)

    @cached_property
    def _error_scales(self) -> NDArray[np.float64]:
        """S (13,), built once (:attr:`state_scales`)."""
        return self.state_scales

    @cached_property
    def _trim_rows_start(self) -> NDArray[np.float64]:
        """The trim-deviation rows of the reference's starting state, built once."""
        return _rotate_pairs(self.y_trim, self.y_trim[IPSI], _VELOCITY)[_TRIM_ROWS]

    def observation_from(self, t_s: float, y: NDArray[np.float64], u: NDArray[np.float64],
                         y_refs: NDArray[np.float64]) -> NDArray[np.float32]:
        """The observation (module docstring) at ``t_s`` of outputs ``y`` (13,), controls ``u``
        (5,), given the reference ``y_refs`` (1 + K, 13) at ``t_s`` and the preview times."""
        y_now, preview = y_refs[0], y_refs[1:]
        scales = self._error_scales
        err = _rotate_pairs(self.errors(y, y_now)[0], y_now[IPSI], _VELOCITY) / scales
        rel = (_rotate_pairs(y, y[IPSI], _VELOCITY)[_TRIM_ROWS] - self._trim_rows_start) / OBS_STATE_SCALES_6DOF
        heading = [np.sin(y[IPSI]), np.cos(y[IPSI])]
        uu = (u - self._u_centre) / ACTION_HALF_RANGE
        prev = (_change_in_heading_frame(preview, y_now) / scales[None, :]).ravel()
        obs = np.concatenate([err, rel, heading, uu, prev, [min(t_s / self.duration_s, 1.0)]])
        return np.minimum(np.maximum(obs, -OBS_LIMIT), OBS_LIMIT).astype(np.float32)  # np.clip's numbers, faster

    def window_reward(self, t_s: NDArray[np.float64], y: NDArray[np.float64], u: NDArray[np.float64],
                      y_reference: NDArray[np.float64] | None = None) -> tuple[float, float, float]:
        """``(reward, tracking_cost, rate_cost)`` of a window: ``y``, ``y_reference`` (n + 1, 13),
        ``u`` (n + 1, 5) on ``t_s`` (n + 1,): the MPC's cost of the window,
        :func:`rotorgym.mpc.tracking_cost.window_cost` on the thirteen states."""
        y_ref = self.reference_at(t_s) if y_reference is None else y_reference
        track, rate = window_cost(t_s, y, y_ref, u, self.weights)
        return -(track + rate), track, rate

    def termination(self, y: NDArray[np.float64], y_reference: NDArray[np.float64],
                    load_factor: float) -> str | None:
        """The first limit crossed on the window's grid (2-D limits, then lateral, per row).

        The 2-D limits' along-track error is taken along the reference's nose, as the tracking
        cost takes it (on a northbound reference an eastward error is cross-track, which the
        lateral limit judges)."""
        lateral = self.lateral_limits.first_crossed(y, y_reference)
        rows = len(y) if lateral is None else lateral[0] + 1  # the 2-D limits up to that row win
        along = np.array(y[:rows, :], float)
        along[:, IX] = y_reference[:rows, IX] + tracking_error(y[:rows], y_reference[:rows])[:, IX]
        base = self.limits.first_crossed(along, y_reference[:rows], load_factor, self.omega_nominal_rad_s)
        if base is not None or lateral is None:
            return base
        return lateral[1]
