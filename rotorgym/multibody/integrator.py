"""Generalized-alpha integration of index-3 multibody DAEs (Arnold & Bruls 2007).

Per step of size ``h`` the unknowns are ``q_{n+1}`` and the scaled multipliers
``mu = beta h^2 lambda_{n+1}``; with

    a_{n+1}   = (q_{n+1} - q_n - h v_n - h^2 (1/2 - beta) a_n) / (beta h^2)
    v_{n+1}   = v_n + h (1 - gamma) a_n + h gamma a_{n+1}
    qdd_{n+1} = ((1 - a_m) a_{n+1} + a_m a_n - a_f qdd_n) / (1 - a_f)

Newton solves ``S [beta h^2 (M qdd - f) + Phi_q^T mu] = 0`` and ``Phi(q_{n+1}, t_{n+1}) = 0``
(``S`` a constant diagonal row scaling, the inverse mass diagonal).  Multiplying the
dynamics by ``beta h^2`` is the Arnold-Bruls scaling of constraint rows and multipliers by
``1/(beta h^2)``: the iteration matrix tends to ``[S M (1-a_m)/(1-a_f), S Phi_q^T;
Phi_q, 0]`` as ``h -> 0`` and its conditioning does not depend on ``h``.

First-order states ``dz/dt = g(q, qd, z, t, p)`` (e.g. dynamic inflow) join the same
Newton solve with the first-order generalized-alpha method of Jansen, Whiting & Hulbert
(2000): ``z_{n+1} = z_n + h zd_n + h g1 (zd_{n+1} - zd_n)`` and
``zd_{n+am1} = g(x_{n+af1})`` with ``am1 = (3 - rho)/(2 (1 + rho))``, ``af1 = 1/(1 + rho)``,
``g1 = 1/2 + am1 - af1`` (second order, A-stable, same ``rho_inf``).

With ``rho_inf_states = 0`` (``af1 = 1``, second order and L-stable) the rates are
evaluated at ``t_{n+1}`` with the same arguments as the dynamics, and common-subexpression
elimination shares everything the two have in common (for a rotor: the whole lifting line,
which then runs once per residual instead of twice).

Speed: one step (predictor, Newton iterations, update) is chained over a whole window with
``Function.mapaccum`` and compiled once per window length (:mod:`rotorgym.codegen`), so
Python is entered once per window.  Newton uses the exact CasADi (automatic
differentiation) Jacobian.  With ``jacobian_interval = 1`` it is evaluated and factorized
(sparse QR) at every iteration (full Newton).  With ``jacobian_interval = K > 1``
(modified Newton, as DYMORE and MBDyn offer) it is evaluated at the predictor of the first
step of a window, inverted once, and reused for the following steps as long as each of
them converges within ``max_newton_iter`` iterations and for at most K steps; the step
that does not converge is redone with a matrix evaluated at its own predictor.  So the
matrix is refreshed as often as the motion needs (twice a window in hover, more in a
maneuver), a stale matrix costs iterations, never accuracy: every accepted step solves the
same equations to the same tolerance.  With a periodic coordinate (the rotor azimuth) the
matrices are kept per azimuth bin; a step whose bin has none (or whose matrix just failed)
first tries the matrix evaluated within the last ``BORROW_STEPS`` steps, a bin or two away but
current, before evaluating its own: under violent inputs (an RL policy early in training)
that takes the exact Jacobians from 39 to 11 per 0.2 s window on the comprehensive plant.
Compiled, a window is one call of the Jacobian and one call of the step sequence per refresh.
Iterations stop once the residual is below ``newton_tol`` (CasADi ``Function.if_else`` with
short-circuit evaluation).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from rotorgym.codegen import DEFAULT_FLAGS, BufferedFunction, compile_function, compiler_available
from rotorgym.multibody.system import DAESystem

# The exact Jacobian of a rotor step is some 3e5 operations; gcc -O1 compiles it in about a
# minute (-O2: several), and it runs only a few times a window.
JACOBIAN_FLAGS: tuple[str, ...] = ("-O1", "-fPIC", "-shared")
# Steps for which a freshly evaluated iteration matrix is tried first at later steps whose
# own azimuth bin has none (see GeneralizedAlpha._advance_modified; with a periodic
# coordinate only: without one, a matrix serves at most jacobian_interval steps).
BORROW_STEPS = 8


def _norm_inf(r: ca.MX) -> ca.MX:
    """``max |r_i|``, but NaN or inf if any entry is (CasADi's ``norm_inf`` uses ``fmax``,
    which drops NaN, so a NaN residual would pass for converged). The tiny factor carries
    NaN and inf and adds at most 1e-280 otherwise; ``0 *`` would be simplified away."""
    return ca.norm_inf(r) + 1e-300 * ca.sumsqr(r)


def first_order_coefficients(rho_inf: float) -> tuple[float, float, float]:
    """``(alpha_m, alpha_f, gamma)`` of first-order generalized-alpha (Jansen et al. 2000)."""
    alpha_coefficients(rho_inf)  # validates
    r = float(rho_inf)
    am, af = 0.5 * (3.0 - r) / (1.0 + r), 1.0 / (1.0 + r)
    return am, af, 0.5 + am - af


def alpha_coefficients(rho_inf: float) -> tuple[float, float, float, float]:
    """Return ``(alpha_m, alpha_f, gamma, beta)`` for spectral radius ``rho_inf`` in [0, 1]."""
    try:
        r = float(rho_inf)
    except (TypeError, ValueError):
        raise ValueError(f"rho_inf must be a number in [0, 1], got {rho_inf!r}") from None
    if not 0.0 <= r <= 1.0:
        raise ValueError(f"rho_inf must be in [0, 1], got {rho_inf!r}")
    am = (2.0 * r - 1.0) / (r + 1.0)
    af = r / (r + 1.0)
    gamma = 0.5 + af - am
    beta = 0.25 * (gamma + 0.5) ** 2
    return am, af, gamma, beta


class NewtonDivergence(RuntimeError):
    """Newton did not converge in a step; the caller's state is left untouched.

    Attributes
    ----------
    time_s : float
        Time at the end of the failed step (s).
    residual_norm : float
        Scaled residual infinity norm reached (``nan`` if not finite).
    last_good_state : DAEState or None
        State at the end of the last converged step.
    """

    def __init__(self, time_s: float, residual_norm: float, last_good_state: Any = None) -> None:
        super().__init__(f"Newton diverged at t = {time_s:.6g} s (residual {residual_norm:.3g})")
        self.time_s = float(time_s)
        self.residual_norm = float(residual_norm)
        self.last_good_state = last_good_state


@dataclass(frozen=True)
class DAEState:
    """Integrator state: time (s), q, qd, pseudo-acceleration a, qdd (n_q,), lam (n_lam,),
    first-order states z and their rates zd (n_z,)."""

    t_s: float
    q: np.ndarray
    qd: np.ndarray
    a: np.ndarray
    qdd: np.ndarray
    lam: np.ndarray
    z: np.ndarray = field(default_factory=lambda: np.zeros(0))
    zd: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def pack(self) -> np.ndarray:
        return np.concatenate([self.q, self.qd, self.a, self.qdd, self.lam, self.z, self.zd])


@dataclass(frozen=True)
class WindowResult:
    """Trajectory over a window; arrays have one row per substep (end of each step)."""

    state: DAEState
    t_s: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    lam: np.ndarray
    outputs: np.ndarray
    residual_norm: np.ndarray
    z: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))


def window_steps(step_s: float, duration_s: float) -> int:
    """Number of steps of ``step_s`` in ``duration_s``; ``ValueError`` unless an integer > 0."""
    try:
        d = float(duration_s)
    except (TypeError, ValueError):
        raise ValueError(f"duration_s must be a number, got {duration_s!r}") from None
    n = int(round(d / step_s))
    if n < 1 or abs(n * step_s - d) > 1e-9 * max(1.0, abs(d)):
        raise ValueError(f"duration_s = {duration_s!r} is not a positive integer multiple of "
                         f"step_s = {step_s!r}")
    return n


def window_params(system: DAESystem, params: Any, n_steps: int) -> np.ndarray:
    """Parameters of a window: (n_p, n_steps) as given (checked) or (n_p, 1) constant."""
    p = np.asarray(params, dtype=float) if isinstance(params, np.ndarray) else None
    if p is not None and p.ndim == 2:
        if p.shape != (system.n_p, n_steps) or not np.all(np.isfinite(p)):
            raise ValueError(f"params must have shape ({system.n_p}, {n_steps}) when 2-D")
        return p
    return system.params(params)[:, None]


def unpack_state(system: DAESystem, x: np.ndarray, t_s: float) -> DAEState:
    """:class:`DAEState` from a packed state (:meth:`DAEState.pack` order)."""
    n, m, nz = system.n_q, system.n_lam, system.n_z
    k = 4 * n + m
    return DAEState(float(t_s), x[:n].copy(), x[n:2 * n].copy(), x[2 * n:3 * n].copy(),
                    x[3 * n:4 * n].copy(), x[4 * n:k].copy(), x[k:k + nz].copy(),
                    x[k + nz:k + 2 * nz].copy())


def window_result(system: DAESystem, state: DAEState, t: np.ndarray, x_all: np.ndarray, r: np.ndarray,
                  y_all: np.ndarray, accept_tol: float) -> WindowResult:
    """The window's :class:`WindowResult` from packed states ``x_all`` (nx, N), residual
    norms ``r`` (N,) and outputs ``y_all`` (ny, N); :class:`NewtonDivergence` with the last
    good state at the first step above ``accept_tol``."""
    n, m, nz = system.n_q, system.n_lam, system.n_z
    bad = np.nonzero(~(r <= accept_tol))[0]
    if bad.size:
        k = int(bad[0])
        last = state if k == 0 else unpack_state(system, x_all[:, k - 1], t[k - 1])
        raise NewtonDivergence(t[k], r[k] if np.isfinite(r[k]) else float("nan"), last)
    return WindowResult(unpack_state(system, x_all[:, -1], t[-1]), t, x_all[:n].T.copy(),
                        x_all[n:2 * n].T.copy(), x_all[3 * n:4 * n].T.copy(), x_all[4 * n:4 * n + m].T.copy(),
                        np.asarray(y_all).T.copy(), r, x_all[4 * n + m:4 * n + m + nz].T.copy())


class WindowIntegrator:
    """What the fixed-step integrators of a :class:`DAESystem` share (a mixin of
    :class:`GeneralizedAlpha` and :class:`~rotorgym.multibody.energy_decaying.EnergyDecaying`,
    which provide ``system`` and ``step_s``): window bookkeeping and the consistent start."""

    def substeps(self, duration_s: float) -> int:
        """Number of steps in ``duration_s``; ``ValueError`` unless it is an integer > 0."""
        return window_steps(self.step_s, duration_s)

    def advance(self, state: DAEState, duration_s: float, params: Any = None) -> WindowResult:
        """Integrate one window of ``duration_s`` (an integer number of steps).

        Parameters
        ----------
        state : DAEState
            Start state (not modified); from this integrator's ``initial_state`` or a
            previous window.
        duration_s : float
            Window length (s).
        params : None, dict, array (n_p,) or array (n_p, N)
            Model parameters, constant or one column per substep.

        Raises
        ------
        NewtonDivergence
            A step failed; ``last_good_state`` is the end of the last converged step.
        """
        if not isinstance(state, DAEState):
            raise TypeError("state must be a DAEState")
        n_steps = self.substeps(duration_s)
        p = window_params(self.system, params, n_steps)
        t = state.t_s + self.step_s * np.arange(1, n_steps + 1)
        x_all, r, y_all = self._integrate_window(state.pack(), t, p)
        return window_result(self.system, state, t, x_all, r, y_all, self.accept_tol)

    def _integrate_window(self, x0: np.ndarray, t: np.ndarray,
                          p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Packed states (nx, N), residual norms (N,) and outputs (ny, N) of the steps ending
        at ``t`` (N,) from the packed state ``x0``; each integrator's own scheme."""
        raise NotImplementedError

    def _consistent_start(self, q: Any, qd: Any, t_s: float, params: Any, project: bool,
                          z: Any) -> tuple[np.ndarray, ...]:
        """``(p, q, qd, qdd, lam, z, zd)``: ``q, qd`` projected onto the constraints (unless
        ``project`` is False), consistent accelerations and multipliers, state rates."""
        s = self.system
        p = s.params(params)
        q, qd = s.project(q, qd, t_s, p) if project else (s._vec(q, "q"), s._vec(qd, "qd"))
        zz = s.states(z)
        qdd, lam = s.consistent_accelerations(q, qd, t_s, p, zz)
        zd = np.array(s.functions["rates"](q, qd, zz, t_s, p), dtype=float).reshape(-1)
        return p, q, qd, qdd, lam, zz.copy(), zd

    def _unpack(self, x: np.ndarray, t_s: float) -> DAEState:
        return unpack_state(self.system, x, t_s)


