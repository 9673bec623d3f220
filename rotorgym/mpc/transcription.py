"""Direct multiple-shooting transcription of the reduced model, shared by planning and tracking.

The continuous problem (paper, eqs. 3-4) is written on the augmented state ``s = [y, u]``
(12; 18 on the six-degree-of-freedom model: the sizes are the model's ``n_y`` and ``n_u``):
the controls are states driven by piecewise-constant rates ``w = du/dt`` (5,). That gives
control-rate bounds as simple bounds, continuous piecewise-linear controls (what the plant's
steering grid wants; ``u(t)`` is interpolated linearly between nodes, exactly as the
integrator sees it), and the ``||udot||^2_R`` term of the tracking cost for free.

Grid: ``N`` intervals of equal length ``T / N``; ``T`` is a decision variable (time scaling,
free final time) or fixed. Each interval is integrated by ``substeps`` classical RK4 steps;
the continuity defects ``s_{k+1} - Phi(s_k, w_k, T/N; p)`` are equality constraints.
Path constraints are evaluated at every node ``k = 0..N``; boundary quantities at nodes
``0`` and ``N``. Every variable is scaled as ``(v - center) / scale`` and every constraint
row divided by a typical magnitude, so the NLP is O(1) throughout.

The network weights ``p`` and the obstacle geometry are NLP *parameters*, so new weights (or
a moved obstacle) never rebuild a solver; bounds are numeric solver inputs for the same
reason. The tracker adds its own parameters (``extra_parameters``, e.g. the reference
trajectory), its cost, and picks a solver (:class:`rotorgym.mpc.nlp.NLPSolver`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TypedDict

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike, NDArray

from rotorgym.codegen import compile_function as compile_cached
from rotorgym.mpc.blocks import interval_block, node_block
from rotorgym.mpc.derivatives import assemble
from rotorgym.mpc.quantities import (
    N_CIRCLE_PARAMETERS,
    N_OBSTACLE_PARAMETERS,
    N_SPAN_PARAMETERS,
    NO_SPAN,
    QUANTITY_SCALES,
    check_quantity,
)
from rotorgym.mpc.scaling import N_S, Scaling, SolveResult
from rotorgym.reduced.conventions import CONTROL_NAMES, N_U, N_Y, N_Y6, STATE_NAMES, STATE_NAMES_6DOF
from rotorgym.reduced.model import ReducedModel
from rotorgym.reduced.model6 import ReducedModel6

# Compiler flags of the blocks. -march=native lets gcc use the machine's vector and
# fused-multiply-add instructions on the blocks' long straight-line SX code, and -O2 runs
# faster than the -O1 used before (measured: docs/validation.md, "MPC solve time on the 6-DOF
# model"); the cache key holds the resolved target (rotorgym.codegen.native_target).
# -ffast-math was faster still and is not used: it lets gcc assume finite values, and a
# diverged state must still come out as NaN.
BLOCK_FLAGS: tuple[str, ...] = ("-O2", "-march=native", "-fPIC", "-shared")

__all__ = ["AUGMENTED_NAMES", "BLOCK_FLAGS", "N_S", "Scaling", "SolveResult", "Transcription", "Unpacked",
           "state_names"]
AUGMENTED_NAMES: tuple[str, ...] = STATE_NAMES + CONTROL_NAMES  # of the 2-D model
Model = ReducedModel | ReducedModel6


def model_sizes(model: Model) -> tuple[int, int]:
    """``(n_y, n_u)`` of ``model``; a model object without them is taken as the 2-D one (7, 5)."""
    return int(getattr(model, "n_y", N_Y)), int(getattr(model, "n_u", N_U))


def state_names(model: Model) -> tuple[str, ...]:
    """The state names of ``model`` (:mod:`rotorgym.reduced.conventions`): 7 or 13."""
    n_y = model_sizes(model)[0]
    if n_y == N_Y:
        return STATE_NAMES
    if n_y == N_Y6:
        return STATE_NAMES_6DOF
    raise ValueError(f"model: {n_y} states; the transcription knows the 2-D ({N_Y}) and 6-DOF ({N_Y6}) models")


class Unpacked(TypedDict):
    """A decision vector in physical units (:meth:`Transcription.unpack`)."""

    times_s: NDArray[np.float64]
    y: NDArray[np.float64]
    u: NDArray[np.float64]
    rates: NDArray[np.float64]
    y_colloc: NDArray[np.float64]
    duration_s: float


class Transcription:
    """Multiple-shooting NLP skeleton over a :class:`rotorgym.reduced.ReducedModel`.

    Parameters
    ----------
    model : the reduced model, 2-D or 6-DOF (its ``ydot_expression`` gives the dynamics, its
        ``n_y`` and ``n_u`` the sizes).
    n_intervals : number of shooting intervals N (>= 1).
    substeps : RK4 steps per interval (>= 1).
    free_time : final time T is a decision variable; otherwise ``duration_s`` fixes it.
    duration_s : fixed horizon (s) when ``free_time`` is False (tracking: 2.0 s).
    path : quantity names constrained at every node (see :mod:`rotorgym.mpc.quantities`).
    initial, final : quantity names constrained at node 0 / node N. States and controls are
        bounded through variable bounds instead and need not be listed.
    scaling : variable scaling (:class:`Scaling`).
    extra_parameters : name -> length of additional NLP parameters (e.g. a reference).
    compiled : compile the block functions (values, Jacobian, Hessian) to C, cached on disk
        (:func:`rotorgym.codegen.compile_function`); 4-6 times faster evaluation, the first
        build of a new expression pays 10-30 s of compiler time.
    threads : threads that evaluate the repeated blocks (CasADi's ``map`` with ``"thread"``
        parallelization for more than one; the blocks are independent, so the values are the
        same bits on any number).
    compile_flags : the compiler's flags for the blocks (default :data:`BLOCK_FLAGS`).

    Attributes
    ----------
    z : MX (n_z,) scaled decision vector; P : MX parameter vector ``[p, obstacle, extras,
    scaling]`` (on the 6-DOF model ``obstacle`` is followed by the circle centre (2,) of
    :func:`~rotorgym.mpc.quantities.quantity_expressions` and the obstacle's lateral span (3,);
    ``scaling`` (:attr:`n_scaling` = 2 n_s + n_u + 1) is filled by :meth:`parameter_vector`
    from :attr:`scaling`, so that the compiled blocks do not depend on it).
    n_y, n_u, n_s : the model's state and control sizes and ``n_y + n_u``; augmented_names :
    the names of ``[y, u]``.
    states : MX (N+1, n_s) unscaled ``[y, u]`` at the nodes; rates : MX (N, 5) ``du/dt``;
    duration : MX scalar T (s); dt : T / N (s); g : MX scaled constraint vector.
    """

    def __init__(
        self,
        model: Model,
        n_intervals: int,
        *,
        scheme: str = "radau",
        degree: int = 3,
        substeps: int = 2,
        free_time: bool = True,
        duration_s: float | None = None,
        path: Sequence[str] = (),
        initial: Sequence[str] = (),
        final: Sequence[str] = (),
        scaling: Scaling,
        extra_parameters: Mapping[str, int] | None = None,
        compiled: bool = False,
        threads: int = 1,
        compile_flags: tuple[str, ...] = BLOCK_FLAGS,
    ) -> None:
        if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
            raise ValueError(f"threads must be a positive integer, got {threads!r}")
        self.threads = threads
        if not isinstance(n_intervals, int) or n_intervals < 1:
            raise ValueError(f"n_intervals must be an integer >= 1, got {n_intervals!r}")
        if not isinstance(substeps, int) or substeps < 1:
            raise ValueError(f"substeps must be an integer >= 1, got {substeps!r}")
        if not free_time and (duration_s is None or not duration_s > 0):
            raise ValueError(f"duration_s must be > 0 when free_time is False, got {duration_s!r}")
        for arg, names in (("path", path), ("initial", initial), ("final", final)):
            for name in names:
                check_quantity(name, arg)
        if scheme not in ("radau", "rk4"):
            raise ValueError(f"scheme must be 'radau' or 'rk4', got {scheme!r}")
        if not isinstance(degree, int) or not 1 <= degree <= 9:
            raise ValueError(f"degree must be an integer in [1, 9], got {degree!r}")
        self.model, self.n, self.substeps = model, n_intervals, substeps
        self.augmented_names = state_names(model) + CONTROL_NAMES
        self.n_y, self.n_u = model_sizes(model)
        self.n_s = self.n_y + self.n_u
        if len(scaling.state_center) != self.n_s:
            raise ValueError(f"scaling: {len(scaling.state_center)} state centres for a model of "
                             f"{self.n_y} states and {self.n_u} controls")
        self.scheme, self.degree = scheme, degree
        self.n_colloc = self.n_y * (degree - 1) if scheme == "radau" else 0
        self.n_geometry = N_OBSTACLE_PARAMETERS + (N_CIRCLE_PARAMETERS + N_SPAN_PARAMETERS
                                                    if self.n_y == N_Y6 else 0)
        self.free_time, self.fixed_duration_s = free_time, duration_s
        self.path, self.initial, self.final = tuple(path), tuple(initial), tuple(final)
        self.scaling = scaling
        self.extra_sizes = dict(extra_parameters or {})
        self.compiled = bool(compiled)
        self.compile_flags = tuple(compile_flags)
        self._build()

    def _fixed_duration(self) -> float:
        if self.fixed_duration_s is None:
            raise ValueError("the transcription has a free final time: it has no fixed duration")
        return float(self.fixed_duration_s)

    # ------------------------------------------------------------------ construction
    def _build(self) -> None:
        n, sc = self.n, self.scaling
        s_c, s_s = ca.DM(sc.state_center), ca.DM(sc.state_scale)
        ns, nw, nc = self.n_s * (n + 1), self.n_u * n, self.n_colloc * n
        self._sizes = (ns, nw, nc)
        self.n_z = ns + nw + nc + (1 if self.free_time else 0)
        self.z = ca.MX.sym("z", self.n_z)
        p = ca.MX.sym("p", self.model.n_p)
        obstacle = ca.MX.sym("obstacle", self.n_geometry)
        extras = {k: ca.MX.sym(k, v) for k, v in self.extra_sizes.items()}
        # The scaling is the last parameter group, not constants in the blocks: one compiled
        # library then serves every scaling (every maneuver's trim) of the same grid.
        self.n_scaling = 2 * self.n_s + self.n_u + 1
        self.P = ca.vertcat(p, obstacle, *extras.values(), ca.MX.sym("scaling", self.n_scaling))
        self.n_P = self.P.numel()
        self._p, self._obstacle, self._extras = p, obstacle, extras
        zs = ca.reshape(self.z[:ns], self.n_s, n + 1)
        zw = ca.reshape(self.z[ns: ns + nw], self.n_u, n)
        s_all = zs * ca.repmat(s_s, 1, n + 1) + ca.repmat(s_c, 1, n + 1)  # columns = nodes
        w_all = zw * ca.repmat(ca.DM(sc.rate_scale), 1, n)
        self.duration = self.z[-1] * sc.time_scale_s if self.free_time else ca.MX(self._fixed_duration())
        self.dt = self.duration / n
        self.states, self.rates = s_all.T, w_all.T
        # Constraint blocks: one small SX function of the *scaled* local variables of one
        # interval or one node, repeated over the grid; their derivatives are assembled block
        # by block (rotorgym.mpc.derivatives explains why).
        node = np.arange(n + 1)[:, None] * self.n_s + np.arange(self.n_s)[None, :]
        interval = [node[:-1], node[1:], ns + np.arange(n)[:, None] * self.n_u + np.arange(self.n_u)]
        if nc:
            interval.append(ns + nw + np.arange(n)[:, None] * self.n_colloc + np.arange(self.n_colloc))
        if self.free_time:
            interval.append(np.full((n, 1), self.n_z - 1))
        self.blocks: list[tuple[ca.Function, np.ndarray]] = [
            (interval_block(self), np.hstack(interval))]
        for names, rows in ((self.path, node), (self.initial, node[:1]), (self.final, node[-1:])):
            if names:
                self.blocks.append((node_block(self, names), rows))
        self._n_defect = n * self.blocks[0][0].size1_out(0)
        self.g = ca.vertcat(*[self._block_values(f, idx) for f, idx in self.blocks])
        self.n_g = self.g.numel()

    def compile_block(self, fun: ca.Function) -> ca.Function:
        """``fun`` compiled to C (disk-cached) when the transcription is ``compiled``, else ``fun``."""
        return compile_cached(fun, flags=self.compile_flags) if self.compiled else fun

    def block_scaling(self, P: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX, ca.SX]:
        """``(state_center (n_s,), state_scale (n_s,), rate_scale (n_u,), time_scale_s)`` read
        from a block's parameter symbol ``P`` (n_P,): where every block takes its scaling."""
        k = self.n_P - self.n_scaling
        n_s, n_u = self.n_s, self.n_u
        return P[k: k + n_s], P[k + n_s: k + 2 * n_s], P[k + 2 * n_s: k + 2 * n_s + n_u], P[k + 2 * n_s + n_u]

    def map_block(self, fun: ca.Function, reps: int) -> ca.Function:
        """``fun`` mapped over ``reps`` columns, on :attr:`threads` threads when there are several."""
        if self.threads == 1 or reps == 1:
            return fun.map(reps)
        return fun.map(reps, "thread", min(self.threads, reps))

    def _block_values(self, fun: ca.Function, idx: np.ndarray) -> ca.MX:
        # Kept differentiable (SX): nlpsol derives helper functions from ``g`` itself; the
        # hot paths (``jacobian_function``, ``hessian_function``) use the compiled blocks.
        local = ca.reshape(self.z[idx.ravel().tolist()], idx.shape[1], idx.shape[0])
        return ca.vec(self.map_block(fun, idx.shape[0])(local, self.P))

    # ------------------------------------------------------------------ derivatives
    def jacobian_function(self) -> ca.Function:
        """``(x, p) -> (g, jac_g_x)`` in the form ``nlpsol``'s ``jac_g`` option expects."""
        g, jac = assemble(self, "jac")
        return ca.Function("nlp_jac_g", [self.z, self.P], [g, jac], ["x", "p"], ["g", "jac_g_x"])

    def hessian_function(self, objective_hessian: ca.MX, constraint_curvature: bool = True,
                         upper: bool = True) -> ca.Function:
        """``(x, p, lam_f, lam_g) -> triu_hess_gamma_x_x`` for ``nlpsol``'s ``hess_lag``.

        ``objective_hessian`` (n_z, n_z) is the Hessian (or Gauss-Newton approximation) of
        the objective in ``z``; the constraint curvature is assembled block by block unless
        ``constraint_curvature`` is False (Gauss-Newton). ``upper``: IPOPT takes the upper
        triangle (``triu_hess_gamma_x_x``), sqpmethod the full matrix (``hess_gamma_x_x``).
        """
        lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", self.n_g)
        hess = ca.triu(lam_f * objective_hessian)
        if constraint_curvature:
            hess = hess + assemble(self, "hess", lam_g)
        if not upper:
            hess = hess + hess.T - ca.diag(ca.diag(hess))
        return ca.Function("nlp_hess_l", [self.z, self.P, lam_f, lam_g], [hess],
                           ["x", "p", "lam_f", "lam_g"],
                           ["triu_hess_gamma_x_x" if upper else "hess_gamma_x_x"])

    # ------------------------------------------------------------------ parameters and bounds
    def param(self, name: str) -> ca.MX:
        """The MX symbol of extra parameter ``name`` (for building a cost)."""
        if name not in self._extras:
            raise ValueError(f"name: no extra parameter {name!r}; have {list(self._extras)}")
        return self._extras[name]

    @property
    def weights(self) -> ca.MX:
        """MX symbol of the network weights p (n_p,)."""
        return self._p

    def parameter_vector(self, p: ArrayLike, obstacle: ArrayLike | None = None,
                         circle: ArrayLike | None = None, obstacle_span: ArrayLike | None = None,
                         **extras: ArrayLike) -> NDArray[np.float64]:
        """Numeric ``P``: weights ``p`` (n_p,), obstacle (5,) (default: none, zero height), and on
        the 6-DOF model the circle centre ``(x, y)`` (m, default the origin) and the obstacle's
        lateral span ``(y_start, y_end, ramp)`` (m, default across the whole course)."""
        p = np.asarray(p, float).ravel()
        if p.shape != (self.model.n_p,) or not np.all(np.isfinite(p)):
            raise ValueError(f"p must be {self.model.n_p} finite numbers")
        obs = np.array([0.0, 1.0, 1.0, 0.0, 0.0]) if obstacle is None else np.asarray(obstacle, float)
        if obs.shape != (N_OBSTACLE_PARAMETERS,):
            raise ValueError(f"obstacle must have shape ({N_OBSTACLE_PARAMETERS},)")
        parts = [p, obs]
        if self.n_geometry > N_OBSTACLE_PARAMETERS:
            parts.append(np.zeros(N_CIRCLE_PARAMETERS) if circle is None else np.asarray(circle, float).ravel())
            if parts[-1].shape != (N_CIRCLE_PARAMETERS,):
                raise ValueError(f"circle must have shape ({N_CIRCLE_PARAMETERS},)")
            parts.append(np.array(NO_SPAN) if obstacle_span is None else np.asarray(obstacle_span, float).ravel())
            if parts[-1].shape != (N_SPAN_PARAMETERS,) or parts[-1][2] <= 0 or parts[-1][0] > parts[-1][1]:
                raise ValueError("obstacle_span must be (y_start, y_end, ramp) with y_start <= y_end and ramp > 0")
        elif circle is not None or obstacle_span is not None:
            raise ValueError("circle, obstacle_span: only the 6-DOF model has the circle and span quantities")
        for name, size in self.extra_sizes.items():
            if name not in extras:
                raise ValueError(f"{name}: extra parameter missing")
            v = np.asarray(extras[name], float).ravel()
            if v.shape != (size,):
                raise ValueError(f"{name} must have {size} entries, got {v.size}")
            parts.append(v)
        sc = self.scaling
        parts.append(np.r_[sc.state_center, sc.state_scale, sc.rate_scale, sc.time_scale_s])
        return np.concatenate(parts)

    def variable_bounds(
        self,
        state_bounds: Mapping[str, tuple[float, float]],
        rate_bounds: Mapping[str, tuple[float, float]],
        initial: Mapping[str, tuple[float, float]] | None = None,
        final: Mapping[str, tuple[float, float]] | None = None,
        duration_bounds_s: tuple[float, float] = (0.0, np.inf),
        nodes: Mapping[int, Mapping[str, tuple[float, float]]] | None = None,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Scaled ``(lbx, ubx)`` (n_z,).

        Parameters
        ----------
        state_bounds : state/control name -> (lo, hi) at every node (SI, ``inf`` allowed).
        rate_bounds : control name -> (lo, hi) of du/dt (rad/s, W/s).
        initial, final : state/control name -> (lo, hi) at node 0 / N (intersected with the
            path bounds).
        duration_bounds_s : (T_min, T_max) of a free final time.
        nodes : node index (0..N) -> state/control name -> (lo, hi) at that node only
            (waypoints such as gates; intersected with the path bounds).
        """
        sc = self.scaling
        c, s = np.array(sc.state_center), np.array(sc.state_scale)
        lo = np.full((self.n_s, self.n + 1), -np.inf)
        hi = np.full((self.n_s, self.n + 1), np.inf)
        targets: list[tuple[slice | int, Mapping[str, tuple[float, float]], str]] = [
            (slice(None), state_bounds, "state_bounds"), (0, initial or {}, "initial"),
            (self.n, final or {}, "final"), *((k, m, f"nodes[{k}]") for k, m in (nodes or {}).items())]
        for where, mapping, arg in targets:
            if not isinstance(where, slice) and not 0 <= where <= self.n:
                raise ValueError(f"{arg}: node {where} is outside the grid's 0..{self.n}")
            for name, (a, b) in mapping.items():
                if name not in self.augmented_names:
                    raise ValueError(f"{arg}: {name!r} is not a state or control name")
                i = self.augmented_names.index(name)
                lo[i, where] = np.maximum(lo[i, where], a)
                hi[i, where] = np.minimum(hi[i, where], b)
            if arg == "state_bounds":
                every_lo, every_hi = lo[:, 0].copy(), hi[:, 0].copy()
        empty = np.argwhere(lo > hi)
        if empty.size:
            i, k = empty[0]
            raise ValueError(f"bounds of {self.augmented_names[i]} at node {k} are empty: "
                             f"[{lo[i, k]}, {hi[i, k]}] (initial/final outside state_bounds?)")
        lo = (lo - c[:, None]) / s[:, None]
        hi = (hi - c[:, None]) / s[:, None]
        wlo = np.full((self.n_u, self.n), -np.inf)
        whi = np.full((self.n_u, self.n), np.inf)
        for name, (a, b) in rate_bounds.items():
            if name not in CONTROL_NAMES:
                raise ValueError(f"rate_bounds: {name!r} is not a control name")
            i = CONTROL_NAMES.index(name)
            wlo[i], whi[i] = a / sc.rate_scale[i], b / sc.rate_scale[i]
        tl, th = ([duration_bounds_s[0] / sc.time_scale_s], [duration_bounds_s[1] / sc.time_scale_s]) \
            if self.free_time else ([], [])
        # Interior collocation states obey the every-node state bounds (keeps the model inside
        # its envelope between nodes); boundary-only ranges do not apply to them.
        reps = self.n_colloc // self.n_y
        clo = np.tile(((every_lo - c) / s)[:self.n_y, None], (reps, self.n))
        chi = np.tile(((every_hi - c) / s)[:self.n_y, None], (reps, self.n))
        lbx = np.concatenate([lo.ravel(order="F"), wlo.ravel(order="F"), clo.ravel(order="F"), tl])
        ubx = np.concatenate([hi.ravel(order="F"), whi.ravel(order="F"), chi.ravel(order="F"), th])
        return lbx, ubx

    def constraint_bounds(
        self,
        path: Mapping[str, tuple[float, float]] | None = None,
        initial: Mapping[str, tuple[float, float]] | None = None,
        final: Mapping[str, tuple[float, float]] | None = None,
        first_path_node: int = 0,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Scaled ``(lbg, ubg)`` (n_g,): defects zero; path/boundary quantities in ranges (SI).

        A quantity declared at construction but absent here is unbounded. Path constraints
        apply from node ``first_path_node`` on: a tracker whose node 0 is the measured plant
        state passes 1, since rows of a fixed state are constants the solver cannot change
        (an out-of-range measurement would make the QP infeasible).
        """
        if not isinstance(first_path_node, int) or not 0 <= first_path_node <= self.n:
            raise ValueError(f"first_path_node must be an integer in [0, {self.n}], got {first_path_node!r}")
        lbg, ubg = [np.zeros(self._n_defect)], [np.zeros(self._n_defect)]
        for names, mapping, reps in ((self.path, path or {}, self.n + 1),
                                     (self.initial, initial or {}, 1), (self.final, final or {}, 1)):
            if not names:
                continue
            lo = np.array([mapping.get(q, (-np.inf, np.inf))[0] / QUANTITY_SCALES[q] for q in names])
            hi = np.array([mapping.get(q, (-np.inf, np.inf))[1] / QUANTITY_SCALES[q] for q in names])
            lo, hi = np.tile(lo, (reps, 1)), np.tile(hi, (reps, 1))
            if reps == self.n + 1:
                lo[:first_path_node], hi[:first_path_node] = -np.inf, np.inf
            lbg.append(lo.ravel())
            ubg.append(hi.ravel())
        return np.concatenate(lbg), np.concatenate(ubg)

    # ------------------------------------------------------------------ packing
    def collocation_times(self) -> NDArray[np.float64]:
        """Fractions of an interval (d - 1,) where the interior collocation states sit."""
        if self.scheme != "radau":
            return np.zeros(0)
        return np.asarray(ca.collocation_points(self.degree, "radau")[:-1], float)

    def pack(self, y: ArrayLike, u: ArrayLike, rates: ArrayLike | None = None,
             duration_s: float | None = None, y_colloc: ArrayLike | None = None
             ) -> NDArray[np.float64]:
        """Scaled ``z`` from node states ``y`` (N+1, n_y), controls ``u`` (N+1, 5), rates (N, 5).

        ``rates`` default to the finite differences of ``u``; the interior collocation states
        ``y_colloc`` (N, d-1, n_y) default to linear interpolation between nodes.
        """
        sc = self.scaling
        y, u = np.asarray(y, float), np.asarray(u, float)
        if y.shape != (self.n + 1, self.n_y) or u.shape != (self.n + 1, self.n_u):
            raise ValueError(f"y and u must have shapes ({self.n + 1}, {self.n_y}) and ({self.n + 1}, {self.n_u})")
        if self.free_time and duration_s is None:
            raise ValueError("duration_s must be given for a free-time transcription")
        t = float(duration_s) if self.free_time and duration_s is not None else self._fixed_duration()
        if self.free_time and not t > 0:
            raise ValueError(f"duration_s must be > 0, got {duration_s!r}")
        if rates is None:
            rates = np.diff(u, axis=0) / (t / self.n)
        s = (np.hstack([y, u]) - np.array(sc.state_center)) / np.array(sc.state_scale)
        w = np.asarray(rates, float) / np.array(sc.rate_scale)
        frac = self.collocation_times()
        if y_colloc is None:
            y_colloc = y[:-1, None, :] + frac[None, :, None] * (y[1:] - y[:-1])[:, None, :]
        yc = (np.asarray(y_colloc, float) - np.array(sc.state_center[:self.n_y])) \
            / np.array(sc.state_scale[:self.n_y])
        zt = [t / sc.time_scale_s] if self.free_time else []
        return np.concatenate([s.ravel(), w.ravel(), yc.ravel(), zt])

    def unpack(self, z: ArrayLike) -> Unpacked:
        """Inverse of :meth:`pack`: ``times_s`` (N+1,), ``y``, ``u``, ``rates``, ``y_colloc``,
        ``duration_s``."""
        sc = self.scaling
        z = np.asarray(z, float).ravel()
        if z.shape != (self.n_z,):
            raise ValueError(f"z must have {self.n_z} entries, got {z.size}")
        ns, nw, nc = self._sizes
        s = z[:ns].reshape(self.n + 1, self.n_s) * np.array(sc.state_scale) + np.array(sc.state_center)
        w = z[ns: ns + nw].reshape(self.n, self.n_u) * np.array(sc.rate_scale)
        yc = z[ns + nw: ns + nw + nc].reshape(self.n, self.n_colloc // self.n_y, self.n_y) \
            * np.array(sc.state_scale[:self.n_y]) + np.array(sc.state_center[:self.n_y])
        t = float(z[-1] * sc.time_scale_s) if self.free_time else self._fixed_duration()
        return {"times_s": np.linspace(0.0, t, self.n + 1), "y": s[:, :self.n_y], "u": s[:, self.n_y:],
                "rates": w, "y_colloc": yc, "duration_s": t}

    # ------------------------------------------------------------------ cost helpers
    def rate_effort(self, weights: ArrayLike | ca.MX) -> ca.MX:
        """``sum_k dt * sum_j weights_j (w_kj / rate_scale_j)^2`` (s): scaled control-rate effort."""
        r = self.rates / ca.repmat(ca.DM(self.scaling.rate_scale).T, self.n, 1)
        wts = weights if isinstance(weights, ca.MX) else ca.DM(np.asarray(weights, float))
        return self.dt * ca.sum1(ca.mtimes(r * r, wts))

    def residual_function(self) -> ca.Function:
        """``(z, P) -> g`` (scaled), for checks outside a solver."""
        return ca.Function("g", [self.z, self.P], [self.g])
