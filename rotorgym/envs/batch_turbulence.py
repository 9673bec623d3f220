"""The 2-D Dryden turbulence of :class:`rotorgym.envs.disturbances.DrydenTurbulence` for N envs at once.

Per env the single generator's window (a 6 x 6 matrix exponential for the exact
discretization at the window's airspeed and height, then 21 small products in Python) costs
several times the compiled step (docs/validation.md, "The native batch"). :class:`BatchedDryden`
builds the N shaping filters with the single generator's formulas in NumPy, discretizes them
with one stacked ``expm`` and
one stacked Cholesky factorization (the same bits as the single calls: LAPACK per matrix) and
runs the N recursions together, one substep at a time. Each env draws its noise from its own
generator in the single env's order (``standard_normal((n, 3))`` is the same stream as n
draws of 3), so the wind is the single env's; the stacked products round differently from
the single generator's BLAS calls, so it agrees to about 1e-15 relative, not bit for bit
(``tests/unit/envs/test_vector_env.py``).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy import linalg

from rotorgym.envs.disturbances import FT, TurbulenceConfig


class BatchedDryden:
    """Dryden turbulence (2 components: along the flight path, up) of ``n_envs`` envs.

    Parameters
    ----------
    config : intensity; dt_s : sample spacing (s); n_envs : N.
    sigma_w_m_s : (N,) each env's own vertical intensity (m/s), for domain randomization
        (default: ``config``'s for every env). An env of intensity 0 has no turbulence and
        draws no noise, as the single env without turbulence.
    """

    def __init__(self, config: TurbulenceConfig, dt_s: float, n_envs: int,
                 sigma_w_m_s: NDArray[np.float64] | None = None) -> None:
        self.config, self.dt_s = config, float(dt_s)
        n = int(n_envs)
        self._x = np.zeros((n, 3))
        self.sigma_w_m_s = np.full(n, config.sigma_w_m_s) if sigma_w_m_s is None else \
            np.asarray(sigma_w_m_s, dtype=float).copy()
        if self.sigma_w_m_s.shape != (n,):
            raise ValueError(f"sigma_w_m_s must have shape ({n},), got {self.sigma_w_m_s.shape}")

    def reset(self, i: int) -> None:
        """Env ``i`` starts a new episode (its filter state at rest)."""
        self._x[i] = 0.0

    def sample(self, envs: NDArray[np.intp], n: int, airspeed_m_s: NDArray[np.float64],
               altitude_m: NDArray[np.float64], rngs: list[np.random.Generator]) -> NDArray[np.float64]:
        """The next ``n`` samples (m, n, 2) (m/s) of the envs ``envs`` (m,), at their window
        start's airspeed and height (m,), drawing from ``rngs`` (one per env of ``envs``)."""
        out = np.zeros((len(envs), n, 2))
        calm = self.sigma_w_m_s[envs] == 0.0
        if calm.any():  # no turbulence and no draws there (the single env's sigma 0)
            windy = ~calm
            if windy.any():
                out[windy] = self.sample(envs[windy], n, airspeed_m_s[windy], altitude_m[windy],
                                         [rng for rng, w in zip(rngs, windy) if w])
            return out
        m = len(envs)
        if m == 0:
            return out
        sw = self.sigma_w_m_s[envs]
        # DrydenTurbulence._matrices, element-wise (the same operations on the same numbers)
        h_ft = np.maximum(altitude_m, 3.0) / FT
        hc = np.minimum(h_ft, 1000.0)
        k = 0.177 + 0.000823 * hc
        lw, lu = hc * FT, hc / k**1.2 * FT
        su = sw / k**0.4
        v = np.maximum(airspeed_m_s, 5.0)
        tu, tw = lu / v, lw / v
        a = np.zeros((m, 3, 3))
        a[:, 0, 0] = -1.0 / tu
        a[:, 1, 2] = 1.0
        a[:, 2, 1], a[:, 2, 2] = -1.0 / tw**2, -2.0 / tw
        b = np.zeros((m, 3, 2))
        b[:, 0, 0] = np.sqrt(np.pi) * su * np.sqrt(2.0 * lu / (np.pi * v)) / tu
        b[:, 2, 1] = np.sqrt(np.pi) * sw * np.sqrt(lw / (np.pi * v)) / tw**2
        # disturbances._discretize, stacked (Van Loan)
        big = np.zeros((m, 6, 6))
        big[:, :3, :3] = -a
        big[:, :3, 3:] = b @ np.transpose(b, (0, 2, 1))
        big[:, 3:, 3:] = np.transpose(a, (0, 2, 1))
        e = linalg.expm(big * self.dt_s)
        phi = np.transpose(e[:, 3:, 3:], (0, 2, 1))
        q = phi @ e[:, :3, 3:]
        q = 0.5 * (q + np.transpose(q, (0, 2, 1))) + 1e-15 * np.eye(3)
        chol = np.linalg.cholesky(q)
        noise = np.stack([rng.standard_normal((n, 3)) for rng in rngs])  # (m, n, 3)
        x = self._x[envs]
        c_w1 = np.sqrt(3.0) * tw
        for j in range(n):
            x = np.einsum("mij,mj->mi", phi, x) + np.einsum("mij,mj->mi", chol, noise[:, j])
            out[:, j, 0] = x[:, 0]
            out[:, j, 1] = x[:, 1] + c_w1 * x[:, 2]
        self._x[envs] = x
        return out
