"""The constraint blocks of a :class:`~rotorgym.mpc.transcription.Transcription`.

Each block is one small SX function ``(v, P) -> rows`` of the *scaled* local variables ``v``
of one interval or one node and the parameter vector ``P``, repeated over the grid by the
transcription (which also assembles their derivatives, :mod:`rotorgym.mpc.derivatives`):

- :func:`interval_block`: the defect of one interval, RK4 on the augmented state ``[y, u]``
  (``u`` follows its constant rate ``w`` within the interval) or Radau IIA collocation (``y``
  a polynomial through the node and the collocation states, ``u`` linear);
- :func:`node_block`: the path or boundary quantities at one node
  (:func:`rotorgym.mpc.quantities.quantity_expressions`), divided by their scales.

Every block reads the variable scaling from ``P`` (:meth:`Transcription.block_scaling`), never
as constants, so one compiled library serves every scaling of the same grid.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import casadi as ca

from rotorgym.mpc.quantities import QUANTITY_SCALES, quantity_expressions
from rotorgym.mpc.scaling import lagrange_derivative
from rotorgym.reduced.integrate import rk4_step

if TYPE_CHECKING:
    from rotorgym.mpc.transcription import Transcription


def interval_block(tr: Transcription) -> ca.Function:
    """``(v, P) -> scaled defect`` of one interval of ``tr``.

    ``v = [s_k (n_s), s_k+1 (n_s), w_k (n_u), collocation states (n_colloc), T (free time)]``,
    scaled. Returns ``"rk4_defect"`` (n_s rows) or ``"radau_defect"`` (n_u + degree n_y rows).
    """
    n_s, n_y, n_u = tr.n_s, tr.n_y, tr.n_u
    nv = 2 * n_s + n_u + tr.n_colloc + (1 if tr.free_time else 0)
    v = ca.SX.sym("v", nv)
    P = ca.SX.sym("P", tr.n_P)
    p = P[: tr.model.n_p]
    c, scale, rate_scale, time_scale = tr.block_scaling(P)
    s0 = v[:n_s] * scale + c
    s1 = v[n_s: 2 * n_s] * scale + c
    w = v[2 * n_s: 2 * n_s + n_u] * rate_scale
    dt = (v[-1] * time_scale if tr.free_time else tr._fixed_duration()) / tr.n

    def rhs(y: ca.SX, u: ca.SX) -> ca.SX:
        return tr.model.ydot_expression(y, u, p)

    if tr.scheme == "rk4":
        # the augmented state [y, u]: u follows its constant rate w within the interval
        def augmented(x: ca.SX, stage: int) -> tuple[ca.SX, None]:
            return ca.vertcat(rhs(x[:n_y], x[n_y:]), w), None

        h, x = dt / tr.substeps, s0
        for _ in range(tr.substeps):
            x, _ = rk4_step(augmented, x, h)
        return ca.Function("rk4_defect", [v, P], [(s1 - x) / scale])
    # Radau IIA collocation: y is a degree-d polynomial through y_k and the d collocation
    # states, the last of which is y_{k+1}; u is linear (du/dt = w exactly).
    d = tr.degree
    tau = [0.0, *ca.collocation_points(d, "radau")]
    off = 2 * n_s + n_u
    yc = [v[off + n_y * j: off + n_y * (j + 1)] * scale[:n_y] + c[:n_y] for j in range(d - 1)]
    ys = [s0[:n_y], *yc, s1[:n_y]]
    rows = [(s1[n_y:] - s0[n_y:] - dt * w) / scale[n_y:]]
    for j in range(1, d + 1):
        dpoly = sum(lagrange_derivative(tau, r, tau[j]) * ys[r] for r in range(d + 1))
        f = rhs(ys[j], s0[n_y:] + w * (tau[j] * dt))
        rows.append((dpoly - dt * f) / scale[:n_y])
    return ca.Function("radau_defect", [v, P], [ca.vertcat(*rows)])


def node_block(tr: Transcription, names: Sequence[str]) -> ca.Function:
    """``(v, P) -> quantities / scales`` (len(names),) at one node of ``tr``; ``v`` (n_s,) the
    node's scaled ``[y, u]``."""
    v = ca.SX.sym("v", tr.n_s)
    P = ca.SX.sym("P", tr.n_P)
    center, scale, _, _ = tr.block_scaling(P)
    s = v * scale + center
    p = P[: tr.model.n_p]
    obstacle = P[tr.model.n_p: tr.model.n_p + tr.n_geometry]
    values = quantity_expressions(tr.model, s[:tr.n_y], s[tr.n_y:], p, obstacle, names)
    scales = ca.DM([QUANTITY_SCALES[q] for q in names])
    return ca.Function("node_quantities", [v, P], [ca.vertcat(*values) / scales])
