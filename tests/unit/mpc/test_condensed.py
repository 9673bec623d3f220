"""The condensed real-time iteration (states eliminated, dense QP over the rates, DAQP)
against the sparse Gauss-Newton SQP iteration of ``sqpmethod`` it replaces."""

import casadi as ca
import numpy as np
import pytest

from rotorgym.mpc import Scaling, Transcription
from rotorgym.mpc.condensed import FAILED, RELAXED, SOLVED, CondensedRTI
from rotorgym.mpc.horizon import reference_on_horizon
from rotorgym.mpc.nlp import NLPSolver
from rotorgym.mpc.tracker import Tracker, TrackerConfig
from rotorgym.reduced.conventions import CONTROL_NAMES, STATE_NAMES


@pytest.fixture(scope="module")
def pair(model, obstacle_plan):
    """The same tracking problem on both solver paths (N = 10 over 1 s keeps the VM fast)."""
    def make(condensed):
        cfg = TrackerConfig(horizon_s=1.0, n_intervals=10, real_time_iteration=True, condensed=condensed)
        return Tracker(model, obstacle_plan.y[0], obstacle_plan.u[0], cfg)
    return make(True), make(False)


def _problem(plan, trk, t0, dy):
    y_ref = reference_on_horizon(plan, t0 + trk.times_s)
    return y_ref[0] + np.asarray(dy), plan.u_at(np.array([t0]))[0], y_ref


def test_default_paths():
    assert TrackerConfig().condensed and TrackerConfig().condensed_qp_solver == "daqp"


def test_real_time_iteration_uses_the_condensed_solver(pair):
    fast, slow = pair
    assert isinstance(fast.solver, CondensedRTI) and isinstance(slow.solver, NLPSolver)


@pytest.mark.parametrize("t0, dy", [
    (3.0, [0.0, 0.0, 0.0, 2.0, 0.05, 0.0, 0.0]),        # climb-rate and pitch error: rate limits active
    (1.0, [1.0, -0.5, 0.5, -1.0, -0.05, 0.1, 0.5]),
])
def test_condensed_step_equals_sqpmethod_step(model, obstacle_plan, pair, t0, dy):
    """One Gauss-Newton iteration from the same warm start: the condensed QP (DAQP) and the
    sparse QP (OSQP in sqpmethod, full step) give the same new iterate to the QP tolerance."""
    fast, slow = pair
    fast.reset()
    slow.reset()
    y0, u0, y_ref = _problem(obstacle_plan, fast, t0, dy)
    a = fast.solve(y0, u0, y_ref, model.p0)
    b = slow.solve(y0, u0, y_ref, model.p0)
    assert a.success and not a.fallback and not b.fallback
    za, zb = fast.tr.pack(a.y, a.u), slow.tr.pack(b.y, b.u)
    np.testing.assert_allclose(za, zb, atol=1e-3)  # scaled variables, O(1)
    assert a.cost == pytest.approx(b.cost, rel=1e-5)
    rates = np.abs(np.diff(a.u, axis=0)) / fast.config.dt_s / np.asarray(fast.config.rate_limits)
    if t0 == 3.0:
        assert rates.max() == pytest.approx(1.0, abs=1e-6)  # the comparison includes active bounds


def test_infeasible_qp_is_solved_relaxed_not_dropped(model, obstacle_plan, pair, monkeypatch):
    """A load-factor range the linearization cannot reach makes the QP infeasible: the step
    comes from the QP with only rate bounds and control limits, flagged, not a fallback."""
    fast, _ = pair
    fast.reset()
    lbg, ubg = fast._lbg.copy(), fast._ubg.copy()
    rows = np.isfinite(lbg) & (lbg != ubg)  # the load-factor rows (nodes 1..N)
    lbg[rows], ubg[rows] = 3.0, 3.1
    monkeypatch.setattr(fast, "_lbg", lbg)
    monkeypatch.setattr(fast, "_ubg", ubg)
    y0, u0, y_ref = _problem(obstacle_plan, fast, 2.0, np.zeros(7))
    sol = fast.solve(y0, u0, y_ref, model.p0)
    assert sol.status == RELAXED and not sol.success and not sol.fallback
    assert np.all(np.isfinite(sol.u))


def test_unsolvable_qp_is_reported_failed(model, obstacle_plan, pair):
    """Control limits no rate can reach from node 0 make even the relaxed QP infeasible."""
    fast, _ = pair
    solver = fast.solver
    y0, u0, y_ref = _problem(obstacle_plan, fast, 2.0, np.zeros(7))
    init = {name: (float(v), float(v)) for name, v in zip(STATE_NAMES + CONTROL_NAMES, np.r_[y0, u0])}
    lbx, ubx = fast.tr.variable_bounds(fast._state_bounds, fast._rate_bounds, initial=init)
    sc = fast.tr.scaling
    # collective 0.5 rad above its node-0 value at nodes 1..N: unreachable at 20 deg/s
    far = (u0[0] + 0.5 - sc.state_center[7]) / sc.state_scale[7]
    lbx[12 + 7: 12 * (fast.config.n_intervals + 1): 12] = far
    ubx[12 + 7: 12 * (fast.config.n_intervals + 1): 12] = far + 1.0
    z0 = fast.tr.pack(y_ref, np.tile(u0, (fast.config.n_intervals + 1, 1)))
    z0[:12] = lbx[:12]
    P = fast.tr.parameter_vector(model.p0, reference=y_ref.ravel())
    res = solver.solve(z0, P, lbx, ubx, fast._lbg, fast._ubg)
    assert res.status == FAILED and not res.success


