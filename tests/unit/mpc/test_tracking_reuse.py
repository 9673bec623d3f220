"""The transcription as the tracker will use it: fixed 2 s horizon, N = 20, reference as an
NLP parameter, Gauss-Newton SQP with qrqp, warm start; and the compiled-block cache."""

import casadi as ca
import numpy as np
import pytest

from rotorgym.codegen import compile_function as compile_cached
from rotorgym.mpc import NLPSolver, Scaling, Transcription
from rotorgym.reduced.conventions import CONTROL_NAMES, STATE_NAMES

N, HORIZON_S = 20, 2.0


@pytest.fixture(scope="module")
def tracking(model, obstacle_plan):
    ref = obstacle_plan
    sc = Scaling.around(ref.y[0], ref.u[0], HORIZON_S)
    tr = Transcription(model, N, scheme="rk4", substeps=1, free_time=False, duration_s=HORIZON_S,
                       path=("yaw_moment_Nm", "load_factor"), scaling=sc,
                       extra_parameters={"y_ref": (N + 1) * 7})
    y_ref = ca.reshape(tr.param("y_ref"), 7, N + 1).T
    w_state = ca.DM([0.0, 1 / 2.0, 1.0, 1.0, 1 / 0.05, 1 / 0.1, 1 / 0.5]).T
    w_rate = ca.DM([1 / 0.05, 1 / 0.1, 0.0, 1 / 0.05, 1 / 5e5]).T
    h = np.sqrt(HORIZON_S / N)
    r = ca.vertcat(ca.vec(((tr.states[1:, :7] - y_ref[1:, :]) * ca.repmat(w_state, N, 1)).T) * h,
                   0.3 * h * ca.vec((tr.rates * ca.repmat(w_rate, N, 1)).T))
    solver = NLPSolver(tr, 0.5 * ca.dot(r, r), "sqp-gn", residual=r)
    return tr, solver, ref


def _bounds(tr, y0, u0):
    init = {n: (v, v) for n, v in zip(STATE_NAMES + CONTROL_NAMES, np.r_[y0, u0])}
    rates = {"theta1c_rad": (0.0, 0.0), "theta0_rad": (-0.17, 0.17), "theta1s_rad": (-0.17, 0.17)}
    lbx, ubx = tr.variable_bounds({"power_available_W": (0.0, 2.09e6)}, rates, init)
    lbg, ubg = tr.constraint_bounds({"yaw_moment_Nm": (-1000.0, 1000.0), "load_factor": (0.0, 2.5)},
                                    first_path_node=1)
    return lbx, ubx, lbg, ubg


def test_gauss_newton_sqp_tracks_from_a_perturbed_state(model, tracking):
    tr, solver, ref = tracking
    t = np.linspace(0.0, HORIZON_S, N + 1) + 3.0
    y_ref = ref.y_at(t)
    y0 = y_ref[0].copy()
    y0[3] += 1.0  # 1 m/s vertical-speed error at the start of the window
    lbx, ubx, lbg, ubg = _bounds(tr, y0, ref.u_at(3.0))
    P = tr.parameter_vector(model.p0, y_ref=y_ref.ravel())
    z0 = np.clip(tr.pack(y_ref, ref.u_at(t)), lbx, ubx)
    res = solver.solve(z0, P, lbx, ubx, lbg, ubg)
    assert res.success, res.status
    assert res.max_violation < 1e-6
    # The optimal window ends closer to the reference than it starts (the error is corrected).
    assert abs(res.y[-1, 3] - y_ref[-1, 3]) < 0.5 * abs(y0[3] - y_ref[0, 3])
    # Warm start from the converged solution: one or two iterations.
    again = solver.solve(res.z, P, lbx, ubx, lbg, ubg, lam_g0=res.lam_g, lam_x0=res.lam_x)
    assert again.success and again.iterations <= 2


