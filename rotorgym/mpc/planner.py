"""Maneuver planning (paper, eq. 3) on the reduced model with the current weights p*.

:class:`Planner` turns a :class:`~rotorgym.mpc.spec.ManeuverSpec` into a
:class:`~rotorgym.mpc.reference.ReferenceTrajectory`:

1. trim the reduced model (with p*) at the start and end conditions;
2. take the transcription and IPOPT solver from the per-process cache (keyed by the grid and
   the variable scaling only: weights, obstacle geometry, cost weights and all bounds are
   solver inputs), building them on first use (~1 s);
3. build a trim-based initial guess (position and altitude by cubic Hermite blends between the
   trims, lifted over the obstacle profile; attitude and controls blended between trims);
4. solve; a solve that IPOPT does not report as successful, or whose scaled constraint
   violation exceeds 1e-6, raises :class:`PlanningError` with the solver status.

Every path quantity is constrained at every node: load factor, power required, yaw-moment
band, obstacle clearance; states, controls and control rates by simple bounds.

On the six-degree-of-freedom model (:class:`~rotorgym.reduced.model6.ReducedModel6`) the same
steps plan a 3-D maneuver (a spec with a :class:`~rotorgym.mpc.spec.LateralSpec`): trims,
lateral bounds and guess from :mod:`rotorgym.mpc.lateral`; path quantities
:data:`PATH_QUANTITIES_6DOF` (no yaw-moment band: yaw is a state there) plus the sideslip
when the spec bands it. The 2-D model's problems are built and solved exactly as before.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike, NDArray

from rotorgym.mpc import lateral
from rotorgym.mpc.nlp import NLPSolver
from rotorgym.mpc.quantities import obstacle_profile_numeric
from rotorgym.mpc.reference import ReferenceTrajectory, obstacle_geometry, obstacle_span
from rotorgym.mpc.spec import ManeuverSpec
from rotorgym.mpc.transcription import Model, Scaling, SolveResult, Transcription
from rotorgym.reduced.conventions import CONTROL_NAMES, N_Y6
from rotorgym.reduced.model6 import ReducedModel6
from rotorgym.reduced.trim import TrimResult, trim_level_flight
from rotorgym.reduced.trim6 import TrimResult6, trim_straight

PATH_QUANTITIES = ("load_factor", "power_required_W", "yaw_moment_Nm", "obstacle_clearance_m")
PATH_QUANTITIES_6DOF = ("load_factor", "power_required_W", "obstacle_clearance_m")
Trim = TrimResult | TrimResult6
VIOLATION_TOLERANCE = 1e-6  # scaled; the acceptance test of every plan
_GUESS_OBSTACLE_MARGIN_M = 5.0
# The planner's blocks hold the collocation defect's exact Hessian, several times the
# tracker's code: -O1 keeps gcc's one-time compile shorter than -O2 does, and -march=native is
# kept (the cache key resolves it).
PLANNER_BLOCK_FLAGS: tuple[str, ...] = ("-O1", "-march=native", "-fPIC", "-shared")
WARM_START_OPTIONS = {"warm_start_init_point": "yes", "mu_init": 1e-5,
                      "warm_start_bound_push": 1e-9, "warm_start_mult_bound_push": 1e-9}


class PlanningError(RuntimeError):
    """The planning NLP failed: carries the solver ``status``, ``iterations`` and the scaled
    ``max_violation`` of the last iterate."""

    def __init__(self, message: str, status: str, iterations: int, max_violation: float) -> None:
        super().__init__(message)
        self.status, self.iterations, self.max_violation = status, iterations, max_violation


@dataclass
class _Problem:
    transcription: Transcription
    solver: NLPSolver
    build_s: float
    objective: object = None
    warm_solver: NLPSolver | None = None  # built on the first primal-dual warm start


class Planner:
    """Plans maneuvers on one reduced model; caches the built NLP per grid and scaling.

    Parameters
    ----------
    model : :class:`rotorgym.reduced.ReducedModel`, or the 6-DOF
        :class:`~rotorgym.reduced.model6.ReducedModel6` for 3-D maneuvers (its vehicle gives
        the default limits).
    scheme, degree, substeps : transcription (default Radau IIA collocation of degree 3).
    ipopt_options : overrides of :data:`rotorgym.mpc.nlp.IPOPT_OPTIONS`.
    compiled : compile the transcription blocks to C (disk-cached; see
        :class:`~rotorgym.mpc.transcription.Transcription`; flags :data:`PLANNER_BLOCK_FLAGS`).
        The scaling is a parameter of the blocks, so one library serves every maneuver of the
        same grid and path quantities.
    threads : threads that evaluate the blocks' values and derivatives (default two where the
        machine has two cores; the plan is the same bits on any number).
    """

    def __init__(self, model: Model, *, scheme: str = "radau", degree: int = 3, substeps: int = 2,
                 ipopt_options: dict[str, Any] | None = None, compiled: bool = False,
                 threads: int | None = None) -> None:
        self.model = model
        self.six_dof = model.n_y == N_Y6
        self.scheme, self.degree, self.substeps = scheme, degree, substeps
        self.ipopt_options = dict(ipopt_options or {})
        self.compiled = compiled
        if threads is not None and (isinstance(threads, bool) or not isinstance(threads, int) or threads < 1):
            raise ValueError(f"threads must be a positive integer or None, got {threads!r}")
        self.threads = min(2, os.cpu_count() or 1) if threads is None else threads
        self._cache: dict[tuple, _Problem] = {}

    # ------------------------------------------------------------------ public
    @property
    def built_problems(self) -> int:
        """How many NLPs (one per grid and scaling) this planner has built so far."""
        return len(self._cache)

    def plan(self, spec: ManeuverSpec, p: ArrayLike | None = None,
             guess: ReferenceTrajectory | None = None) -> ReferenceTrajectory:
        """Solve ``spec`` with weights ``p`` (default ``model.p0``).

        Parameters
        ----------
        spec : the maneuver. p : (n_p,) network weights p*. guess : a previous plan to warm
            start from (e.g. re-planning after adaptation): primal-dual if it carries the
            solver state of the same NLP, else from its states and controls if it has the
            same grid.

        Raises
        ------
        ValueError : bad ``spec`` or ``p`` (a 3-D spec on the 2-D model). PlanningError : the
            solver failed.
        """
        if not isinstance(spec, ManeuverSpec):
            raise ValueError(f"spec must be a ManeuverSpec, got {type(spec).__name__}")
        if spec.lateral is not None and not self.six_dof:
            raise ValueError(f"spec: {spec.name!r} is a 3-D maneuver; plan it on the 6-DOF model (ReducedModel6)")
        pv = self.model.p0 if p is None else np.asarray(p, float).ravel()
        if pv.shape != (self.model.n_p,) or not np.all(np.isfinite(pv)):
            raise ValueError(f"p must be {self.model.n_p} finite numbers")
        start, end = self.trims(spec, pv)
        prob = self._problem(spec)
        tr = prob.transcription
        lbx, ubx, lbg, ubg = self.bounds(spec, tr, start, end)
        a, b = spec.cost.weights()
        circle = lateral.circle_centre(spec) if self.six_dof else None
        span = obstacle_span(spec) if self.six_dof else None
        P = tr.parameter_vector(pv, obstacle_geometry(spec), circle=circle, obstacle_span=span,
                                cost=np.r_[a, b, spec.cost.rate_weights])
        state = guess.solver_state if guess is not None else None
        if state is not None and state["z"].shape == (tr.n_z,) and state["lam_g"].shape == (tr.n_g,):
            # Primal-dual warm start (re-planning with adapted weights): IPOPT restarted from
            # the previous multipliers with a small barrier parameter takes ~6 iterations
            # where a primal-only start takes ~30 (its barrier restarts at 0.1).
            if prob.warm_solver is None:
                prob.warm_solver = NLPSolver(tr, prob.objective, "ipopt",
                                             {**WARM_START_OPTIONS, **self.ipopt_options})
            res = prob.warm_solver.solve(np.clip(state["z"], lbx, ubx), P, lbx, ubx, lbg, ubg,
                                         lam_x0=state["lam_x"], lam_g0=state["lam_g"])
        else:
            if guess is not None and guess.times_s.shape[0] == spec.n_intervals + 1:
                z0 = tr.pack(guess.y, guess.u, duration_s=guess.duration_s)
            else:
                z0 = tr.pack(*self.initial_guess(spec, start, end), duration_s=spec.duration_guess_s)
            res = prob.solver.solve(np.clip(z0, lbx, ubx), P, lbx, ubx, lbg, ubg)
        if not res.success or res.max_violation > VIOLATION_TOLERANCE:
            raise PlanningError(
                f"planning {spec.name!r} failed: {res.status} after {res.iterations} iterations "
                f"(max scaled violation {res.max_violation:.2e})",
                res.status, res.iterations, res.max_violation)
        return self._reference(spec, res, pv, prob.build_s)

    def trims(self, spec: ManeuverSpec, p: NDArray[np.float64]) -> tuple[Trim, Trim]:
        """Trims of the reduced model at the start and end conditions (weights ``p``)."""
        if isinstance(self.model, ReducedModel6):
            return lateral.trims6(self.model, spec, p)
        start = trim_level_flight(self.model, spec.initial.airspeed_m_s, spec.initial.altitude_m, p)
        end = trim_level_flight(self.model, spec.final.airspeed_m_s, spec.final.altitude_m, p)
        return start, end

    # ------------------------------------------------------------------ construction
    def _problem(self, spec: ManeuverSpec) -> _Problem:
        x_scale = max(50.0, spec.duration_guess_s * max(spec.initial.airspeed_m_s,
                                                        spec.final.airspeed_m_s, 5.0) / 2)
        # Centre the scaling on the *reference-model* trim (weights p0), not the trim with p*:
        # the scaling is part of the cached NLP's key, and new weights must never rebuild it.
        if isinstance(self.model, ReducedModel6):
            ref: Trim = trim_straight(self.model, spec.initial.airspeed_m_s, spec.initial.altitude_m)
            lat = lateral.lateral_part(spec)
            path = PATH_QUANTITIES_6DOF + tuple(q for q, band in lateral.lateral_path(lat) if band)
        else:
            ref = trim_level_flight(self.model, spec.initial.airspeed_m_s, spec.initial.altitude_m)
            path = PATH_QUANTITIES
        scaling = Scaling.around(ref.y, ref.u, spec.duration_guess_s, x_scale_m=x_scale)
        key = (spec.n_intervals, scaling, path)
        if key not in self._cache:
            t0 = time.perf_counter()
            tr = Transcription(self.model, spec.n_intervals, scheme=self.scheme, degree=self.degree,
                               substeps=self.substeps, free_time=True, path=path,
                               scaling=scaling, extra_parameters={"cost": 7},
                               compiled=self.compiled, threads=self.threads, compile_flags=PLANNER_BLOCK_FLAGS)
            cost = tr.param("cost")
            t_ref = scaling.time_scale_s
            objective = (cost[0] * tr.duration + cost[1] * tr.rate_effort(cost[2:])) / t_ref
            solver = NLPSolver(tr, objective, "ipopt", self.ipopt_options)
            self._cache[key] = _Problem(tr, solver, time.perf_counter() - t0, objective)
        return self._cache[key]

    def bounds(self, spec: ManeuverSpec, tr: Transcription, start: Trim,
               end: Trim) -> tuple[NDArray[np.float64], ...]:
        """Scaled ``(lbx, ubx, lbg, ubg)`` of ``spec`` on transcription ``tr``."""
        veh, lim = self.model.vehicle, spec.limits
        vl = veh.limits
        om = veh.main_rotor.omega_nominal_rad_s
        power_max = lim.power_W if lim.power_W is not None else veh.drivetrain.power_limit_W
        margin = lim.control_margin_fraction
        power_max *= 1.0 - margin

        def tightened(lo: float, hi: float) -> tuple[float, float]:
            return lo + margin * (hi - lo), hi - margin * (hi - lo)

        pitch = lim.pitch_rad or (vl.pitch_min_rad, vl.pitch_max_rad)
        rotor = lim.rotor_speed_fraction or (vl.rotor_speed_min_fraction, vl.rotor_speed_max_fraction)
        state = {
            "x_m": lim.x_m, "z_m": lim.altitude_m, "vx_m_s": lim.vx_m_s, "vz_m_s": lim.vz_m_s,
            "theta_rad": pitch, "omega_rad_s": (rotor[0] * om, rotor[1] * om),
            "theta0_rad": tightened(vl.collective_min_rad, vl.collective_max_rad),  # both at 0.75 R
            "theta0_tr_rad": (vl.tail_collective_min_rad, vl.tail_collective_max_rad),
            "theta1c_rad": tightened(-vl.cyclic_max_rad, vl.cyclic_max_rad),
            "theta1s_rad": tightened(-vl.cyclic_max_rad, vl.cyclic_max_rad),
            "power_available_W": (0.0, power_max),
        }
        # Lateral cyclic has no effect in this longitudinal model: zero rate keeps it at the
        # initial trim value instead of leaving a free, degenerate variable.
        # (In 6-DOF it acts through the lateral flapping: the cyclic rate limit.)
        rates = {"theta0_rad": _sym(lim.collective_rate_rad_s), "theta0_tr_rad": _sym(lim.tail_rate_rad_s),
                 "theta1c_rad": _sym(lim.cyclic_rate_rad_s) if self.six_dof else (0.0, 0.0),
                 "theta1s_rad": _sym(lim.cyclic_rate_rad_s),
                 "power_available_W": _sym(lim.power_rate_W_s)}
        if self.six_dof:
            state.update(lateral.lateral_state_bounds(spec))
        names = tr.augmented_names
        initial = {n: (v, v) for n, v in zip(names, np.r_[start.y, start.u])}
        # The end is the trimmed state itself (states and controls): it is then steady, and
        # no acceleration rows are needed (they would be constant rows and break LICQ).
        free_at_end = ("x_m", "y_m") if self.six_dof else ("x_m", "theta1c_rad")
        final = {n: (v, v) for n, v in zip(names, np.r_[end.y, end.u]) if n not in free_at_end}
        final["x_m"] = spec.final.x_m
        gates = lateral.lateral_part(spec).gate_bounds(spec.n_intervals) if self.six_dof else {}
        if self.six_dof:
            final.update(lateral.lateral_final(spec))
        lbx, ubx = tr.variable_bounds(state, rates, initial, final, spec.duration_s, nodes=gates)
        load = lim.load_factor or (vl.load_factor_min, vl.load_factor_max)
        path = {"load_factor": load, "power_required_W": (-np.inf, power_max),
                "yaw_moment_Nm": _sym(lim.yaw_moment_Nm), "obstacle_clearance_m": (0.0, np.inf)}
        lat = lateral.lateral_part(spec)
        for name, band in lateral.lateral_path(lat):
            if band is not None:
                path[name] = band
        # Node 0 is the fixed initial trim (checked below): its path rows are constants.
        lbg, ubg = tr.constraint_bounds(path, first_path_node=1)
        for label, trim in (("initial", start), ("final", end)):
            d = trim.diagnostics
            if not load[0] <= d["load_factor"] <= load[1] or d["power_required_W"] > power_max:
                raise ValueError(f"{label}: the trim violates limits.load_factor or limits.power_W")
        return lbx, ubx, lbg, ubg

    def initial_guess(self, spec: ManeuverSpec, start: Trim, end: Trim
                      ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Trim-based guess ``(y (N+1, n_y), u (N+1, 5))`` on the spec's grid."""
        if isinstance(start, TrimResult6) and isinstance(end, TrimResult6):
            return lateral.lateral_guess(spec, start, end)
        n, t_f = spec.n_intervals, spec.duration_guess_s
        s = np.linspace(0.0, 1.0, n + 1)
        h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
        v0, v1 = spec.initial.airspeed_m_s, spec.final.airspeed_m_s
        xlo, xhi = spec.final.x_m
        x_end = 0.5 * (xlo + xhi) if np.isfinite(xlo + xhi) else 0.5 * (v0 + v1) * t_f
        x_end = float(np.clip(x_end, xlo, xhi))
        x = h10 * v0 * t_f + h01 * x_end + h11 * v1 * t_f
        z = h00 * spec.initial.altitude_m + h01 * spec.final.altitude_m
        if spec.obstacle is not None:
            # Lift the guess over a *wider* copy of the clearance profile (ramp half the
            # distance): the guess then climbs gradually from the start instead of at the
            # obstacle's edge, where its vertical speed would exceed any bound.
            x0, x1, ramp, height, base = obstacle_geometry(spec)
            wide = (x0, x1, max(ramp, 0.5 * x0), height + _GUESS_OBSTACLE_MARGIN_M, base)
            z = np.maximum(z, [obstacle_profile_numeric(xi, wide) for xi in x])
        blend = h01[:, None]
        y = (1 - blend) * start.y + blend * end.y
        y[:, 0], y[:, 1] = x, z
        y[:, 2] = np.gradient(x, s * t_f)
        y[:, 3] = np.gradient(z, s * t_f)
        u = (1 - blend) * start.u + blend * end.u
        u[:, CONTROL_NAMES.index("theta1c_rad")] = start.u[CONTROL_NAMES.index("theta1c_rad")]
        return y, u

    def _reference(self, spec: ManeuverSpec, res: SolveResult, p: NDArray[np.float64],
                   build_s: float) -> ReferenceTrajectory:
        ode = self.model.ode
        ydot = np.array([np.asarray(ode(res.y[k], res.u[k], p)).ravel() for k in range(res.y.shape[0])])
        assert ydot.shape[1] == self.model.n_y
        stats = {"final_time_s": res.duration_s, "solve_s": res.solve_s, "build_s": build_s,
                 "iterations": res.iterations, "status": res.status, "cost": res.cost,
                 "max_constraint_violation": res.max_violation, "n_intervals": spec.n_intervals,
                 "scheme": self.scheme, "degree": self.degree, "solver": "ipopt",
                 "casadi_version": ca.__version__}
        state = {"z": res.z, "lam_x": res.lam_x, "lam_g": res.lam_g}
        return ReferenceTrajectory(res.times_s, res.y, ydot, res.u, spec, stats, state)


def _sym(half_width: float) -> tuple[float, float]:
    return (-half_width, half_width)