@dataclass
class GeneralizedAlpha(WindowIntegrator):
    """Fixed-step generalized-alpha integrator for a :class:`DAESystem`.

    Parameters
    ----------
    system : DAESystem
        The model's DAE.
    step_s : float
        Fixed step (s), > 0.
    rho_inf : float
        Spectral radius at infinite frequency in [0, 1] (1: no numerical dissipation).
    newton_tol : float
        Absolute tolerance on the scaled residual (rad, m) of the Newton iteration.
    max_newton_iter : int
        Newton iterations per step (the loop stops earlier when converged).
    accept_tol : float
        Residual above which a step counts as diverged (:class:`NewtonDivergence`).
    compile : bool, "auto" or "background"
        Compile window functions with the C compiler (``"auto"``: if one is available;
        ``"background"``: if one is available, without waiting -- the virtual machine runs
        until the library is built, see :func:`rotorgym.codegen.compile_function`).
    velocity_projection : bool or None
        ``None`` (default): only when ``rho_inf = 1``.  After each step, replace
        ``v_{n+1}`` by its mass-orthogonal projection onto
        ``Phi_q v + Phi_t = 0`` (a KKT solve; ``M`` may be singular where the constraints
        fix the motion).  Index-3 generalized-alpha
        leaves an undamped oscillating drift in constrained velocity components at
        ``rho_inf = 1``; where forces depend on those components (e.g. quaternion rates)
        it can grow.  The projection cannot add kinetic energy and keeps second order.
    rho_inf_states : float or None
        Spectral radius of the first-order (state) integrator; ``None``: ``rho_inf``.
        ``0`` evaluates the state rates at ``t_{n+1}`` with the dynamics' arguments, so
        the shared subexpressions are computed once (module docstring).
    jacobian_interval : int
        1: full Newton (a Jacobian every iteration).  K > 1: modified Newton with at most K
        steps sharing one exact Jacobian, refreshed earlier when a step does not converge
        within ``max_newton_iter`` iterations (module docstring).
    periodic_coordinate, periodic_bins : int or None, int
        Modified Newton only. Index of an angle coordinate (rad) along which the iteration
        matrix is periodic (a rotor's azimuth) and the number of bins per revolution: each
        bin keeps its own matrix (the Jacobian bank), so in periodic motion a matrix
        evaluated one revolution earlier serves again. ``None``: one matrix for all steps.
    """

    system: DAESystem
    step_s: float
    rho_inf: float = 0.8
    newton_tol: float = 1e-10
    max_newton_iter: int = 8
    accept_tol: float = 1e-7
    compile: bool | str = "auto"
    velocity_projection: bool | None = None
    rho_inf_states: float | None = None
    jacobian_interval: int = 1
    periodic_coordinate: int | None = None
    periodic_bins: int = 0
    _windows: dict[str, Any] = field(default_factory=dict, init=False, repr=False)
    _bank: dict[int, np.ndarray] = field(default_factory=dict, init=False, repr=False)
    #: exact Jacobians evaluated by modified Newton so far (a diagnostic, e.g. per window)
    jacobian_evaluations: int = field(default=0, init=False)

    def __post_init__(self) -> None:
        if not isinstance(self.system, DAESystem):
            raise TypeError("system must be a DAESystem (model.build())")
        h = float(self.step_s) if isinstance(self.step_s, (int, float)) else float("nan")
        if not np.isfinite(h) or h <= 0:
            raise ValueError(f"step_s must be a finite number > 0, got {self.step_s!r}")
        self.step_s = h
        self.coefficients = alpha_coefficients(self.rho_inf)
        if self.rho_inf_states is None:
            self.rho_inf_states = self.rho_inf
        try:
            self.state_coefficients = first_order_coefficients(self.rho_inf_states)
        except ValueError:
            raise ValueError(f"rho_inf_states must be in [0, 1], got {self.rho_inf_states!r}") from None
        for name in ("newton_tol", "accept_tol"):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not v > 0:
                raise ValueError(f"{name} must be > 0, got {v!r}")
        if not isinstance(self.max_newton_iter, int) or self.max_newton_iter < 1:
            raise ValueError(f"max_newton_iter must be an int >= 1, got {self.max_newton_iter!r}")
        if (not isinstance(self.jacobian_interval, int) or isinstance(self.jacobian_interval, bool)
                or self.jacobian_interval < 1):
            raise ValueError(f"jacobian_interval must be an int >= 1, got {self.jacobian_interval!r}")
        if self.periodic_coordinate is not None:
            ok = (isinstance(self.periodic_coordinate, int) and 0 <= self.periodic_coordinate < self.system.n_q
                  and isinstance(self.periodic_bins, int) and self.periodic_bins >= 1)
            if not ok:
                raise ValueError("periodic_coordinate must be a coordinate index and periodic_bins an int >= 1, "
                                 f"got {self.periodic_coordinate!r}, {self.periodic_bins!r}")
        if self.velocity_projection is None:
            self.velocity_projection = self.coefficients[0] == 0.5  # rho_inf = 1
        if self.compile not in (True, False, "auto", "background"):
            raise ValueError(f"compile must be True, False, 'auto' or 'background', got {self.compile!r}")
        self._build_step()

    # ------------------------------------------------------------------ symbolic step
    def _build_step(self) -> None:
        """Build the SX residual and Jacobian of one step and the MX step functions.

        Sets ``_residual (z, par) -> g``, ``_jacobian (z, par) -> (dg/dz, g)``,
        ``_update``, ``_step (x, t1, p, c) -> (x1, |g|, y)`` (full Newton) and, for
        ``jacobian_interval > 1``, ``_step_modified (x, t1, p, c, jinv) -> (x1, |g|, y)``.
        """
        s = self.system
        n, m, nz = s.n_q, s.n_lam, s.n_z
        dyn, phi, rates = s.functions["dynamics"], s.functions["phi"], s.functions["rates"]
        mass0 = np.array(s.functions["mass"](s.default_q, 0.0, s.params()))
        scale = 1.0 / np.maximum(np.abs(np.diag(mass0)), 1e-12 + 1e-9 * np.abs(mass0).max())
        z = ca.SX.sym("z", n + m + nz)
        qn, vn, an, qddn = (ca.SX.sym(nm, n) for nm in ("qn", "vn", "an", "qddn"))
        zn, zdn = ca.SX.sym("zn", nz), ca.SX.sym("zdn", nz)
        t1, p = ca.SX.sym("t1"), ca.SX.sym("p", s.n_p)
        cs = ca.SX.sym("c", 8)
        h, beta, gamma, am, af, am1, af1, g1 = (cs[i] for i in range(8))
        par = ca.vertcat(qn, vn, an, qddn, zn, zdn, t1, p, cs)
        q1 = z[:n]
        mu = z[n:n + m] if m else ca.SX(0, 1)
        z1 = z[n + m:] if nz else ca.SX(0, 1)
        bh2 = beta * h**2
        a1 = (q1 - qn - h * vn - h**2 * (0.5 - beta) * an) / bh2
        v1 = vn + h * (1 - gamma) * an + h * gamma * a1
        qdd1 = ((1 - am) * a1 + am * an - af * qddn) / (1 - af)
        # = bh2 (M qdd - f) + Phi_q^T mu
        r_dyn = bh2 * dyn(q1, v1, qdd1, mu / bh2, t1, p, z1)
        rows = [ca.DM(scale) * r_dyn, phi(q1, t1, p)[0]]
        zd1 = zdn + (z1 - zn - h * zdn) / (h * g1) if nz else ca.SX(0, 1)
        if nz:
            if self.state_coefficients[1] == 1.0:
                # rates at t_{n+1} with the dynamics' own arguments: cse() below merges
                # the two evaluations of everything they share
                rate = rates(q1, v1, z1, t1, p)
            else:
                def mid(x0: ca.SX, x1: ca.SX) -> ca.SX:
                    return x0 + af1 * (x1 - x0)

                rate = rates(mid(qn, q1), mid(vn, v1), mid(zn, z1), t1 - (1 - af1) * h, p)
            rows.append(h * (zdn + am1 * (zd1 - zdn) - rate))
        g = ca.cse(ca.vertcat(*rows))
        self._residual = ca.Function("ga_residual", [z, par], [g])
        self._jacobian = ca.Function("ga_jacobian", [z, par], [ca.jacobian(g, z), g])
        self._update = ca.Function("ga_update", [z, par], [v1, a1, qdd1, mu / bh2,
                                                            zd1 if nz else ca.SX(0, 1)])
        nx = 4 * n + m + 2 * nz
        x = ca.MX.sym("x", nx)
        t1x, px, cx = ca.MX.sym("t1"), ca.MX.sym("p", s.n_p), ca.MX.sym("c", 8)
        guess, parx = self._predictor(x, t1x, px, cx)
        # numeric predictor for the Jacobian refreshes (small: the virtual machine, buffered)
        self._predict = BufferedFunction(ca.Function("ga_predict", [x, t1x, px, cx], [guess, parx]))
        zs, r_end = self._newton()(guess, parx)
        self._step = self._finish_step(x, t1x, px, cx, zs, r_end, "ga_step")
        self._step_modified = None
        if self.jacobian_interval > 1:
            # Residual and outputs in one function: every iterate's outputs come with its
            # residual for about 7 % more operations (shared lifting line), instead of a
            # separate outputs pass per step.  After a velocity projection the outputs
            # must be those of the projected velocity, so that case keeps the pass.
            tpos = 4 * n + 2 * nz
            y_of_z = s.functions["outputs"](q1, v1, qdd1, mu / bh2, par[tpos], par[tpos + 1:tpos + 1 + s.n_p], z1)
            gy = ca.cse(ca.vertcat(g, y_of_z))
            self._residual_outputs = ca.Function("ga_residual_outputs", [z, par],
                                                 [gy[:g.numel()], gy[g.numel():]])
            jinv = ca.MX.sym("jinv", n + m + nz, n + m + nz)
            zs, r_end, y_end = self._modified_newton()(guess, parx, jinv)
            self._step_modified = self._finish_step(x, t1x, px, cx, zs, r_end, "ga_step_modified", jinv,
                                                    None if self.velocity_projection and m > 0 else y_end)

    def _run_function(self, n: int) -> ca.Function:
        """``(x, t (1,n), p (n_p,n), c, jinv (nu, nu n), n_run) -> (X (nx,n), r (1,n), Y (ny,n), n_ok)``.

        Modified-Newton steps, step ``i`` with the inverse iteration matrix
        ``jinv[:, i nu:(i+1) nu]``, one after
        the other while each converges (``|g| <= newton_tol``) and at most ``n_run`` of
        them; ``n_ok`` counts the converged ones. The step that did not converge is column
        ``n_ok`` (left for the caller to redo), the columns after it are not computed
        (CasADi's switch evaluates only the branch taken).
        """
        s = self.system
        nu = s.n_q + s.n_lam + s.n_z
        nx, ny = self._step.size1_in(0), self._step.size1_out(2)
        x = ca.MX.sym("x", nx)
        t, p, c = ca.MX.sym("t", 1, n), ca.MX.sym("p", s.n_p, n), ca.MX.sym("c", 8)
        jinv, n_run = ca.MX.sym("jinv", nu, nu * n), ca.MX.sym("n_run")
        xs, t1, p1, j1 = ca.MX.sym("x", nx), ca.MX.sym("t1"), ca.MX.sym("p", s.n_p), ca.MX.sym("j", nu, nu)
        skip = ca.Function("ga_skip", [xs, t1, p1, c, j1],
                           [xs, ca.MX(np.inf), ca.MX.zeros(ny)])
        step = ca.Function.if_else("ga_step_if", self._step_modified, skip)
        cols_x, cols_r, cols_y = [], [], []
        ok, n_ok, xi = ca.MX(1), ca.MX(0), x
        for i in range(n):
            go = ca.logic_and(ok, i < n_run)
            xn, ri, yi = step(go, xi, t[i], p[:, i], c, jinv[:, i * nu:(i + 1) * nu])
            ok = ca.logic_and(go, ri <= self.newton_tol)
            n_ok = n_ok + ok
            cols_x.append(xn)
            cols_r.append(ri)
            cols_y.append(yi)
            xi = ca.if_else(ok, xn, xi)
        return ca.Function(f"ga_run_{n}", [x, t, p, c, jinv, n_run],
                           [ca.horzcat(*cols_x), ca.horzcat(*cols_r), ca.horzcat(*cols_y), n_ok])

    def _iteration_matrix_function(self) -> ca.Function:
        """``(z, par) -> dg/dz`` (dense, exact by automatic differentiation)."""
        z = ca.MX.sym("z", self._jacobian.size1_in(0))
        par = ca.MX.sym("par", self._jacobian.size1_in(1))
        return ca.Function("ga_iteration_matrix", [z, par], [ca.densify(self._jacobian(z, par)[0])])

    def _unknowns(self, x: np.ndarray, t1: float, p: np.ndarray, c: np.ndarray,
                  x1: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Newton unknowns ``z`` and step parameters ``par`` of the step from the packed state
        ``x``: at the predictor (:meth:`_predictor`), or, given the step's packed result
        ``x1``, at that iterate."""
        z0, par = (a.copy() for a in self._predict(x, t1, p, c))
        if x1 is None:
            return z0, par
        s = self.system
        n, m, nz = s.n_q, s.n_lam, s.n_z
        bh2 = c[1] * c[0] ** 2
        return np.concatenate([x1[:n], bh2 * x1[4 * n:4 * n + m], x1[4 * n + m:4 * n + m + nz]]), par

    def _predictor(self, x: ca.MX, t1: ca.MX, p: ca.MX, c: ca.MX) -> tuple[ca.MX, ca.MX]:
        """Newton start ``q_n + h v_n + c2 h^2 a_n`` (with ``mu`` and ``z`` extrapolated) and
        the step's parameter vector, from the packed state ``x``."""
        s = self.system
        n, m, nz = s.n_q, s.n_lam, s.n_z
        qn_, vn_, an_, qddn_ = [x[i * n:(i + 1) * n] for i in range(4)]
        lamn_ = x[4 * n:4 * n + m]
        zn_, zdn_ = x[4 * n + m:4 * n + m + nz], x[4 * n + m + nz:]
        hx, bx = c[0], c[1]
        # first order at rho_inf = 1, where the pseudo-accelerations of constrained
        # directions carry undamped noise
        c2 = 0.5 if self.coefficients[0] != 0.5 else 0.0
        parts = [qn_ + hx * vn_ + c2 * hx**2 * an_]
        parts += [bx * hx**2 * lamn_] if m else []
        parts += [zn_ + hx * zdn_] if nz else []
        return ca.vertcat(*parts), ca.vertcat(qn_, vn_, an_, qddn_, zn_, zdn_, t1, p, c)

    def _finish_step(self, x: ca.MX, t1: ca.MX, p: ca.MX, c: ca.MX, zs: ca.MX, r_end: ca.MX,
                     name: str, jinv: ca.MX | None = None, y: ca.MX | None = None) -> ca.Function:
        """Step function ``(x, t1, p, c[, jinv]) -> (x1, |g|_inf, y)`` from the converged
        unknowns ``zs``: velocities, accelerations, multipliers, optional velocity
        projection, outputs (``y``, unless given)."""
        s = self.system
        n, m, nz = s.n_q, s.n_lam, s.n_z
        _, parx = self._predictor(x, t1, p, c)
        v1x, a1x, qdd1x, lam1x, zd1x = self._update(zs, parx)
        q1x = zs[:n]
        z1x = zs[n + m:] if nz else ca.MX(0, 1)
        if self.velocity_projection and m > 0:
            # Mass-orthogonal projection of v onto dPhi/dt = 0: the least-kinetic-energy
            # velocity obeying the velocity constraints (removes the undamped drift of
            # constrained velocity components that index-3 schemes show at rho_inf = 1).
            mass1 = s.functions["mass"](q1x, t1, p)
            _, jac1 = s.functions["phi"](q1x, t1, p)
            phi_t = s.functions["phi_rates"](q1x, v1x, t1, p)[1]
            kkt = ca.blockcat([[mass1, jac1.T], [jac1, ca.MX(m, m)]])
            rhs = ca.vertcat(ca.MX(n, 1), ca.mtimes(jac1, v1x) + phi_t)
            v1x = v1x + ca.solve(kkt, -rhs, "qr")[:n]
        if y is None:
            y = s.functions["outputs"](q1x, v1x, qdd1x, lam1x, t1, p, z1x)
        x1 = ca.vertcat(q1x, v1x, a1x, qdd1x, *([lam1x] if m else []),
                        *([z1x, zd1x] if nz else []))
        ins = [x, t1, p, c] + ([jinv] if jinv is not None else [])
        return ca.Function(name, ins, [x1, _norm_inf(r_end), y])

    def _modified_newton(self) -> ca.Function:
        """``(z, par, jinv) -> (z_end, g(z_end), y(z_end))``: up to ``max_newton_iter``
        iterations ``z -= jinv g(z)``, each taken only while ``|g| > newton_tol``, with the
        outputs ``y`` of every iterate evaluated together with its residual."""
        gy, tol = self._residual_outputs, self.newton_tol
        nz, npar = gy.size1_in(0), gy.size1_in(1)
        ny = gy.size1_out(1)
        z, par, r, y = ca.MX.sym("z", nz), ca.MX.sym("par", npar), ca.MX.sym("r", nz), ca.MX.sym("y", ny)
        jinv = ca.MX.sym("jinv", nz, nz)
        done = ca.Function("ga_modified_done", [z, par, r, y, jinv], [z, r, y])
        f = done
        for k in range(1, self.max_newton_iter + 1):
            z1 = z - ca.mtimes(jinv, r)
            r1, y1 = gy(z1, par)
            if f is done:
                out = [z1, r1, y1]
            else:
                out = ca.Function.if_else(f"ga_modified_if_{k}", f, done)(_norm_inf(r1) > tol, z1, par, r1, y1, jinv)
            f = ca.Function(f"ga_modified_{k}", [z, par, r, y, jinv], out)
        r0, y0 = gy(z, par)
        out = ca.Function.if_else("ga_modified_if", f, done)(_norm_inf(r0) > tol, z, par, r0, y0, jinv)
        return ca.Function("ga_newton_modified", [z, par, jinv], out)

    def _newton(self) -> ca.Function:
        """Full Newton ``(z, par) -> (z_end, g(z_end))``: up to ``max_newton_iter``
        iterations, each with the exact Jacobian and a sparse QR (the first Jacobian
        evaluated together with the residual at the predictor); each iteration after the
        first is taken only while the residual exceeds ``newton_tol``."""
        gfun, jfun, tol = self._residual, self._jacobian, self.newton_tol
        nz, npar = self._residual.size1_in(0), self._residual.size1_in(1)
        z, par, r = ca.MX.sym("z", nz), ca.MX.sym("par", npar), ca.MX.sym("r", nz)
        done = ca.Function("ga_newton_done", [z, par, r], [z, r])

        def build(count: int, tail: ca.Function, label: str) -> ca.Function:
            """``(z, par, r) -> (z, r)``: up to ``count`` iterations from an iterate whose
            residual ``r`` is above tolerance, then ``tail`` if still above."""
            f = tail
            for k in range(1, count + 1):
                z1 = z - ca.solve(jfun(z, par)[0], r, "qr")
                r1 = gfun(z1, par)
                if f is done:
                    out = [z1, r1]
                else:
                    cont = ca.Function.if_else(f"{label}_if_{k}", f, done)
                    out = cont(_norm_inf(r1) > tol, z1, par, r1)
                f = ca.Function(f"{label}_{k}", [z, par, r], out)
            return f

        jac0, r0 = jfun(z, par)
        z1 = z - ca.solve(jac0, r0, "qr")
        r1 = gfun(z1, par)
        if self.max_newton_iter > 1:
            more = build(self.max_newton_iter - 1, done, "ga_newton")
            z1, r1 = ca.Function.if_else("ga_newton_if", more, done)(_norm_inf(r1) > tol, z1, par, r1)
        return ca.Function("ga_newton", [z, par], [z1, r1])

    def _function(self, key: str, build: Any, flags: tuple[str, ...] = DEFAULT_FLAGS) -> Any:
        """Build (once) and, if enabled, compile a function of this integrator."""
        if key not in self._windows:
            fn = build()
            use_cc = self.compile in (True, "background") or (self.compile == "auto" and compiler_available())
            self._windows[key] = (compile_function(fn, flags, background=self.compile == "background")
                                  if use_cc else fn)
        return self._windows[key]

    def window_function(self, n_substeps: int) -> ca.Function:
        """Full-Newton function of one window: ``(x0, t (1,N), p (n_p,N), c) -> (X, r, Y)``."""
        return self._function(f"window_{n_substeps}",
                              lambda: self._step.mapaccum(f"ga_window_{n_substeps}", n_substeps))

    def prepare(self, duration_s: float) -> None:
        """Build (and compile) everything a window of ``duration_s`` needs, ahead of use."""
        n = self.substeps(duration_s)
        if self.jacobian_interval == 1:
            self.window_function(n)
        else:
            self._function(f"run_{n}", lambda: self._run_function(n))
            self._function("iteration_matrix", self._iteration_matrix_function, JACOBIAN_FLAGS)

    # ------------------------------------------------------------------ numeric API
    def initial_state(self, q: Any, qd: Any, t_s: float = 0.0, params: Any = None,
                      project: bool = True, z: Any = None) -> DAEState:
        """Consistent initial state: projected ``q, qd``, accelerations, multipliers and
        first-order state rates (``z``: defaults of :meth:`MultibodyModel.add_state`)."""
        _, q, qd, qdd, lam, zz, zd = self._consistent_start(q, qd, t_s, params, project, z)
        return DAEState(float(t_s), q, qd, qdd.copy(), qdd, lam, zz, zd)

    def _integrate_window(self, x0: np.ndarray, t: np.ndarray,
                          p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        am, af, gamma, beta = self.coefficients
        c = np.array([self.step_s, beta, gamma, am, af, *self.state_coefficients])
        if self.jacobian_interval != 1:
            return self._advance_modified(x0, t, p, c)
        x_all, r_all, y_all = self.window_function(t.size)(x0, t[None, :], p, c)
        return np.array(x_all), np.array(r_all).reshape(-1), np.array(y_all)

    def _buffered(self, key: str, build: Any, flags: tuple[str, ...] = DEFAULT_FLAGS) -> BufferedFunction:
        """:class:`~rotorgym.codegen.BufferedFunction` of :meth:`_function` ``key``."""
        bkey = f"buffered_{key}"
        if bkey not in self._windows:
            self._windows[bkey] = BufferedFunction(self._function(key, build, flags))
        return self._windows[bkey]

    def _inverse_iteration_matrix(self, z: np.ndarray, par: np.ndarray) -> np.ndarray | None:
        """Inverse of the exact iteration matrix at unknowns ``z`` (see :meth:`_unknowns`),
        flat in column-major order, or ``None`` if it is singular or not finite (the step
        then counts as diverged)."""
        fn = self._buffered("iteration_matrix", self._iteration_matrix_function, JACOBIAN_FLAGS)
        fn.args[0][:], fn.args[1][:] = z, par
        self.jacobian_evaluations += 1
        jac = fn()[0].reshape(z.size, z.size, order="F")
        if not np.all(np.isfinite(jac)):
            return None
        try:
            inv = np.linalg.inv(jac)
        except np.linalg.LinAlgError:
            return None
        return inv.ravel(order="F") if np.all(np.isfinite(inv)) else None

    def clear_jacobians(self) -> None:
        """Forget the stored iteration matrices (e.g. at an episode reset, so that a run
        repeats bit for bit: results depend on the matrices only below ``newton_tol``)."""
        self._bank.clear()

    @property
    def jacobian_bank(self) -> dict[int, np.ndarray]:
        """Copy of the stored inverse iteration matrices (nu, nu) by bin (see
        ``periodic_coordinate``)."""
        nu = self.system.n_q + self.system.n_lam + self.system.n_z
        return {k: v.reshape(nu, nu, order="F").copy() for k, v in self._bank.items()}

    def load_jacobian_bank(self, bank: dict[int, np.ndarray]) -> None:
        """Replace the stored matrices (e.g. by those of a trim's last revolution)."""
        nu = self.system.n_q + self.system.n_lam + self.system.n_z
        for k, v in bank.items():
            if np.shape(v) != (nu, nu) or not np.all(np.isfinite(v)):
                raise ValueError(f"bank: matrix of bin {k!r} must be a finite ({nu}, {nu}) array")
        self._bank = {int(k): np.asarray(v, dtype=float).ravel(order="F") for k, v in bank.items()}

    def _bins(self, x: np.ndarray, count: int) -> np.ndarray:
        """Bank bins of the next ``count`` steps from packed state ``x`` (the periodic
        coordinate extrapolated at its current rate to each step's end)."""
        if self.periodic_coordinate is None:
            return np.zeros(count, dtype=int)
        n, j = self.system.n_q, self.periodic_coordinate
        angle = x[j] + x[n + j] * self.step_s * np.arange(1, count + 1)
        turns = np.mod(angle / (2.0 * np.pi), 1.0)
        return np.mod(np.round(turns * self.periodic_bins).astype(int), self.periodic_bins)

    def _advance_modified(self, x0: np.ndarray, t: np.ndarray, p: np.ndarray, c: np.ndarray
                          ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Window of modified-Newton steps with the Jacobian bank (module docstring).

        Each step uses the stored matrix of its bin; a bin without one, or whose matrix
        does not converge the step, gets the exact Jacobian at that step's predictor. A
        step that does not reach ``newton_tol`` even with matrices evaluated at its own
        predictor and iterates is redone by full Newton (a Jacobian every iteration, on the
        virtual machine), and accepted up to ``accept_tol``; above that the window ends there
        (residual ``inf`` after it, so :meth:`advance` raises with the last good state).
        Without a periodic coordinate one matrix serves at most ``jacobian_interval`` steps.
        """
        n_steps = t.size
        p = np.repeat(p, n_steps, axis=1) if p.shape[1] == 1 else p
        run = self._buffered(f"run_{n_steps}", lambda: self._run_function(n_steps))
        a_x, a_t, a_p, a_c, a_j, a_n = run.args
        nx, ny = x0.size, self._step.size1_out(2)
        nu2 = a_j.size // n_steps
        x_all, y_all = np.full((nx, n_steps), np.nan), np.full((ny, n_steps), np.nan)
        r = np.full(n_steps, np.inf)
        cap = n_steps if self.periodic_coordinate is not None else self.jacobian_interval
        i, x, fresh = 0, x0, False
        if self.periodic_coordinate is None:
            self._bank.clear()  # one matrix, evaluated at the window start
        a_c[:] = c
        recent, recent_step, borrowed_at = None, -1, -1
        while i < n_steps:
            bins = self._bins(x, n_steps - i)
            if self.periodic_coordinate is not None and bins[0] not in self._bank and recent is not None \
                    and i - recent_step <= BORROW_STEPS and borrowed_at != i:
                # a matrix evaluated a few steps ago, one or two azimuth bins away, is closer to
                # this step's than the bin's own of a revolution ago that just failed: try it
                # before evaluating one (in violent transients most steps then need none)
                self._bank[int(bins[0])] = recent
                borrowed_at = i
            if bins[0] not in self._bank:
                jinv = self._inverse_iteration_matrix(*self._unknowns(x, t[i], p[:, i], c))
                if jinv is None:
                    break
                self._bank[int(bins[0])] = jinv
                recent, recent_step = jinv, i
                fresh = True
            missing = [k for k, b in enumerate(bins) if b not in self._bank]
            n_run = min(missing[0] if missing else bins.size, cap)
            # inputs of the fixed-length function; only n_run steps are taken
            idx = np.minimum(np.arange(i, i + n_steps), n_steps - 1)
            a_x[:] = x
            a_t[:] = t[idx]
            a_p[:] = p[:, idx].ravel(order="F")
            for k in range(n_run):
                a_j[k * nu2:(k + 1) * nu2] = self._bank[int(bins[k])]
            a_n[0] = n_run
            xc, rc, yc, n_ok = run()
            n_ok = int(n_ok[0])
            for _ in range(self.max_newton_iter if n_ok == 0 and fresh else 0):
                # a hard step (a violent transient): the matrix at the last iterate, so the
                # sequence of matrices converges like Newton's, up to max_newton_iter times
                if rc[0] <= self.accept_tol or not np.isfinite(rc[0]):
                    break
                jinv = self._inverse_iteration_matrix(*self._unknowns(x, t[i], p[:, i], c, xc[:nx].copy()))
                if jinv is None:
                    break
                self._bank[int(bins[0])] = jinv
                recent, recent_step = jinv, i
                a_j[:nu2], a_n[0] = jinv, 1
                xc, rc, yc, n_ok = run()
                n_ok = int(n_ok[0])
                if n_ok:
                    break
            if n_ok == 0 and fresh and not rc[0] <= self.accept_tol:
                # still not converged (or NaN): full Newton from the predictor, a Jacobian every
                # iteration, on the virtual machine (rare: compiling it would take minutes)
                x1, r1, y1 = self._step(x, t[i], p[:, i], c)
                r1 = float(r1)
                if r1 <= self.accept_tol:
                    xc, rc, yc = xc.copy(), rc.copy(), yc.copy()
                    xc[:nx], rc[0], yc[:ny] = np.array(x1).ravel(), r1, np.array(y1).ravel()
                    n_ok = int(r1 <= self.newton_tol)
            take = n_ok
            if n_ok == 0 and fresh and rc[0] <= self.accept_tol:
                take = 1  # converged as far as a fresh matrix gets it: accept
            if take:
                xc, yc = xc.reshape(nx, n_steps, order="F"), yc.reshape(ny, n_steps, order="F")
                x_all[:, i:i + take], r[i:i + take], y_all[:, i:i + take] = xc[:, :take], rc[:take], yc[:, :take]
                x, i = x_all[:, i + take - 1], i + take
                fresh = False
            elif fresh:
                r[i] = rc[0] if np.isfinite(rc[0]) else np.inf
                break
            if take == n_ok < n_run:
                self._bank.pop(int(bins[take]), None)  # it did not converge step i: stale
            elif self.periodic_coordinate is None:
                self._bank.clear()  # the single matrix has served its jacobian_interval steps
        return x_all, r, y_all


class Simulator:
    """An integrator (:class:`GeneralizedAlpha` or
    :class:`~rotorgym.multibody.energy_decaying.EnergyDecaying`) plus the current state.

    :meth:`advance` replaces :attr:`state` only when the whole window converged; after a
    :class:`NewtonDivergence` the state is still the last good window end.
    """

    def __init__(self, integrator: GeneralizedAlpha, state: DAEState) -> None:
        if not hasattr(integrator, "advance") or not hasattr(integrator, "substeps"):
            raise TypeError("integrator must be a GeneralizedAlpha or an EnergyDecaying")
        if not isinstance(state, DAEState):
            raise TypeError("state must be a DAEState")
        self.integrator = integrator
        self.state = state

    def advance(self, duration_s: float, params: Any = None) -> WindowResult:
        result = self.integrator.advance(self.state, duration_s, params)
        self.state = result.state
        return result
