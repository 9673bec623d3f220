"""Six-degree-of-freedom plants for the environment (``dof=6``).

Both implement :class:`rotorgym.interfaces.Plant` with the 13 states of
:mod:`rotorgym.reduced.conventions` (``[x, z, vx, vz, theta, q, Omega, y, vy, phi, psi, p,
r]``; ``q``, ``p``, ``r`` body rates) as outputs and earth-frame wind ``(x, y, z)`` on the
steering grid, shape (n + 1, 3):

* :class:`ReducedPlant6` -- the 6-DOF reduced model
  (:class:`~rotorgym.reduced.model6.ReducedModel6`) integrated by RK4 on the steering grid,
  as :class:`~rotorgym.envs.plants.ReducedPlant` does for the 2-D model (wind and vehicle
  variation are parameters of one CasADi window function; ``compile`` as there);
* :class:`ComprehensivePlant6` -- the comprehensive plant in ``configuration="full"``
  (:mod:`rotorgym.plant.configuration`), whose outputs are the seven longitudinal states
  plus the lateral ones in its diagnostics; this adapter stacks them into the 13 states and
  turns the plant's pitch output ``d theta/dt`` into the body pitch rate
  ``q = (d theta/dt - r sin phi) / cos phi`` (:mod:`rotorgym.reduced.conventions`), and
  unwraps its heading (an ``atan2``) so that ``psi`` is continuous through +-180 deg.
  The three wind components reach the plant (``wind_x_m_s``, ``wind_y_m_s``,
  ``wind_z_m_s``, :mod:`rotorgym.plant.configuration`: every aerodynamic velocity of the
  rotor, airframe and tail rotor sees the lateral gust); ``diagnostics["lateral_wind_applied"]``
  is 1 on both plants.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from rotorgym import codegen
from rotorgym.envs.plants import ReducedPlant
from rotorgym.errors import SimulationDiverged
from rotorgym.interfaces import PlantWindow, Variation, VariationLimits
from rotorgym.reduced.conventions import IPHI, IPSI, IQ, IR, IX, IY, N_U, N_Y, N_Y6
from rotorgym.reduced.integrate import rk4_step
from rotorgym.reduced.model6 import ReducedModel6
from rotorgym.reduced.trim6 import TrimResult6, trim_straight
from rotorgym.vehicle import Vehicle

DOF = 6
# how far from heading 0 a comprehensive-plant start may be: its trim's mean heading is within
# about 1e-7 rad of 0 (the trim hold's heading spring, rotorgym.plant.configuration), and
# 1 mrad of heading moves nothing the env observes by more than 0.1 % of a scale
HEADING_TOLERANCE_RAD = 1e-3
N_WIND = 3  # earth-frame wind (x, y, z)
# the comprehensive plant's lateral outputs (its LATERAL_DIAGNOSTICS), in the order of the
# 6-DOF states y, vy, phi, psi, p, r
PLANT_LATERAL_OUTPUTS = ("y_m", "vy_m_s", "roll_rad", "yaw_rad", "roll_rate_rad_s", "yaw_rate_rad_s")


@lru_cache(maxsize=1)
def default_model6() -> ReducedModel6:
    """The nominal 6-DOF reduced model, built once per process and shared by the plants and
    plans that use it (a model is its CasADi functions, which nothing changes; building one,
    with its trim solver, costs about 0.7 s)."""
    return ReducedModel6()


class ReducedPlant6(ReducedPlant):
    """The 6-DOF reduced model flown as a plant (fast; the 3-D counterpart of :class:`ReducedPlant`).

    Parameters
    ----------
    model : 6-DOF reduced model (default :func:`default_model6`, the reference model of the
        shipped vehicle); window_s : steering window (s); substeps :
        RK4 steps per window; p : defect parameters flown (default ``model.p0``); compile :
        False (CasADi's virtual machine), True or "background" (the window as compiled C,
        :class:`ReducedPlant`'s option; the first compile of the 6-DOF window costs minutes of gcc).
    """

    name = "reduced"
    dof = DOF

    def __init__(self, model: ReducedModel6 | None = None, window_s: float = 0.2, substeps: int = 20,
                 p: NDArray[np.float64] | None = None, compile: bool | str = False) -> None:
        super().__init__(model or default_model6(), window_s, substeps, p, compile)  # type: ignore[arg-type]

    # the 6-DOF window is compiled as before (its p-input mapaccum form, codegen's flags): its
    # first gcc compile costs minutes, and a new form would recompile every cached library
    compile_flags = codegen.DEFAULT_FLAGS

    def _for_compiler(self, window: ca.Function) -> ca.Function:
        return window

    def _build(self) -> ca.Function:
        m = self.model
        y, u, p = ca.SX.sym("y", N_Y6), ca.SX.sym("u", N_U), ca.SX.sym("p", m.n_p)
        wind, var = ca.SX.sym("wind", N_WIND), ca.SX.sym("var", 2)  # (mass, cg shift)
        conditions = {"mass_kg": var[0], "cg_x_offset_m": var[1], "wind_m_s": wind}
        terms = m.reference_expressions(y, u, **conditions)
        f = m.ydot_expression(y, u, p, **conditions)
        extra = ca.vertcat(terms["load_factor"], terms["power_required_W"], terms["airspeed_m_s"],
                           terms["sideslip_rad"])
        ode = ca.Function("plant6_ode", [y, u, p, wind, var], [f, extra])
        ua, ub = ca.SX.sym("ua", N_U), ca.SX.sym("ub", N_U)
        controls = (ua, 0.5 * (ua + ub), ub)
        y_next, e1 = rk4_step(lambda x, stage: tuple(ode(x, controls[stage], p, wind, var)), y, self.steering_dt_s)
        step = ca.Function("step6", [y, ua, ub, p, wind, var], [y_next, e1])
        n = self.substeps
        y0, ug = ca.MX.sym("y0", N_Y6), ca.MX.sym("u", N_U, n + 1)
        wg, pm, vm = ca.MX.sym("w", N_WIND, n + 1), ca.MX.sym("p", m.n_p), ca.MX.sym("v", 2)
        ys, es = step.mapaccum("window6", n)(y0, ug[:, :-1], ug[:, 1:], ca.repmat(pm, 1, n),
                                             wg[:, :-1], ca.repmat(vm, 1, n))
        _, e_end = ode(ys[:, -1], ug[:, -1], pm, wg[:, -1], vm)
        return ca.Function("reduced_plant6_window", [y0, ug, wg, pm, vm], [ca.horzcat(y0, ys), ca.horzcat(es, e_end)])

    def trim(self, airspeed_m_s: float, altitude_m: float) -> TrimResult6:  # type: ignore[override]
        """Straight level trim of the plant's model at heading 0 (:func:`~rotorgym.reduced.trim6.trim_straight`)."""
        return trim_straight(self.model, airspeed_m_s, altitude_m, p=self.p)  # type: ignore[arg-type]

    def advance(self, t0_s: float, u_profile: NDArray[np.float64], wind_m_s: NDArray[np.float64]) -> PlantWindow:
        """One window; ``u_profile`` (n + 1, 5) and ``wind_m_s`` (n + 1, 3) (earth x, y, z, m/s)
        on the steering grid. Diagnostics (n + 1,): load factor, power required (W), airspeed
        (m/s), sideslip (rad). Raises ``SimulationDiverged`` on non-finite states."""
        if self._y is None:
            raise RuntimeError("call reset() before advance()")
        n1 = self.substeps + 1
        if u_profile.shape != (n1, N_U) or wind_m_s.shape != (n1, N_WIND):
            raise ValueError(f"u_profile must be ({n1}, 5) and wind_m_s ({n1}, 3)")
        var = np.array([self._variation.mass_kg, self._variation.cg_x_offset_m])
        ys, extra = self._window(self._y, u_profile.T, wind_m_s.T, self.p, var)
        ys, extra = np.asarray(ys).T, np.asarray(extra).T
        if not np.all(np.isfinite(ys)) or not np.all(np.isfinite(extra)):
            raise SimulationDiverged(f"reduced 6-DOF plant diverged after t = {t0_s:.2f} s", t0_s, "non_finite_state")
        self._y = ys[-1].copy()
        t = t0_s + np.linspace(0.0, self.window_s, n1)
        return PlantWindow(t, ys, {"load_factor": extra[:, 0], "power_required_W": extra[:, 1],
                                    "airspeed_m_s": extra[:, 2], "sideslip_rad": extra[:, 3],
                                    "lateral_wind_applied": np.ones(n1)})

    def reset(self, y0: NDArray[np.float64], u0: NDArray[np.float64], variation: Variation | None = None
              ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Start at ``y0`` (13,) with controls ``u0`` (5,) (taken as trimmed, as :class:`ReducedPlant`)."""
        if np.shape(y0) != (N_Y6,):
            raise ValueError(f"y0 must have shape ({N_Y6},), got {np.shape(y0)}")
        return super().reset(y0, u0, variation)


@dataclass(frozen=True)
class PlantTrim6:
    """A comprehensive-plant trim seen in 13 states: ``y`` (13,), ``u`` (5,), the condition,
    and the plant's own trim (``plant_trim``, :class:`rotorgym.plant.trim.PlantTrim`)."""

    y: NDArray[np.float64]
    u: NDArray[np.float64]
    airspeed_m_s: float
    altitude_m: float
    plant_trim: Any = field(repr=False, default=None)


def outputs13(y7: NDArray[np.float64], lateral: NDArray[np.float64]) -> NDArray[np.float64]:
    """13 states (n, 13) from the plant's seven outputs ``y7`` (n, 7) and its lateral outputs
    ``lateral`` (n, 6) (:data:`PLANT_LATERAL_OUTPUTS`), with the pitch output ``d theta/dt``
    turned into the body pitch rate ``q = (d theta/dt - r sin phi) / cos phi``."""
    y = np.hstack([np.atleast_2d(y7), np.atleast_2d(lateral)])
    phi, r = y[:, IPHI], y[:, IR]
    y[:, IQ] = (y[:, IQ] - r * np.sin(phi)) / np.cos(phi)
    return y


class ComprehensivePlant6:
    """The comprehensive plant in ``configuration="full"`` with 13-state outputs (module docstring).

    Parameters
    ----------
    window_s : steering window (s); options : :func:`rotorgym.plant.make_comprehensive_plant`'s
        (``configuration`` must be "full" or absent).
    """

    name = "comprehensive"
    dof = DOF

    def __init__(self, window_s: float = 0.2, **options: Any) -> None:
        from rotorgym.plant import make_comprehensive_plant

        if options.get("configuration", "full") != "full":
            raise ValueError(f"plant_options: dof=6 flies the comprehensive plant in configuration='full', "
                             f"got configuration={options['configuration']!r}")
        self.inner = make_comprehensive_plant(window_s=window_s, **{**options, "configuration": "full"})
        self.window_s, self.steering_dt_s = self.inner.window_s, self.inner.steering_dt_s
        self.variation_limits: VariationLimits = getattr(self.inner, "variation_limits", VariationLimits())
        self._y_start: float = 0.0
        self._psi_prev = 0.0  # the last heading flown: the plant's yaw_rad (atan2) is unwrapped onto it
        self._offset_y: float | None = None  # lateral shift of the plant's y onto the episode's

    @property
    def vehicle(self) -> Vehicle:
        return self.inner.vehicle

    def trim(self, airspeed_m_s: float, altitude_m: float) -> PlantTrim6:
        """The plant's full-configuration straight level trim (periodic, disk-cached), in 13 states."""
        tr = self.inner.trim(airspeed_m_s, altitude_m)
        lateral = np.array([tr.diagnostics.get(k, 0.0) for k in PLANT_LATERAL_OUTPUTS])
        return PlantTrim6(outputs13(tr.y, lateral)[0], tr.u.copy(), float(tr.airspeed_m_s), float(tr.altitude_m), tr)

    def reset(self, y0: NDArray[np.float64], u0: NDArray[np.float64], variation: Variation | None = None
              ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Start in the plant's trim at the condition of ``y0`` (13,): airspeed ``|(vx, vy, vz)|``,
        height ``z``, heading 0 (the plant's trim heading; a start more than
        :data:`HEADING_TOLERANCE_RAD` off it is a ``ValueError``), the position moved to
        ``y0``'s ``(x, y)`` (the lateral one by shifting the outputs: the plant's wind and
        ground do not depend on y). Returns ``(y (13,), u_trim (5,))``."""
        y0 = np.asarray(y0, dtype=float)
        if y0.shape != (N_Y6,) or not np.all(np.isfinite(y0)):
            raise ValueError(f"y0 must be a finite ({N_Y6},) vector, got shape {y0.shape}")
        if abs(math.remainder(float(y0[IPSI]), 2 * math.pi)) > HEADING_TOLERANCE_RAD:
            raise ValueError(f"y0: the comprehensive plant starts on heading 0, got psi = {y0[IPSI]!r} rad")
        y7 = y0[:N_Y].copy()
        speed = float(np.linalg.norm(y0[[2, 8, 3]]))
        y7[2], y7[3] = speed, 0.0  # the trim's condition: airspeed and height (flight-path angle 0)
        y_start, u = self.inner.reset(y7, u0, variation)
        tr = self.inner.trim(speed, float(y0[1]), variation)
        # lateral states at the start: the trim's revolution means (as the plant's own reset
        # returns its trim's outputs), the lateral position y0's; the first window's start row
        # then fixes the shift of the plant's y to y0's exactly
        lateral = np.array([tr.diagnostics.get(k, 0.0) for k in PLANT_LATERAL_OUTPUTS])
        lateral[0] = y0[IY]
        self._y_start, self._offset_y = float(y0[IY]), None
        self._psi_prev = float(lateral[3])
        out = outputs13(y_start, lateral)[0]
        out[IX] = y0[IX]
        return out, u

    def advance(self, t0_s: float, u_profile: NDArray[np.float64], wind_m_s: NDArray[np.float64]) -> PlantWindow:
        """One window under ``u_profile`` (n + 1, 5) and the earth-frame wind ``wind_m_s``
        (n + 1, 3) ``(x, y, z)`` (m/s), all three components flown (module docstring)."""
        w = np.asarray(wind_m_s, dtype=float)
        if w.ndim != 2 or w.shape[1] != N_WIND:
            raise ValueError(f"wind_m_s must be (n + 1, 3), got {w.shape}")
        res = self.inner.advance(t0_s, u_profile, w)
        lateral = np.column_stack([res.diagnostics[k] for k in PLANT_LATERAL_OUTPUTS])
        if self._offset_y is None:  # first window after reset: its start is y0's lateral position
            self._offset_y = self._y_start - float(lateral[0, 0])
        lateral[:, 0] += float(self._offset_y)
        lateral[:, 3] = np.unwrap(np.concatenate([[self._psi_prev], lateral[:, 3]]))[1:]
        self._psi_prev = float(lateral[-1, 3])
        y = outputs13(res.y, lateral)
        diagnostics = dict(res.diagnostics)
        diagnostics["lateral_wind_applied"] = np.ones(len(res.t_s))
        return PlantWindow(res.t_s, y, diagnostics)
