"""Condensed real-time iteration: one Gauss-Newton SQP step with the states eliminated.

The tracking NLP (:class:`~rotorgym.mpc.transcription.Transcription`, RK4 multiple shooting)
has ``n_s (N+1)`` augmented states (``n_s = n_y + 5``: 12 on the 2-D model, 18 on the 6-DOF
one) and ``5 N`` rates; node 0 is fixed by the measurement. The
linearized defects give ``ds_{k+1} = A_k ds_k + B_k dw_k - d_k``, so every state step is an
affine function of the rate steps, ``ds_k = e_k + G_k dw`` (condensing), and the QP of one
SQP iteration has only the ``5 N`` rate steps (100 at N = 20)::

    min 0.5 dw^T H dw + h^T dw   s.t.  rate bounds on dw,  state bounds on e_k + G_k dw,
                                       node quantities c_k + C_k (e_k + G_k dw) in range

with the Gauss-Newton Hessian ``H = T^T J_r^T J_r T`` (``T = dz / d dw``). The dense QP goes
to the dual active-set solver DAQP, which solves this small dense QP in a fraction of the
time a sparse QP solver needs for the uncondensed problem (docs/validation.md). The step is
taken in full, as in Diehl's real-time iteration: the next window re-linearizes anyway, and a
line search would cost another model evaluation.

If the QP is infeasible (a measured state outside the envelope that the rate limits cannot
bring back in one interval), it is solved again with only the rate bounds and the control
limits (status :data:`RELAXED`), so the controller still gets a usable step; a QP that fails
even then is reported as not successful and the caller falls back.

Cost per iteration: one call of one function (the compiled blocks' values and Jacobians,
mapped over the grid, through a CasADi buffer, so no per-call array conversion), a short NumPy
recursion whose products stay small (OpenBLAS runs them on one thread: larger products went
multi-threaded and took milliseconds on the shared cores), and the QP.
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike, NDArray

from rotorgym.codegen import BufferedFunction
from rotorgym.mpc.rk4_linearization import staged_rk4_linearization
from rotorgym.mpc.transcription import SolveResult, Transcription

# Default conic options; a failed QP is reported through its stats, never raised.
DAQP_OPTIONS: dict[str, object] = {"error_on_fail": False}
SOLVED, RELAXED, FAILED = "Solve_Succeeded", "Solved_Relaxed_QP", "QP_Failed"


class CondensedRTI:
    """One condensed Gauss-Newton SQP iteration per call (same interface as ``NLPSolver``).

    Parameters
    ----------
    transcription : RK4, fixed-duration transcription (no collocation states, no free time).
    residual : MX vector ``r(z, P)``, objective ``0.5 r^T r``. Its Gauss-Newton Hessian must
        be stage-wise: no terms coupling different nodes, or a node with the rates (the
        tracking cost: errors per node, rates per interval).
    qp_solver : a CasADi ``conic`` plugin for the dense QP (default ``"daqp"``).
    qp_options : options of that plugin (default :data:`DAQP_OPTIONS`).
    The interval blocks are evaluated on the transcription's threads
    (:meth:`~rotorgym.mpc.transcription.Transcription.map_block`; the same bits on any number).
    """

    def __init__(self, transcription: Transcription, residual: ca.MX, qp_solver: str = "daqp",
                 qp_options: dict | None = None) -> None:
        tr = self.transcription = transcription
        if tr.scheme != "rk4" or tr.free_time:
            raise ValueError("transcription: the condensed RTI needs an RK4, fixed-duration transcription")
        self.method = "condensed-rti"
        # the augmented state [y, u] and the controls of the model: 12 and 5 in 2-D, 18 and 5 in 6-DOF
        n_s, n_y, n_u = tr.n_s, tr.n_y, tr.n_u
        self._n_s, self._n_u = n_s, n_u
        self.n, self._ns, self._nw = tr.n, n_s * (tr.n + 1), n_u * tr.n
        self._build_linearization(residual)
        self._m = n_s * self.n + self._n_node_rows
        self.qp_solver = qp_solver
        self._qp_options = dict(DAQP_OPTIONS) if qp_options is None else dict(qp_options)
        # One QP per pattern of bounded rows (rows without bounds are left out: about a
        # third of them, the unbounded states); the tracker's pattern never changes.
        self._qps: dict[bytes, BufferedFunction] = {}
        ca.conic("track_qp_check", qp_solver, {"h": ca.Sparsity.dense(1, 1), "a": ca.Sparsity.dense(0, 1)},
                 self._qp_options)  # fail at build, not in the first window, on a bad plugin
        # T = dz / d(dw): state rows are filled by condensing, the rate rows are the identity.
        self._T = np.zeros((tr.n_z, self._nw))
        self._T[self._ns:] = np.eye(self._nw)
        # Rows of the control limits among the state rows of nodes 1..N (kept when relaxing).
        self._control_rows = (np.arange(self.n)[:, None] * n_s + n_y + np.arange(n_u)[None, :]).ravel()
        values = []
        for fun, idx in tr.blocks:  # g from compiled blocks (tr.g itself stays SX, for nlpsol)
            v, P = ca.SX.sym("v", idx.shape[1]), ca.SX.sym("P", tr.n_P)
            val = tr.compile_block(ca.Function(f"{fun.name()}_val", [v, P], [fun(v, P)]))
            local = ca.reshape(tr.z[idx.ravel().tolist()], idx.shape[1], idx.shape[0])
            values.append(ca.vec(tr.map_block(val, idx.shape[0])(local, tr.P)))
        self._g = BufferedFunction(ca.Function("track_g", [tr.z, tr.P], [ca.vertcat(*values)]))

    # ------------------------------------------------------------------ construction
    def _build_linearization(self, residual: ca.MX) -> None:
        """One function ``(z, P) -> [d, jac, node values and Jacobians, Hz blocks, gz]``."""
        n_s, n_u = self._n_s, self._n_u
        tr, n = self.transcription, self.n
        (fun, idx), *node_blocks = tr.blocks
        nv = idx.shape[1]
        node = np.arange(n + 1)[:, None] * n_s + np.arange(n_s)
        rate = self._ns + np.arange(n)[:, None] * n_u + np.arange(n_u)
        if nv != 2 * n_s + n_u or not np.array_equal(idx, np.hstack([node[:-1], node[1:], rate])):
            raise ValueError("transcription: interval variables are not [s_k, s_k+1, w_k]")
        v, P = ca.SX.sym("v", nv), ca.SX.sym("P", tr.n_P)
        out = fun(v, P)
        # The defect is s_{k+1} - Phi(s_k, w_k) (scaled): its s_{k+1} block is the identity,
        # so only the s_k and w_k columns are needed, and those come from the stage-by-stage
        # chain rule (rotorgym.mpc.rk4_linearization: the same derivative in fewer operations).
        d_next = ca.jacobian(out, v[n_s: 2 * n_s])
        if not d_next.is_constant() or not np.array_equal(np.asarray(ca.DM(d_next)), np.eye(n_s)):
            raise ValueError("transcription: the defects are not s_k+1 - Phi(s_k, w_k)")
        lin = tr.compile_block(staged_rk4_linearization(tr))
        d, j = tr.map_block(lin, n)(ca.reshape(tr.z[idx.ravel().tolist()], nv, n), tr.P)
        parts = [ca.vec(d), ca.vec(j)]
        sizes = [n_s * n, n_s * (n_s + n_u) * n]
        self._node_rows: list[tuple[int, int, int, NDArray[np.int64]]] = []  # (g row0, m, reps, nodes)
        row0 = n_s * n
        for nfun, nidx in node_blocks:
            reps, m = nidx.shape[0], nfun.size1_out(0)
            vv = ca.SX.sym("v", n_s)
            nout = nfun(vv, P)
            nlin = tr.compile_block(ca.Function(f"{nfun.name()}_lin", [vv, P],
                                           [nout, ca.densify(ca.jacobian(nout, vv))]))
            val, njac = nlin.map(reps)(ca.reshape(tr.z[nidx.ravel().tolist()], n_s, reps), tr.P)
            parts += [ca.vec(val), ca.vec(njac)]
            sizes += [m * reps, m * n_s * reps]
            self._node_rows.append((row0, m, reps, nidx[:, 0] // n_s))
            row0 += reps * m
        self._n_node_rows = row0 - n_s * n
        # Gauss-Newton Hessian Hz = J_r^T J_r and gradient J_r^T r: per-node n_s x n_s blocks and
        # the rate block, checked to be all there is.
        jr = ca.jacobian(residual, tr.z)
        hz = ca.mtimes(jr.T, jr)
        ns = self._ns
        mask = np.zeros((tr.n_z, tr.n_z), bool)
        for k in range(n + 1):
            mask[n_s * k: n_s * (k + 1), n_s * k: n_s * (k + 1)] = True
        mask[ns:, ns:] = True
        rows, cols = (np.array(a) for a in hz.sparsity().get_triplet())
        if rows.size and not np.all(mask[rows, cols]):
            raise ValueError("residual: its Gauss-Newton Hessian couples different nodes (not stage-wise)")
        blocks = [ca.densify(hz[n_s * k: n_s * (k + 1), n_s * k: n_s * (k + 1)]) for k in range(n + 1)]
        parts += [ca.vec(ca.horzcat(*blocks)), ca.vec(ca.densify(hz[ns:, ns:])), ca.densify(ca.mtimes(jr.T, residual))]
        sizes += [n_s * n_s * (n + 1), self._nw * self._nw, tr.n_z]
        self._sizes = sizes
        self._lin = BufferedFunction(ca.Function("track_linearization", [tr.z, tr.P], [ca.vertcat(*parts)]))
        self._f = BufferedFunction(ca.Function("track_f", [tr.z, tr.P], [0.5 * ca.sumsqr(residual)]))

    def _split(self, flat: NDArray[np.float64]) -> list[NDArray[np.float64]]:
        return np.split(flat, np.cumsum(self._sizes)[:-1])

    # ------------------------------------------------------------------ one iteration
    def violation(self, z: ArrayLike, P: ArrayLike, lbx: ArrayLike, ubx: ArrayLike,
                  lbg: ArrayLike, ubg: ArrayLike) -> float:
        """Largest scaled bound or constraint violation at ``z`` (dimensionless)."""
        z = np.asarray(z, float)
        g = self._g(z, P)[0]
        parts = [np.asarray(lbx) - z, z - np.asarray(ubx), np.asarray(lbg) - g, g - np.asarray(ubg)]
        worst = max(float(np.max(np.where(np.isfinite(v), v, -np.inf), initial=0.0)) for v in parts)
        return max(worst, 0.0) if np.all(np.isfinite(g)) else float("inf")

    def _condense(self, z0: NDArray[np.float64], P: ArrayLike, lbx: NDArray[np.float64]) -> tuple:
        """Linearize at ``z0`` and eliminate the states: ``(e, G, H, h, node data)``."""
        n_s, n_u = self._n_s, self._n_u
        n, nw = self.n, self._nw
        parts = self._split(self._lin(z0, P)[0])
        d = parts[0].reshape(n, n_s)
        jac = parts[1].reshape(n, n_s + n_u, n_s).transpose(0, 2, 1)  # column-major blocks
        A, B = -jac[:, :, :n_s], -jac[:, :, n_s:]
        nodes = []
        for i, (_, m, reps, _) in enumerate(self._node_rows):
            val = parts[2 + 2 * i].reshape(reps, m)
            nodes.append((val, parts[3 + 2 * i].reshape(reps, n_s, m).transpose(0, 2, 1)))
        k0 = 2 + 2 * len(self._node_rows)
        hs = parts[k0].reshape(n + 1, n_s, n_s)          # symmetric: order does not matter
        hw = parts[k0 + 1].reshape(nw, nw)
        gz = parts[k0 + 2]
        gs = gz[: self._ns].reshape(n + 1, n_s)
        e = np.zeros((n + 1, n_s))
        e[0] = lbx[:n_s] - z0[:n_s]
        G = self._T[: self._ns].reshape(n + 1, n_s, nw)  # a view: condensing fills T's state rows
        G[:] = 0.0
        H = hw.copy()
        h = gz[self._ns:].copy()               # the rate steps have no affine part
        for k in range(n):
            c = n_u * k                                    # G_{k+1} is zero right of column n_u (k + 1)
            e[k + 1] = A[k] @ e[k] - d[k]
            G[k + 1, :, :c] = A[k] @ G[k, :, :c]
            G[k + 1, :, c: c + n_u] = B[k]
            gk = G[k + 1, :, : c + n_u]
            qg = hs[k + 1] @ gk
            H[: c + n_u, : c + n_u] += gk.T @ qg
            h[: c + n_u] += gk.T @ (gs[k + 1] + hs[k + 1] @ e[k + 1])
        return e, G, H, h, nodes

    def _qp(self, H: NDArray[np.float64], h: NDArray[np.float64], a_t: NDArray[np.float64],
            lba: NDArray[np.float64], uba: NDArray[np.float64], lbw: NDArray[np.float64],
            ubw: NDArray[np.float64]) -> tuple[bool, NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        rows = np.isfinite(lba) | np.isfinite(uba)
        key = rows.tobytes()
        if key not in self._qps:
            sparsity = {"h": ca.Sparsity.dense(self._nw, self._nw), "a": ca.Sparsity.dense(int(rows.sum()), self._nw)}
            self._qps[key] = BufferedFunction(ca.conic("track_qp", self.qp_solver, sparsity, self._qp_options))
        qp = self._qps[key]
        # conic's dense matrices are column-major: H is symmetric, and a_t (nw, m) C-ordered
        # is A (m, nw) column-major.
        x, _, lam_rows, lam_x = qp(H, h, a_t[:, rows], lba[rows], uba[rows], lbw, ubw)
        ok = bool(qp.stats().get("success", False)) and bool(np.all(np.isfinite(x)))
        lam_a = np.zeros(rows.size)
        lam_a[rows] = lam_rows
        return ok, x.copy(), lam_a, lam_x.copy()

    def solve(self, z0: ArrayLike, P: ArrayLike, lbx: ArrayLike, ubx: ArrayLike,
              lbg: ArrayLike, ubg: ArrayLike, lam_x0: ArrayLike | None = None,
              lam_g0: ArrayLike | None = None, evaluate_violation: bool = True) -> SolveResult:
        """One full Gauss-Newton step from ``z0`` (scaled); arrays as the transcription makes them.

        Node 0 must be fixed (``lbx == ubx`` on its n_s entries). ``lam_x0``, ``lam_g0`` are
        accepted for interface compatibility and not used (DAQP starts cold; the QP is
        small). ``success`` is True when the full QP was solved; ``status`` is
        :data:`SOLVED`, :data:`RELAXED` (only rate bounds and control limits) or :data:`FAILED`.
        The multipliers returned are the QP's for the bounds and the node quantities; those
        of the defects are zero (eliminated). ``evaluate_violation=False`` leaves
        ``max_violation`` NaN (not evaluated) and saves a model evaluation over the whole grid:
        the tracker decides on the QP's status alone, so it does not pay for it in its deadline.
        """
        n_s = self._n_s
        t0 = time.perf_counter()
        n, ns, nw = self.n, self._ns, self._nw
        z0 = np.array(z0, float).ravel()
        lbx, ubx = np.asarray(lbx, float), np.asarray(ubx, float)
        lbg, ubg = np.asarray(lbg, float), np.asarray(ubg, float)
        if not np.array_equal(lbx[:n_s], ubx[:n_s]):
            raise ValueError("lbx, ubx: the condensed RTI needs node 0 fixed (equal bounds)")
        e, G, H, h, nodes = self._condense(z0, P, lbx)
        # Constraint rows (transposed, see _qp): states at nodes 1..N, then node quantities.
        a_t = np.empty((nw, self._m))
        a_t[:, : n_s * n] = G[1:].reshape(n_s * n, nw).T
        lba = np.empty(self._m)
        uba = np.empty(self._m)
        lba[: n_s * n] = lbx[n_s:ns] - z0[n_s:ns] - e[1:].ravel()
        uba[: n_s * n] = ubx[n_s:ns] - z0[n_s:ns] - e[1:].ravel()
        col = n_s * n
        for (row0, m, reps, node), (val, nj) in zip(self._node_rows, nodes):
            a_t[:, col: col + m * reps] = (nj @ G[node]).reshape(m * reps, nw).T
            c0 = (val + np.einsum("rmi,ri->rm", nj, e[node])).ravel()
            lba[col: col + m * reps] = lbg[row0: row0 + m * reps] - c0
            uba[col: col + m * reps] = ubg[row0: row0 + m * reps] - c0
            col += m * reps
        lbw, ubw = lbx[ns:] - z0[ns:], ubx[ns:] - z0[ns:]
        ok, dw, lam_a, lam_w = self._qp(H, h, a_t, lba, uba, lbw, ubw)
        status = SOLVED if ok else FAILED
        if not ok:
            keep = np.zeros(self._m, bool)
            keep[self._control_rows] = True
            ok_r, dw_r, lam_a_r, lam_w_r = self._qp(H, h, a_t, np.where(keep, lba, -np.inf),
                                                     np.where(keep, uba, np.inf), lbw, ubw)
            if ok_r:
                status, dw, lam_a, lam_w = RELAXED, dw_r, lam_a_r, lam_w_r
        z = z0.copy()
        # einsum, not @: a (252 x 100) matrix-vector product is above OpenBLAS's threading
        # threshold, and its threads spin on the shared cores.
        z[:ns] += e.ravel() + np.einsum("ij,j->i", G.reshape(ns, nw), dw)
        z[ns:] += dw
        lam_x = np.zeros(z.size)
        lam_x[ns:] = lam_w
        lam_x[n_s:ns] = lam_a[: n_s * n]
        lam_g = np.zeros(lbg.size)
        lam_g[n_s * n:] = lam_a[n_s * n:]
        finite = bool(np.all(np.isfinite(z)))
        cost = float(self._f(z, P)[0][0]) if finite else float("nan")
        parts = self.transcription.unpack(z if finite else z0)
        return SolveResult(
            z=z, times_s=parts["times_s"], y=parts["y"], u=parts["u"], rates=parts["rates"],
            duration_s=float(parts["duration_s"]), cost=cost, success=status == SOLVED and finite,
            status=status, iterations=1, solve_s=time.perf_counter() - t0,
            max_violation=(float("inf") if not finite else
                           self.violation(z, P, lbx, ubx, lbg, ubg) if evaluate_violation else float("nan")),
            lam_g=lam_g, lam_x=lam_x,
        )
