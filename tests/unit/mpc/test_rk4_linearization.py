"""The stage-by-stage RK4 Jacobian of the condensed iteration against CasADi's Jacobian of the
whole interval block: the same derivative (chain rule), so they agree to rounding."""

import casadi as ca
import numpy as np
import pytest

from rotorgym.mpc import Scaling, Transcription
from rotorgym.mpc.rk4_linearization import staged_rk4_linearization


def _transcription(model, substeps):
    n_y = model.n_y
    y0 = np.zeros(n_y)
    y0[1], y0[2], y0[6] = 100.0, 30.0, 27.0  # z (m), vx (m/s), rotor speed (rad/s): both layouts
    u0 = np.array([0.2, 0.1, 0.0, 0.02, 1.0e6])
    sc = Scaling.around(y0, u0, 2.0, x_scale_m=20.0, z_scale_m=5.0)
    return Transcription(model, 5, scheme="rk4", substeps=substeps, free_time=False, duration_s=2.0,
                         path=("load_factor",), scaling=sc)


def _points(tr, model, count=3):
    rng = np.random.default_rng(7)
    for _ in range(count):
        v = 0.2 * rng.standard_normal(tr.blocks[0][1].shape[1])
        # network weights away from zero, so the defect's derivatives are in the comparison
        yield v, tr.parameter_vector(model.p0 + 0.05 * rng.standard_normal(model.n_p))


@pytest.mark.parametrize("substeps", [1, 2])
@pytest.mark.parametrize("which", ["2-D", "6-DOF"])
def test_staged_jacobian_equals_casadi_jacobian(model, model6_closed_loop, which, substeps):
    m = model if which == "2-D" else model6_closed_loop
    tr = _transcription(m, substeps)
    fun, idx = tr.blocks[0]
    n_s, nv = tr.n_s, idx.shape[1]
    v, P = ca.SX.sym("v", nv), ca.SX.sym("P", tr.n_P)
    out = fun(v, P)
    keep = list(range(n_s)) + list(range(2 * n_s, nv))
    reference = ca.Function("whole", [v, P], [out, ca.densify(ca.jacobian(out, v)[:, keep])])
    staged = staged_rk4_linearization(tr)
    assert staged.size_out(1) == (n_s, n_s + tr.n_u)
    for vv, PP in _points(tr, m):
        d_ref, j_ref = (np.asarray(a) for a in reference(vv, PP))
        d, j = (np.asarray(a) for a in staged(vv, PP))
        np.testing.assert_allclose(d, d_ref, rtol=0, atol=1e-12)
        np.testing.assert_allclose(j, j_ref, rtol=1e-10, atol=1e-12 * np.abs(j_ref).max())
        assert np.abs(j_ref[:, :n_s] + np.eye(n_s)).max() > 1e-3  # not just the identity part


def test_staged_linearization_refuses_what_it_cannot_differentiate(model, monkeypatch):
    sc = Scaling.around(np.r_[0.0, 100.0, 30.0, 0.0, 0.0, 0.0, 27.0], np.array([0.2, 0.1, 0.0, 0.02, 1e6]), 2.0)
    radau = Transcription(model, 4, scheme="radau", free_time=False, duration_s=2.0, scaling=sc)
    with pytest.raises(ValueError, match="RK4, fixed-duration"):
        staged_rk4_linearization(radau)
    # a model whose equations changed after the transcription was built: the check catches it
    tr = _transcription(model, 1)
    original = type(model).ydot_expression

    def shifted(self, y, u, p, **conditions):
        return original(self, y, u, p, **conditions) + 1e-3
    monkeypatch.setattr(type(model), "ydot_expression", shifted)
    with pytest.raises(RuntimeError, match="differs from the transcription's interval block"):
        staged_rk4_linearization(tr)
