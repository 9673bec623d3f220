"""Nonlinear model-predictive tracking (paper, eq. 4) on the reduced model with weights p*.

Over the tracking window (default 2.0 s, N = 20 intervals) minimize
``integral ||y - y*||^2_S + ||udot||^2_R dt`` subject to the reduced model, input, rate and
output constraints, with ``y(T0)`` equal to the plant outputs and ``u(T0)`` equal to the last
applied control (continuity). Built on the planner's :class:`Transcription` (RK4 multiple
shooting on the augmented state ``[y, u]``, piecewise-linear controls) and solved by
Gauss-Newton SQP. The reference, the weights p* and all bounds are solver inputs: nothing is
rebuilt between windows or when the networks learn.

Either reduced model: the longitudinal one (7 states) or the six-degree-of-freedom one
(:class:`~rotorgym.reduced.model6.ReducedModel6`, 13); the sizes come from the model. On the
6-DOF model the cost's horizontal position error is taken in the reference's heading frame and
the heading error is wrapped (:mod:`rotorgym.mpc.tracking_cost`): the reference heading is
moved by whole turns to within half a turn of the measured one before each solve, so the error
is continuous along the window.

Warm start: the previous solution shifted by the elapsed time. ``real_time_iteration=True``
runs one SQP iteration per window (Diehl's real-time iteration), by default as one condensed
QP over the control rates solved by DAQP (:class:`~rotorgym.mpc.condensed.CondensedRTI`);
``condensed=False``, or converged solves (up to ``max_iterations``), use ``sqpmethod`` with
``qp_solver`` (:class:`NLPSolver`, method ``"sqp-gn"``; mostly the sparse QP's time). A failed solve
(non-finite, a QP without solution, or not converged and infeasible) falls back to the
shifted previous solution and is flagged (``TrackingSolution.fallback``), never raised.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike, NDArray

from rotorgym.checks import check_array
from rotorgym.mpc.condensed import FAILED, CondensedRTI
from rotorgym.mpc.nlp import NLPSolver
from rotorgym.mpc.tracking_cost import TrackingWeights
from rotorgym.mpc.transcription import Model, Scaling, Transcription
from rotorgym.reduced.conventions import CONTROL_NAMES, IPSI, IX, IY, N_U, N_Y6

# Control-rate limits (rad/s, rad/s, rad/s, rad/s, W/s): 20 deg/s on collective and cyclic,
# 40 deg/s on the tail rotor, 2 MW/s on power: typical actuator/engine capabilities.
DEFAULT_RATE_LIMITS = (np.radians(20.0), np.radians(40.0), np.radians(20.0), np.radians(20.0), 2.0e6)


QP_OPTIONS: dict[str, dict] = {
    "osqp": {"osqp": {"verbose": False, "eps_abs": 1e-7, "eps_rel": 1e-7, "max_iter": 4000, "polish": True},
             "error_on_fail": False},
    "daqp": {"error_on_fail": False},
    "proxqp": {"error_on_fail": False, "proxqp": {"eps_abs": 1e-8}},
    "hpipm": {"error_on_fail": False, "hpipm": {"iter_max": 100, "tol_stat": 1e-8, "tol_eq": 1e-8,
                                                 "tol_ineq": 1e-8, "tol_comp": 1e-8}},
}


@dataclass(frozen=True)
class TrackerConfig:
    """Settings of the tracking MPC.

    horizon_s, n_intervals : tracking window and its grid (dt = horizon / N; 0.1 s default).
    substeps : RK4 steps per interval. weights : the tracking cost (shared with the env).
    real_time_iteration : one SQP iteration per window; else up to ``max_iterations``.
    rate_limits : |du/dt| bounds (5,). load_factor_margin : path constraint is the vehicle's
    load-factor range widened by this (the tracker must not be more restrictive than the plan).
    state_margin : pitch (rad) and rotor-speed fraction bounds are the vehicle's widened by this.
    qp_solver : QP solver of the ``sqpmethod`` iterations. Default "osqp": along a minimum-time
        plan many bounds switch between active and inactive, which an active-set solver
        (``qrqp``) pays for with hundreds of times OSQP's (ADMM, polished) time.
    condensed : with ``real_time_iteration``, solve the iteration as a condensed QP over the
        control rates (states eliminated) with ``condensed_qp_solver`` instead of
        ``sqpmethod``: the same step (to the QP tolerance) in about a quarter of the time.
    condensed_qp_solver : dense CasADi ``conic`` plugin of the condensed QP. Default "daqp"
        (dual active set), the fastest of those tried, without the outliers of qpOASES.
    compiled : compile the transcription blocks to C (disk-cached: the first build of a new
        model expression pays the compiler once, later processes load it); about 5x faster
        derivative evaluation.
    threads : threads of the condensed iteration's block evaluations
        (:class:`rotorgym.mpc.condensed.CondensedRTI`; the same numbers on any number). 1 by
        default: two threads did not shorten the closed loop's solves (CasADi starts its threads
        on every call; docs/validation.md, "Threads in the MPC and the planner").
    """

    horizon_s: float = 2.0
    n_intervals: int = 20
    substeps: int = 1
    weights: TrackingWeights = field(default_factory=TrackingWeights)
    real_time_iteration: bool = False
    max_iterations: int = 8
    rate_limits: tuple[float, ...] = DEFAULT_RATE_LIMITS
    load_factor_margin: float = 0.5
    state_margin: float = 0.05
    qp_solver: str = "osqp"
    compiled: bool = False
    condensed: bool = True
    condensed_qp_solver: str = "daqp"
    threads: int = 1

    def __post_init__(self) -> None:
        if not self.horizon_s > 0:
            raise ValueError(f"horizon_s must be > 0, got {self.horizon_s}")
        if not isinstance(self.n_intervals, int) or self.n_intervals < 2:
            raise ValueError(f"n_intervals must be an integer >= 2, got {self.n_intervals!r}")
        if not isinstance(self.max_iterations, int) or self.max_iterations < 1:
            raise ValueError(f"max_iterations must be a positive integer, got {self.max_iterations!r}")
        if isinstance(self.threads, bool) or not isinstance(self.threads, int) or self.threads < 1:
            raise ValueError(f"threads must be a positive integer, got {self.threads!r}")
        if len(self.rate_limits) != N_U or min(self.rate_limits) <= 0:
            raise ValueError("rate_limits must be 5 positive numbers")

    @property
    def dt_s(self) -> float:
        return self.horizon_s / self.n_intervals


@dataclass(frozen=True)
class TrackingSolution:
    """One MPC solve: node times (N+1,) from T0, predicted states y (N+1, n_y) (7 or 13),
    controls u (N+1, 5); ``fallback`` is True when the shifted previous solution was used instead."""

    times_s: NDArray[np.float64]
    y: NDArray[np.float64]
    u: NDArray[np.float64]
    success: bool
    fallback: bool
    status: str
    iterations: int
    solve_ms: float
    cost: float

    def controls_at(self, t_s: ArrayLike) -> NDArray[np.float64]:
        """Controls (len(t), 5) at times ``t_s`` after T0 (linear between nodes)."""
        t = np.atleast_1d(np.asarray(t_s, float))
        return np.stack([np.interp(t, self.times_s, self.u[:, j]) for j in range(N_U)], axis=1)


class Tracker:
    """The tracking MPC for one reduced model (built once; see module docstring).

    Parameters
    ----------
    model : :class:`rotorgym.reduced.ReducedModel` or :class:`rotorgym.reduced.model6.ReducedModel6`.
    y_trim, u_trim : (n_y,), (5,) a trim point that centres the variable scaling.
    config : tracker settings.
    """

    def __init__(self, model: Model, y_trim: ArrayLike, u_trim: ArrayLike,
                 config: TrackerConfig | None = None) -> None:
        self.model, self.config = model, config or TrackerConfig()
        cfg = self.config
        self.n_y = n_y = int(model.n_y)
        y_trim = check_array(y_trim, "y_trim", (n_y,))
        u_trim = check_array(u_trim, "u_trim", (N_U,))
        n = cfg.n_intervals
        self.scaling = Scaling.around(y_trim, u_trim, cfg.horizon_s, x_scale_m=20.0, z_scale_m=5.0)
        self.tr = Transcription(model, n, scheme="rk4", substeps=cfg.substeps, free_time=False,
                                duration_s=cfg.horizon_s, path=("load_factor",), scaling=self.scaling,
                                extra_parameters={"reference": (n + 1) * n_y}, compiled=cfg.compiled,
                                threads=cfg.threads)
        ref = ca.reshape(self.tr.param("reference"), n_y, n + 1).T  # (N+1, n_y)
        s_y = ca.DM(cfg.weights.scales(n_y)).T
        s_w = ca.DM(np.asarray(cfg.weights.rate_scales)).T
        sq = np.sqrt(cfg.dt_s)
        # Node 0 is fixed by the measurement; nodes 1..N carry the tracking error.
        err = (self._error(self.tr.states[1:, :n_y], ref[1:, :])) / ca.repmat(s_y, n, 1)
        rate = self.tr.rates / ca.repmat(s_w, n, 1)
        residual = sq * ca.vertcat(ca.vec(err), ca.vec(rate))
        objective = 0.5 * ca.sumsqr(residual)
        max_iter = 1 if cfg.real_time_iteration else cfg.max_iterations
        tic = time.perf_counter()
        self.condensed = cfg.real_time_iteration and cfg.condensed
        if self.condensed:
            self.solver: NLPSolver | CondensedRTI = CondensedRTI(self.tr, residual, cfg.condensed_qp_solver)
        else:
            opts: dict = {"max_iter": max_iter}
            if cfg.qp_solver != "qrqp":
                opts.update({"qpsol": cfg.qp_solver, "qpsol_options": dict(QP_OPTIONS.get(cfg.qp_solver, {}))})
            self.solver = NLPSolver(self.tr, objective, method="sqp-gn", residual=residual, options=opts)
        self.build_s = time.perf_counter() - tic
        lim = model.vehicle.limits
        omega0 = model.vehicle.main_rotor.omega_nominal_rad_s
        # State limits are the plan's business: a minimum-time plan rides them (rotor speed at
        # its upper limit in the descent), and equal hard bounds here make the QP's active set
        # churn for hundreds of milliseconds. The tracker keeps only a wider safety envelope
        # (``state_margin``) on top of the exact control limits.
        mrg = cfg.state_margin
        self._state_bounds = {
            "z_m": (0.5, np.inf),
            "theta_rad": (lim.pitch_min_rad - mrg, lim.pitch_max_rad + mrg),
            "omega_rad_s": ((lim.rotor_speed_min_fraction - mrg) * omega0,
                            (lim.rotor_speed_max_fraction + mrg) * omega0),
            "theta0_rad": (lim.collective_min_rad, lim.collective_max_rad),
            "theta0_tr_rad": (lim.tail_collective_min_rad, lim.tail_collective_max_rad),
            "theta1c_rad": (-lim.cyclic_max_rad, lim.cyclic_max_rad),
            "theta1s_rad": (-lim.cyclic_max_rad, lim.cyclic_max_rad),
            "power_available_W": (0.0, model.vehicle.drivetrain.power_limit_W),
        }
        self._rate_bounds = {name: (-r, r) for name, r in zip(CONTROL_NAMES, cfg.rate_limits)}
        m = cfg.load_factor_margin
        # Node 0 is the measurement: its load factor is a constant of the QP, so bounding it
        # would make an out-of-range measurement infeasible; constrain nodes 1..N only.
        self._lbg, self._ubg = self.tr.constraint_bounds(
            path={"load_factor": (lim.load_factor_min - m, lim.load_factor_max + m)}, first_path_node=1)
        self.times_s = np.linspace(0.0, cfg.horizon_s, n + 1)
        self._last: TrackingSolution | None = None
        self._last_z: NDArray[np.float64] | None = None
        self._last_lam: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None

    def _error(self, y: ca.MX, ref: ca.MX) -> ca.MX:
        """``y - y*`` (N, n_y), on the 6-DOF model with the horizontal position error in the
        reference heading frame (:func:`rotorgym.mpc.tracking_cost.tracking_error`; the heading
        error is wrapped by :meth:`solve` moving the reference heading by whole turns)."""
        err = y - ref
        if self.n_y != N_Y6:
            return err
        c, s = ca.cos(ref[:, IPSI]), ca.sin(ref[:, IPSI])
        ex, ey = err[:, IX], err[:, IY]
        cols = [err[:, j] for j in range(self.n_y)]
        cols[IX], cols[IY] = c * ex + s * ey, -s * ex + c * ey
        return ca.horzcat(*cols)

    def reset(self) -> None:
        """Forget the warm start (new episode)."""
        self._last = self._last_z = self._last_lam = None

    def _guess(self, y0: NDArray[np.float64], u0: NDArray[np.float64], y_ref: NDArray[np.float64],
               shift: int) -> NDArray[np.float64]:
        if self._last is None:
            y = y_ref.copy()
            y[0] = y0
            u = np.tile(u0, (self.config.n_intervals + 1, 1))
            return self.tr.pack(y, u)
        idx = np.minimum(np.arange(self.config.n_intervals + 1) + shift, self.config.n_intervals)
        y, u = self._last.y[idx].copy(), self._last.u[idx].copy()
        if self.n_y == N_Y6:  # the previous window on the measured heading's branch
            y[:, IPSI] += _whole_turns(y0[IPSI] - y[0, IPSI])
        y[0], u[0] = y0, u0
        return self.tr.pack(y, u)

    def solve(self, y0: ArrayLike, u0: ArrayLike, y_ref: ArrayLike, p: ArrayLike,
              shift_intervals: int = 2) -> TrackingSolution:
        """Solve the tracking problem from outputs ``y0`` (n_y,) and applied control ``u0`` (5,).

        Parameters
        ----------
        y_ref : (N+1, n_y) reference y* on the tracking grid from T0 (on the 6-DOF model its
            heading is moved by whole turns to within half a turn of ``y0``'s).
        p : (n_p,) current network weights p*.
        shift_intervals : intervals elapsed since the previous solve (warm start shift).
        """
        n = self.config.n_intervals
        y0 = check_array(y0, "y0", (self.n_y,))
        u0 = check_array(u0, "u0", (N_U,))
        y_ref = check_array(y_ref, "y_ref", (n + 1, self.n_y))
        p = check_array(p, "p", (self.model.n_p,))
        if self.n_y == N_Y6:
            y_ref = y_ref.copy()
            y_ref[:, IPSI] += _whole_turns(y0[IPSI] - y_ref[0, IPSI])
        init = {name: (float(v), float(v)) for name, v in zip(self.tr.augmented_names, np.r_[y0, u0])}
        # Measured states outside the tracker's state bounds would make the NLP infeasible at
        # node 0: the fixed node-0 value wins (bounds are intersected, so widen them first).
        bounds = {k: (min(lo, init[k][0]), max(hi, init[k][0])) for k, (lo, hi) in self._state_bounds.items()}
        lbx, ubx = self.tr.variable_bounds(bounds, self._rate_bounds, initial=init)
        P = self.tr.parameter_vector(p, reference=y_ref.ravel())
        z0 = self._guess(y0, u0, y_ref, shift_intervals)
        lam_x0, lam_g0 = self._last_lam if self._last_lam is not None else (None, None)
        tic = time.perf_counter()
        # the condensed step is judged by its QP's status: no violation evaluation in the deadline
        extra = {"evaluate_violation": False} if self.condensed else {}
        res = self.solver.solve(z0, P, lbx, ubx, self._lbg, self._ubg, lam_x0=lam_x0, lam_g0=lam_g0, **extra)
        solve_ms = 1e3 * (time.perf_counter() - tic)
        finite = np.all(np.isfinite(res.z))
        if self.condensed:  # its step is exact for the QP (or the relaxed QP) or there is none
            ok = finite and res.status != FAILED
        else:  # sqpmethod: in real-time iteration the (unconverged) iterate is the answer
            ok = finite and (res.success or (self.config.real_time_iteration or res.max_violation < 1e-4))
        if ok:
            sol = TrackingSolution(self.times_s, res.y, res.u, bool(res.success), False, res.status,
                                   res.iterations, solve_ms, res.cost)
            self._last_z, self._last_lam = res.z, (res.lam_x, res.lam_g)
        elif self._last is not None:
            idx = np.minimum(np.arange(n + 1) + shift_intervals, n)
            y, u = self._last.y[idx].copy(), self._last.u[idx].copy()
            y[0], u[0] = y0, u0
            sol = TrackingSolution(self.times_s, y, u, False, True, res.status, res.iterations, solve_ms,
                                   float("nan"))
        else:
            sol = TrackingSolution(self.times_s, np.tile(y0, (n + 1, 1)), np.tile(u0, (n + 1, 1)), False, True,
                                   res.status, res.iterations, solve_ms, float("nan"))
        self._last = sol
        return sol


def _whole_turns(angle_rad: float) -> float:
    """The multiple of 2 pi nearest to ``angle_rad`` (rad)."""
    return float(2.0 * np.pi * np.round(angle_rad / (2.0 * np.pi)))