def test_compile_cached_matches_and_reuses(tmp_path):
    x = ca.SX.sym("x", 3)
    fun = ca.Function("poly", [x], [ca.vertcat(x[0] * x[1], ca.sin(x[2]) + x[0] ** 3)])
    compiled = compile_cached(fun, directory=tmp_path)
    value = np.array([0.3, -1.2, 0.7])
    np.testing.assert_allclose(np.asarray(compiled(value)), np.asarray(fun(value)), rtol=1e-14)
    files = list(tmp_path.glob("poly_*.so"))
    assert len(files) == 1
    mtime = files[0].stat().st_mtime_ns
    compile_cached(fun, directory=tmp_path)
    assert files[0].stat().st_mtime_ns == mtime  # the cached object was reused


class _ToyModel:
    """A small nonlinear stand-in with the ReducedModel interface the transcription uses,
    so the compiled path compiles in about a second."""

    n_p = 2

    def ydot_expression(self, y, u, p):
        return ca.vertcat(y[2], y[3], -p[0] * y[2] + u[3], ca.sin(y[4]) * u[0] - p[1] * y[3],
                          y[5], -y[4] - 0.5 * y[5] + u[1] * y[6], 1e-6 * (u[4] - 1e6) - 0.1 * (y[6] - 27.0))


def test_compiled_blocks_match_the_virtual_machine(tmp_path, monkeypatch):
    monkeypatch.setenv("ROTORGYM_CACHE_DIR", str(tmp_path))
    sc = Scaling.around(np.r_[0.0, 30.0, 10.0, 0.0, 0.1, 0.0, 27.0], np.r_[0.1, 0.1, 0.0, 0.0, 1e6], 2.0)
    args = {"scheme": "radau", "free_time": True, "scaling": sc, "final": ("az_m_s2",)}
    plain = Transcription(_ToyModel(), 4, **args)
    compiled = Transcription(_ToyModel(), 4, compiled=True, **args)
    rng = np.random.default_rng(3)
    z, P = rng.normal(0, 0.3, plain.n_z), plain.parameter_vector(np.r_[0.2, 0.4])
    lam = rng.normal(0, 1, plain.n_g)
    for a, b in zip(plain.jacobian_function()(z, P), compiled.jacobian_function()(z, P)):
        np.testing.assert_allclose(ca.densify(a).full(), ca.densify(b).full(), rtol=1e-13, atol=1e-13)
    zero = ca.DM(plain.n_z, plain.n_z)
    ha = plain.hessian_function(zero)(z, P, 1.0, lam)
    hb = compiled.hessian_function(zero)(z, P, 1.0, lam)
    np.testing.assert_allclose(ca.densify(ha).full(), ca.densify(hb).full(), rtol=1e-13, atol=1e-13)
    assert len(list(tmp_path.rglob("*.so"))) >= 3  # values, Jacobian and Hessian blocks

    # Another scaling (another trim, another maneuver) is a parameter of the same blocks: it
    # compiles nothing new, and the compiled blocks follow it as the VM does.
    libraries = sorted(p.name for p in tmp_path.rglob("*.so"))
    sc2 = Scaling.around(np.r_[50.0, 80.0, 25.0, -1.0, 0.0, 0.05, 26.0], np.r_[0.2, 0.0, 0.05, 0.1, 1.5e6], 5.0)
    args2 = {**args, "scaling": sc2}
    plain2 = Transcription(_ToyModel(), 4, **args2)
    compiled2 = Transcription(_ToyModel(), 4, compiled=True, **args2)
    P2 = plain2.parameter_vector(np.r_[0.2, 0.4])
    assert not np.array_equal(P2, P)  # the scaling entries differ
    ga, ja = plain2.jacobian_function()(z, P2)
    gb, jb = compiled2.jacobian_function()(z, P2)
    np.testing.assert_allclose(ca.densify(gb).full(), ca.densify(ga).full(), rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(ca.densify(jb).full(), ca.densify(ja).full(), rtol=1e-13, atol=1e-13)
    assert np.abs(ca.densify(ga).full() - np.asarray(plain.jacobian_function()(z, P)[0])).max() > 1e-3
    assert sorted(p.name for p in tmp_path.rglob("*.so")) == libraries
