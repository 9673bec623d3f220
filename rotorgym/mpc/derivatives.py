"""Block-wise exact derivatives of a :class:`~rotorgym.mpc.transcription.Transcription`.

Each constraint block is one small SX function of the scaled local variables of one interval
or one node, repeated over the grid. Its Jacobian and the Hessian of ``lam^T g`` are formed
symbolically once, evaluated for all repetitions with ``map``, and scattered into the global
sparse matrices by a constant 0/1 assembly matrix (which also sums the contributions of
nodes shared by neighbouring intervals and of the final time shared by all).

Why not CasADi's own derivatives: differentiating the MX graph of a mapped function colours
the whole Hessian (tens of full reverse passes per evaluation), and inlining everything into SX
(``expand``) takes long to build; this costs what the blocks cost (docs/validation.md has the
timings).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import casadi as ca
import numpy as np

if TYPE_CHECKING:
    from rotorgym.mpc.transcription import Transcription


def assemble(tr: Transcription, kind: str, lam_g: ca.MX | None = None) -> Any:
    """Assemble block derivatives into global sparse MX matrices.

    Parameters
    ----------
    tr : the transcription (its ``blocks``: ``(SX function (v, P) -> rows, index array
        (reps, nv) of v in z)``, and ``z``, ``P``, sizes).
    kind : ``"jac"`` or ``"hess"``.
    lam_g : MX (n_g,) constraint multipliers (``"hess"`` only).

    Returns
    -------
    ``"jac"``: ``(g (n_g,), d g / d z (n_g, n_z) sparse)``, both from compiled blocks when
    ``tr.compiled``; ``"hess"``: upper triangle of ``d2 (lam_g^T g) / d z2`` (n_z, n_z).
    """
    rows, cols, values, g_parts = [], [], [], []
    row0 = 0
    for fun, idx in tr.blocks:
        reps, nv = idx.shape
        m = fun.size1_out(0)
        v, P = ca.SX.sym("v", nv), ca.SX.sym("P", tr.n_P)
        out = fun(v, P)
        if kind == "jac":
            mat = ca.jacobian(out, v)
            lam = None
        else:
            lam = ca.SX.sym("lam", m)
            mat = ca.triu(ca.hessian(ca.dot(lam, out), v)[0])
        sp = mat.sparsity()
        r_loc, c_loc = np.array(sp.get_triplet())
        nz_fun = ca.Function(f"{fun.name()}_{kind}", [v, P] + ([lam] if lam is not None else []),
                             [ca.vertcat(*mat.nonzeros()) if sp.nnz() else ca.SX(0, 1)])
        local = ca.reshape(tr.z[idx.ravel().tolist()], nv, reps)
        args = [local, tr.P]
        if lam is not None:
            assert lam_g is not None  # the Hessian needs the multipliers
            args.append(ca.reshape(lam_g[row0: row0 + reps * m], m, reps))
        if kind == "jac":
            # g from the same compiled evaluation pass as its Jacobian
            g_fun = tr.compile_block(ca.Function(f"{fun.name()}_val", [v, P], [out]))
            g_parts.append(ca.vec(tr.map_block(g_fun, reps)(*args)))
        if sp.nnz():
            values.append(ca.vec(tr.map_block(tr.compile_block(nz_fun), reps)(*args)))
            for k in range(reps):
                if kind == "jac":
                    rows.append(row0 + k * m + r_loc)
                    cols.append(idx[k, c_loc])
                else:  # global upper triangle: a local (i <= j) may map to (I > J)
                    gi, gj = idx[k, r_loc], idx[k, c_loc]
                    rows.append(np.minimum(gi, gj))
                    cols.append(np.maximum(gi, gj))
        row0 += reps * m
    r, c = np.concatenate(rows).astype(int), np.concatenate(cols).astype(int)
    nz = ca.vertcat(*values)
    shape = (tr.n_g, tr.n_z) if kind == "jac" else (tr.n_z, tr.n_z)
    # Sum duplicates (nodes shared by neighbouring intervals, the final time shared by all)
    # with a constant 0/1 assembly matrix onto the CCS order of the global pattern.
    key = c * shape[0] + r
    uniq, inverse = np.unique(key, return_inverse=True)
    sp = ca.Sparsity.triplet(shape[0], shape[1], (uniq % shape[0]).tolist(),
                             (uniq // shape[0]).tolist())
    assembly = ca.DM(ca.Sparsity.triplet(len(uniq), len(key), inverse.tolist(),
                                         list(range(len(key)))), 1.0)
    mat = ca.MX(sp, ca.mtimes(assembly, nz))
    return (ca.vertcat(*g_parts), mat) if kind == "jac" else mat
