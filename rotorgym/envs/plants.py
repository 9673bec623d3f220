"""The reduced model as a fast plant for the environment.

:class:`ReducedPlant` implements :class:`rotorgym.interfaces.Plant` with the reduced model
(reference model plus optional defect) integrated by RK4 on the steering grid, with wind and
vehicle variations as parameters so that nothing is rebuilt between episodes;
:func:`synthetic_plant` is the reduced model of a changed vehicle, a plant whose defect
relative to the nominal reduced model is known exactly. The comprehensive multibody plant
implements the same interface in :mod:`rotorgym.plant`.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from rotorgym import codegen
from rotorgym.codegen import BackgroundCompiled
from rotorgym.errors import SimulationDiverged
from rotorgym.interfaces import PlantWindow, Variation
from rotorgym.reduced import ReducedModel
from rotorgym.reduced.conventions import N_U, N_Y
from rotorgym.reduced.integrate import rk4_step
from rotorgym.reduced.trim import TrimResult, trim_level_flight
from rotorgym.vehicle import Vehicle

# the plant_options of the env's reduced and synthetic plants
REDUCED_PLANT_OPTION_NAMES = ("compile",)
# gcc flags of the compiled windows: codegen's defaults and -fno-math-errno, which lets sqrt be
# one instruction instead of a call that may set errno (sqrt is correctly rounded either way,
# so the numbers do not change; about 8 % faster); no -march, so a cached library runs on
# any x86-64 that shares the cache
FAST_FLAGS = ("-O2", "-fno-math-errno", "-fPIC", "-shared")


def window_function(model: ReducedModel, dt_s: float, substeps: int,
                    p: NDArray[np.float64] | None = None) -> ca.Function:
    """One window of the reduced model: ``substeps`` RK4 steps of ``dt_s`` on the steering grid.

    Parameters
    ----------
    model : the reduced model; dt_s : RK4 step (s); substeps : steps n per window.
    p : the defect parameters as constants (folded into the expression), or ``None`` for a
        window that takes them as an input.

    Returns
    -------
    casadi.Function ``(y0 (7,), u (5, n + 1), wind (2, n + 1), [p (n_p,),] var (2,)) ->
    (y (7, n + 1), extra (3, n + 1))``: ``var`` is (mass kg, CG shift m), ``extra`` the load
    factor, power required (W) and airspeed (m/s) at each grid point.

    Folding a fixed ``p`` matters for speed: at ``model.p0`` the defect networks' output layer
    is zero, CasADi drops the networks, and the right-hand side shrinks from about 3,100 to
    about 830 instructions. Every remaining operation is the one the ``p``-input window
    performs, in the same order (a zero output layer contributes an exact ``+ 0``), so both
    windows give the same bits (``tests/unit/envs/test_fast_window.py``).
    """
    y, u = ca.SX.sym("y", N_Y), ca.SX.sym("u", N_U)
    p_sym = ca.SX.sym("p", model.n_p)
    p_expr = p_sym if p is None else ca.DM(np.asarray(p, float))
    wind, var = ca.SX.sym("wind", 2), ca.SX.sym("var", 2)  # (mass, cg shift)
    conditions = {"mass_kg": var[0], "cg_x_offset_m": var[1], "wind_m_s": wind}
    terms = model.reference_expressions_with(y, u, **conditions)
    f = model.ydot_expression(y, u, p_expr, **conditions)
    extra = ca.vertcat(terms["load_factor"], terms["power_required_W"], terms["airspeed_m_s"])
    p_in = [p_sym] if p is None else []
    ode = ca.Function("plant_ode", [y, u, *p_in, wind, var], [f, extra])
    ua, ub = ca.SX.sym("ua", N_U), ca.SX.sym("ub", N_U)
    controls = (ua, 0.5 * (ua + ub), ub)
    y_next, e1 = rk4_step(lambda x, stage: tuple(ode(x, controls[stage], *p_in, wind, var)), y, dt_s)
    step = ca.Function("step", [y, ua, ub, *p_in, wind, var], [y_next, e1])
    n = substeps
    y0 = ca.MX.sym("y0", N_Y)
    ug = ca.MX.sym("u", N_U, n + 1)
    wg = ca.MX.sym("w", 2, n + 1)
    pm, vm = ca.MX.sym("p", model.n_p), ca.MX.sym("v", 2)
    pm_in = [pm] if p is None else []
    pm_rep = [ca.repmat(pm, 1, n)] if p is None else []
    ys, es = step.mapaccum("window", n)(y0, ug[:, :-1], ug[:, 1:], *pm_rep, wg[:, :-1], ca.repmat(vm, 1, n))
    y_end = ys[:, -1]
    _, e_end = ode(y_end, ug[:, -1], *pm_in, wg[:, -1], vm)
    name = "reduced_plant_window" if p is None else "reduced_plant_window_fixed_p"
    return ca.Function(name, [y0, ug, wg, *pm_in, vm], [ca.horzcat(y0, ys), ca.horzcat(es, e_end)])


def flat_window_function(model: ReducedModel, dt_s: float, substeps: int,
                         p: NDArray[np.float64] | None = None) -> ca.Function:
    """:func:`window_function` as one flat SX function with common subexpressions merged.

    The mapaccum form evaluates the right-hand side 4 n times with nothing shared; unrolled,
    what depends only on the vehicle variation, on a substep's wind or on a control node
    (shared by one step's end and the next step's start, and by the two RK4 midpoints) is
    computed once: about 26 % fewer instructions (72,100 to 53,300 at ``p0``). The merged
    graph evaluates the same operations on the same operands, so the numbers are the same
    bits; it is what the compiled plants run (a quarter of a minute of gcc the first time).
    """
    window = window_function(model, dt_s, substeps, p).expand()
    inputs = window.sx_in()
    return ca.Function(window.name() + "_flat", inputs, ca.cse(window.call(inputs)))


class ReducedPlant:
    """The reduced model flown as a plant (fast; for RL pre-training and tests).

    Parameters
    ----------
    model : reduced model (default: the reference model of the shipped vehicle).
    window_s : steering window (s); substeps : RK4 steps per window (the steering grid).
    p : defect parameters the plant flies with (default ``model.p0``, the reference model).
    compile : run the window on CasADi's virtual machine (``False``, default), or as C compiled
        by :func:`rotorgym.codegen.compile_function` and cached on disk (``True``: compiled
        now, about a quarter of a minute the first time on a machine; ``"background"``: on
        the virtual machine until a detached compile is done). The compiled window flies the
        same numbers; it is several times faster (``docs/validation.md``), which is what long
        RL runs want. Not the default: most uses (tests, planning checks, one episode) are
        over before a compile would pay.
    """

    name = "reduced"

    def __init__(self, model: ReducedModel | None = None, window_s: float = 0.2,
                 substeps: int = 20, p: NDArray[np.float64] | None = None,
                 compile: bool | str = False) -> None:
        if not isinstance(substeps, int) or substeps < 1:
            raise ValueError(f"substeps must be a positive integer, got {substeps!r}")
        if not (compile is False or compile is True or compile == "background"):
            raise ValueError(f"compile must be False, True or 'background', got {compile!r}")
        self.model = model or ReducedModel()
        self.window_s, self.substeps = float(window_s), substeps
        self.steering_dt_s = self.window_s / substeps
        self.compile = compile
        self._grid = np.linspace(0.0, self.window_s, substeps + 1)  # the window's time offsets (s)
        self._y: NDArray[np.float64] | None = None
        self.default_variation = Variation(self.model.vehicle.airframe.mass_kg)
        self._variation = self.default_variation
        self._var = np.array([self._variation.mass_kg, self._variation.cg_x_offset_m])
        self.p = self.model.p0 if p is None else p  # builds the window (the setter)

    @property
    def vehicle(self) -> Vehicle:
        """The vehicle the plant's model is built on."""
        return self.model.vehicle

    @property
    def p(self) -> NDArray[np.float64]:
        """(n_p,) the defect parameters the plant flies (a copy; assign to change them)."""
        return self._p.copy()

    @p.setter
    def p(self, value: NDArray[np.float64]) -> None:
        # the window folds p in as constants (window_function: 3.7x fewer instructions), so a
        # new p builds (and, compiled, loads or compiles) its own window
        p = np.array(value, dtype=float)
        if p.shape != (self.model.n_p,) or not np.isfinite(p).all():
            raise ValueError(f"p must be {self.model.n_p} finite numbers, got shape {p.shape}")
        self._p = p
        self._window = self._compiled(self._build())
        self._call = codegen.BufferedFunction(self._window)

    def _build(self) -> ca.Function:
        return window_function(self.model, self.steering_dt_s, self.substeps, self._p)

    def _compiled(self, window: ca.Function) -> ca.Function | BackgroundCompiled:
        if not self.compile:
            return window  # the virtual machine runs the mapaccum form (no expansion to pay for)
        return codegen.compile_function(self._for_compiler(window), flags=self.compile_flags,
                                        background=self.compile == "background")

    compile_flags: tuple[str, ...] = FAST_FLAGS

    def _for_compiler(self, window: ca.Function) -> ca.Function:
        """The form of the window that is compiled: the flat one (:func:`flat_window_function`)."""
        return flat_window_function(self.model, self.steering_dt_s, self.substeps, self._p)

    def __getstate__(self) -> dict[str, object]:
        """Pickling and deep copies: a compiled window is a loaded library, which does not
        pickle; the copy builds its window again (from the disk cache when compiled)."""
        state = self.__dict__.copy()
        state["_window"] = state["_call"] = None
        return state

    def __setstate__(self, state: dict[str, object]) -> None:
        self.__dict__.update(state)
        self._window = self._compiled(self._build())
        self._call = codegen.BufferedFunction(self._window)

    def trim(self, airspeed_m_s: float, altitude_m: float) -> TrimResult:
        """Level-flight trim of the plant's model (nominal vehicle, no wind)."""
        return trim_level_flight(self.model, airspeed_m_s, altitude_m, p=self._p)

    def reset(self, y0: NDArray[np.float64], u0: NDArray[np.float64], variation: Variation | None = None
              ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Start at ``y0`` with controls ``u0`` (taken as trimmed: the reduced plant flies the
        same model the references are planned on)."""
        base = self.default_variation
        if variation is None:
            self._variation = base
        else:  # per-episode variations add to the plant's own offsets
            self._variation = Variation(variation.mass_kg, variation.cg_x_offset_m + base.cg_x_offset_m)
        self._var = np.array([self._variation.mass_kg, self._variation.cg_x_offset_m])
        self._y = np.array(y0, dtype=float)
        return self._y.copy(), np.array(u0, dtype=float)

    def advance(self, t0_s: float, u_profile: NDArray[np.float64],
                wind_m_s: NDArray[np.float64]) -> PlantWindow:
        """Fly one window; ``u_profile`` (n + 1, 5) and ``wind_m_s`` (n + 1, 2) on the steering grid.

        Raises
        ------
        SimulationDiverged : non-finite states (the plant state is left at the window start).
        """
        if self._y is None:
            raise RuntimeError("call reset() before advance()")
        n1 = self.substeps + 1
        if u_profile.shape != (n1, N_U) or wind_m_s.shape != (n1, 2):
            raise ValueError(f"u_profile must be ({n1}, 5) and wind_m_s ({n1}, 2)")
        # bound buffers, not casadi.DM: a DM call converted every element through SWIG and
        # cost as much as the compiled window itself; the outputs are column-major (7, n + 1)
        # and (3, n + 1), i.e. (n + 1, 7) and (n + 1, 3) row-major, copied out of the buffer
        ys_flat, extra_flat = self._call(self._y, u_profile, wind_m_s, self._var)
        ys, extra = ys_flat.reshape(n1, N_Y).copy(), extra_flat.reshape(n1, 3).copy()
        if not (np.isfinite(ys).all() and np.isfinite(extra).all()):
            raise SimulationDiverged(f"reduced plant diverged after t = {t0_s:.2f} s", t0_s, "non_finite_state")
        self._y = ys[-1].copy()
        t = t0_s + self._grid
        return PlantWindow(t, ys, {"load_factor": extra[:, 0], "power_required_W": extra[:, 1],
                                    "airspeed_m_s": extra[:, 2]})


def synthetic_plant(window_s: float = 0.2, substeps: int = 20, drag_area_factor: float = 1.3,
                    lift_slope_factor: float = 0.92, cg_x_offset_m: float = 0.07,
                    compile: bool | str = False) -> ReducedPlant:
    """A reduced plant with known defects relative to the nominal reduced model.

    The reference model of a changed vehicle: fuselage drag area x 1.3, rotor section lift
    slope x 0.92 (main and tail rotor) and the CG 7 cm forward (a nose-down moment of about
    5 kN m in hover). A controller or learner built on the nominal model must adapt to fly it
    well; unlike the comprehensive plant, the size and shape of the defect are known exactly.
    """
    from rotorgym.reduced.synthetic import changed_vehicle

    vehicle, section = changed_vehicle(ReducedModel().vehicle, drag_area_factor, lift_slope_factor)
    plant = ReducedPlant(ReducedModel(vehicle, section=section), window_s=window_s, substeps=substeps,
                         compile=compile)
    plant.name = "synthetic"
    plant.default_variation = Variation(vehicle.airframe.mass_kg, cg_x_offset_m)
    return plant
