"""The RK4 interval defect and its Jacobian, differentiated stage by stage.

The condensed real-time iteration (:mod:`rotorgym.mpc.condensed`) needs, on every interval of
the tracking window and in every window, the scaled defect ``(s_{k+1} - Phi(s_k, w_k)) / S``
of the RK4 transcription and its Jacobian with respect to ``[s_k, w_k]`` (``n_s x (n_s + n_u)``:
18 x 23 on the 6-DOF model). Differentiating the whole RK4 composite as one SX expression
(``casadi.jacobian``) sweeps every one of the 18 outputs back through all four stages. The
chain rule through the stages needs only the model's own Jacobian at each stage point,
``J_i = df/d[y, u]`` (``n_y x n_s``), and small dense products::

    X_1 = s,            dX_1 = [I 0]
    K_i = [f(X_i); w],  dK_i = [J_i dX_i; 0 I]
    X_i+1 = s + c_i h K_i,   dX_i+1 = [I 0] + c_i h dK_i        (c = 1/2, 1/2, 1)
    Phi = s + h/6 (K_1 + 2 K_2 + 2 K_3 + K_4),  dPhi likewise

repeated over the substeps. It is the same derivative, computed in another order (they agree
to rounding: ``tests/unit/mpc/test_rk4_linearization.py``), in fewer operations: the count for
the 6-DOF model is in docs/validation.md, "MPC solve time on the 6-DOF model".

The augmented state, the scaling and the parameter layout are the transcription's
(:func:`rotorgym.mpc.blocks.interval_block`): ``u`` is a state
that follows its constant rate ``w`` within the interval, and ``p = P[:n_p]``.
:func:`staged_rk4_linearization` checks its defect against the transcription's own interval
block at a point, so the two definitions cannot drift apart unnoticed.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from rotorgym.reduced.integrate import rk4_step

if TYPE_CHECKING:
    from rotorgym.mpc.transcription import Transcription

def staged_rk4_linearization(tr: Transcription, check_tolerance: float = 1e-9) -> ca.Function:
    """``(v, P) -> (defect (n_s,), Jacobian (n_s, n_s + n_u))`` of ``tr``'s RK4 interval block.

    Parameters
    ----------
    tr : an RK4, fixed-duration transcription (``scheme="rk4"``, ``free_time=False``).
    check_tolerance : largest difference allowed between this defect and the transcription's
        interval block at a test point (scaled units); a larger one raises ``RuntimeError``.

    Returns
    -------
    SX function of the interval variables ``v = [s_k, s_k+1, w_k]`` (scaled, 2 n_s + n_u) and
    the parameter vector ``P``: the scaled defect and its dense Jacobian with respect to the
    ``s_k`` and ``w_k`` columns of ``v`` (the ``s_k+1`` block is the identity and left out).
    """
    if tr.scheme != "rk4" or tr.free_time:
        raise ValueError("tr: the staged RK4 linearization needs an RK4, fixed-duration transcription")
    n_s, n_y, n_u = tr.n_s, tr.n_y, tr.n_u
    v, P = ca.SX.sym("v", 2 * n_s + n_u), ca.SX.sym("P", tr.n_P)
    center, scale, rate_scale, _ = tr.block_scaling(P)
    p = P[: tr.model.n_p]
    s0 = v[:n_s] * scale + center
    s1 = v[n_s: 2 * n_s] * scale + center
    w = v[2 * n_s:] * rate_scale
    h = tr._fixed_duration() / tr.n / tr.substeps  # the interval block's own step

    # the model and its Jacobian at one stage point, as one function called at every stage
    x_sym, p_sym = ca.SX.sym("x", n_s), ca.SX.sym("p", tr.model.n_p)
    f_sym = tr.model.ydot_expression(x_sym[:n_y], x_sym[n_y:], p_sym)
    model_lin = ca.Function("model_lin", [x_sym, p_sym], [f_sym, ca.jacobian(f_sym, x_sym)])
    select_s = ca.DM(np.eye(n_s, n_s + n_u))              # d s / d [s, w]
    select_w = ca.DM(np.eye(n_u, n_s + n_u, k=n_s))       # d w / d [s, w]

    def stage(xdx: ca.SX, _stage: int) -> tuple[ca.SX, None]:
        # columns [x, dx]: the state and its derivative move through the stages together
        f, jac = model_lin(xdx[:, 0], p)
        return ca.horzcat(ca.vertcat(f, w), ca.vertcat(ca.mtimes(jac, xdx[:, 1:]), select_w)), None

    xdx = ca.horzcat(s0, select_s)
    for _ in range(tr.substeps):  # the interval block's integrator, on the value and its derivative
        xdx, _ = rk4_step(stage, xdx, h)
    x, dx = xdx[:, 0], xdx[:, 1:]
    defect = (s1 - x) / scale
    # scaled variables in, scaled defect out
    jac = -ca.mtimes(ca.diag(1.0 / scale), ca.mtimes(dx, ca.diag(ca.vertcat(scale, rate_scale))))
    lin = ca.Function("rk4_defect_staged_lin", [v, P], [defect, ca.densify(jac)])
    _check_against_block(tr, lin, check_tolerance)
    return lin


def _check_against_block(tr: Transcription, lin: ca.Function, tolerance: float) -> None:
    """The staged defect equals the transcription's interval block at a fixed test point."""
    block = tr.blocks[0][0]
    rng = np.random.default_rng(0)
    v = 0.1 * rng.standard_normal(block.size1_in(0))
    n_p = tr.model.n_p
    p = np.asarray(getattr(tr.model, "p0", np.zeros(n_p)), float) + 0.01 * rng.standard_normal(n_p)
    P = tr.parameter_vector(p, **{name: np.zeros(size) for name, size in tr.extra_sizes.items()})
    gap = float(np.max(np.abs(np.asarray(lin(v, P)[0]) - np.asarray(block(v, P)))))
    if not gap <= tolerance:
        raise RuntimeError(f"the staged RK4 defect differs from the transcription's interval block by {gap:.3e}")