def test_tracker_falls_back_when_the_qp_fails(model, obstacle_plan, pair, monkeypatch):
    fast, _ = pair
    fast.reset()
    y0, u0, y_ref = _problem(obstacle_plan, fast, 2.0, np.zeros(7))
    first = fast.solve(y0, u0, y_ref, model.p0)
    real_qp = fast.solver._qp

    def failing(*args):
        ok, *rest = real_qp(*args)
        return (False, *rest)

    monkeypatch.setattr(fast.solver, "_qp", failing)
    second = fast.solve(first.y[2], first.u[2], reference_on_horizon(obstacle_plan, 2.2 + fast.times_s),
                        model.p0)
    assert second.fallback and not second.success and second.status == FAILED
    assert np.allclose(second.u[1:], first.u[np.minimum(np.arange(1, 11) + 2, 10)])


def test_condensed_rti_validates_its_problem(model, obstacle_plan):
    sc = Scaling.around(obstacle_plan.y[0], obstacle_plan.u[0], 1.0)
    radau = Transcription(model, 4, scheme="radau", free_time=False, duration_s=1.0, scaling=sc)
    with pytest.raises(ValueError, match="RK4"):
        CondensedRTI(radau, radau.states[1:, 0])
    rk4 = Transcription(model, 4, scheme="rk4", substeps=1, free_time=False, duration_s=1.0, scaling=sc)
    coupled = rk4.states[1:, 0] - rk4.states[:-1, 0]  # couples neighbouring nodes
    with pytest.raises(ValueError, match="stage-wise"):
        CondensedRTI(rk4, coupled)
    solver = CondensedRTI(rk4, ca.vertcat(rk4.states[1:, 0], ca.vec(rk4.rates)))
    z0 = rk4.pack(np.tile(obstacle_plan.y[0], (5, 1)), np.tile(obstacle_plan.u[0], (5, 1)))
    lbx, ubx = np.full(rk4.n_z, -np.inf), np.full(rk4.n_z, np.inf)
    P = rk4.parameter_vector(model.p0)
    with pytest.raises(ValueError, match="node 0"):
        solver.solve(z0, P, lbx, ubx, np.zeros(rk4.n_g), np.zeros(rk4.n_g))


def test_condensed_step_solves_the_linearized_defects(model, obstacle_plan):
    """The step eliminates the linearized defects exactly: along it, g(z0 + t dz) = (1 - t) g(z0)
    to second order in t (checks the condensing recursion against the model's Jacobian)."""
    sc = Scaling.around(obstacle_plan.y[0], obstacle_plan.u[0], 1.0)
    rk4 = Transcription(model, 4, scheme="rk4", substeps=1, free_time=False, duration_s=1.0, scaling=sc)
    solver = CondensedRTI(rk4, ca.vertcat(rk4.states[1:, 0], ca.vec(rk4.rates)))
    z0 = rk4.pack(np.tile(obstacle_plan.y[0], (5, 1)), np.tile(obstacle_plan.u[0], (5, 1)))
    lbx, ubx = np.full(rk4.n_z, -np.inf), np.full(rk4.n_z, np.inf)
    lbx[:12] = ubx[:12] = z0[:12]
    lbx[12 * 5:], ubx[12 * 5:] = -1.0, 1.0  # rates within one rate scale
    P = rk4.parameter_vector(model.p0)
    res = solver.solve(z0, P, lbx, ubx, np.zeros(rk4.n_g), np.zeros(rk4.n_g))
    assert res.status == SOLVED and res.success
    g = rk4.residual_function()
    g0 = np.asarray(g(z0, P)).ravel()
    t = 1e-4
    gt = np.asarray(g(z0 + t * (res.z - z0), P)).ravel()
    np.testing.assert_allclose(gt, (1 - t) * g0, atol=1e-7)
    assert np.abs(g0).max() > 1e-2  # the guess was not already feasible

    # Without the violation evaluation (the tracker's deadline path): the same step, the
    # violation left NaN; with it, the violation of the linear step's end point, whose
    # defects are second order in the step (so small, but not zero for a nonlinear model).
    quick = solver.solve(z0, P, lbx, ubx, np.zeros(rk4.n_g), np.zeros(rk4.n_g), evaluate_violation=False)
    assert quick.z.tobytes() == res.z.tobytes() and np.isnan(quick.max_violation)
    assert 0.0 < res.max_violation < np.abs(g0).max()


def test_threads_give_the_same_bits(model, obstacle_plan, pair):
    """The interval blocks are independent: evaluating them on two threads changes no bit of the step."""
    fast, _ = pair
    cfg = TrackerConfig(horizon_s=1.0, n_intervals=10, real_time_iteration=True, threads=2)
    threaded = Tracker(model, obstacle_plan.y[0], obstacle_plan.u[0], cfg)
    assert threaded.tr.threads == 2
    for trk in (fast, threaded):
        trk.reset()
    y0, u0, y_ref = _problem(obstacle_plan, fast, 1.0, [1.0, -0.5, 0.5, -1.0, -0.05, 0.1, 0.5])
    a, b = fast.solve(y0, u0, y_ref, model.p0), threaded.solve(y0, u0, y_ref, model.p0)
    assert a.y.tobytes() == b.y.tobytes() and a.u.tobytes() == b.u.tobytes()
    for bad in (0, 1.5, True):
        with pytest.raises(ValueError, match="threads"):
            TrackerConfig(threads=bad)
