"""Periodic trim of the comprehensive helicopter in steady level flight.

Method ("held-flight" trim, a feedback trim followed by Newton on revolution averages):

1. The vehicle flies the full model with the trim hold of :mod:`rotorgym.plant.helicopter_outputs`
   switched on (``hold = 1``): a velocity damper, a pitch spring-damper and a rotor-speed
   damper keep it near the requested condition (level flight at ``V``, attitude
   ``theta``, nominal rotor speed) whatever the controls, so every blade, inflow and engine
   state settles onto its periodic solution.
2. The trim residuals are the revolution averages of what the hold supplies, corrected
   for the momentum the vehicle still gains, e.g. ``r_x = (m dvx/dt - F_hold,x) / W``
   averaged over an integer number of revolutions (so the N/rev content cancels):
   longitudinal force, vertical force, pitch moment (``I_yy dq/dt - M_hold``, over
   ``W R``), rotor-shaft torque (``I_R dOmega/dt - Q_hold``, over the nominal torque) and
   the yaw moment (over ``W R``): in the longitudinal configuration the yaw reaction of the
   vertical-plane constraint, in the full one ``I_zz dr/dt - N_hold`` of the yaw-rate
   damper. The full configuration adds the side force ``(m dv_y/dt - F_hold,y) / W`` and
   the roll moment ``(I_xx dp/dt - L_hold) / (W R)`` (its hold: a lateral velocity damper,
   a roll spring-damper and a yaw-rate damper with a heading spring,
   :mod:`rotorgym.plant.configuration`; forces
   along the zero-sideslip flight-path frame, so the trim has zero sideslip and a free
   heading). :data:`RESIDUAL_NAMES` / :data:`FULL_RESIDUAL_NAMES` name them.
3. Unknowns ``[theta0, theta1s, theta, P, theta0_tr]`` (collective at 0.75 R, longitudinal
   cyclic, pitch attitude, power, tail collective); longitudinal: ``theta1c`` is given
   (zero by default: the plane constraint takes the roll moment); full: ``[..., theta1c,
   phi]`` adds the lateral cyclic and the roll attitude (tail collective already trims
   yaw). Newton with a forward-difference Jacobian at the first iterate and Broyden
   updates afterwards (refreshed every 4 iterations), each evaluation continuing from the
   last periodic state (continuation in time). Full configuration in two stages: the five
   longitudinal unknowns against the first five residuals with ``theta1c`` and ``phi``
   at the closed-form estimate of :func:`lateral_estimate` (the hold takes the side force
   and roll moment meanwhile) to ``STAGE_TOL``, then all seven. Flight faster than the
   closed-form start reaches is trimmed by continuation (``guess`` from the trim at a lower
   speed).

At convergence the held motion has zero mean hold loads: it *is* the free periodic trim,
and its final state (blades, inflow, engine) is returned to start free flight from, moved
to ``x = 0`` (full configuration: also ``y = 0`` and turned about the vertical so that it
flies along earth x; level flight in still air is invariant under both) at the requested
altitude.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from rotorgym.errors import TrimNotConverged
from rotorgym.multibody import DAEState
from rotorgym.multibody.rotation import quaternion_matrix
from rotorgym.plant.configuration import heading_rotation
from rotorgym.plant.helicopter import GRAVITY_M_S2, Helicopter
from rotorgym.plant.inflow import momentum_inflow
from rotorgym.vehicle.atmosphere import density_kg_m3

RESIDUAL_NAMES = ("force_x", "force_z", "pitch_moment", "shaft_torque", "yaw_moment")
FULL_RESIDUAL_NAMES = RESIDUAL_NAMES + ("side_force", "roll_moment")
# full configuration: tolerance of the first (longitudinal-unknowns) Newton stage
STAGE_TOL = 1e-3


@dataclass
class PlantTrim:
    """A trimmed flight condition of the comprehensive plant.

    Attributes
    ----------
    y : (7,) outputs ``[x, z, vx, vz, theta, q, Omega]`` at the end of the trim.
    u : (5,) controls ``[theta0, theta0_tr, theta1c, theta1s, P]`` (rad, rad, rad, rad, W).
    state : periodic integrator state to start from (hold still switched on in its params).
    airspeed_m_s, altitude_m : condition; residual : (5,) scaled residuals (see module);
        (7,) in the full configuration (:data:`FULL_RESIDUAL_NAMES`).
    jacobian_bank : the integrator's iteration matrices at the end of the trim (one per
        azimuth bin), so a flight from :attr:`state` starts with them, the same every time.
    iterations : Newton iterations; diagnostics : revolution averages of
        :data:`~rotorgym.plant.helicopter_outputs.DIAGNOSTICS` at the solution.
    """

    y: NDArray[np.float64]
    u: NDArray[np.float64]
    state: DAEState
    airspeed_m_s: float
    altitude_m: float
    residual: NDArray[np.float64]
    iterations: int
    diagnostics: dict[str, float] = field(default_factory=dict)
    jacobian_bank: dict[int, NDArray[np.float64]] = field(default_factory=dict, repr=False)

    @property
    def power_W(self) -> float:
        return float(self.u[4])

    @property
    def roll_rad(self) -> float:
        """Mean roll attitude (rad, right side down; 0 in the longitudinal configuration)."""
        return float(self.diagnostics.get("roll_rad", 0.0))


def initial_guess(heli: Helicopter, airspeed_m_s: float, altitude_m: float) -> np.ndarray:
    """Closed-form start ``[theta0, theta1s, theta, P, theta0_tr]`` (momentum/blade-element),
    with ``[..., theta1c, phi]`` appended in the full configuration.

    Collective from ``theta_0.75 = 6 C_T/(sigma a) + 3/2 lambda`` (Johnson, Helicopter
    Theory, sec. 5.5, linear twist), power from induced (1.15 T v_i) + profile
    (``sigma c_d0/8 (1 + 4.65 mu^2)``) + parasite (``D V``), attitude from drag over weight;
    full: roll and lateral cyclic from :func:`lateral_estimate`.
    """
    v = heli.vehicle
    mr = v.main_rotor
    rho = float(density_kg_m3(altitude_m))
    area = math.pi * mr.radius_m**2
    tip = mr.omega_nominal_rad_s * mr.radius_m
    sigma = mr.blade_count * mr.chord_m / (math.pi * mr.radius_m)
    weight = heli.mass_kg * GRAVITY_M_S2
    ct = weight / (rho * area * tip**2)
    mu = airspeed_m_s / tip
    drag = 0.5 * rho * v.fuselage.drag_area_m2 * airspeed_m_s**2
    tilt = drag / weight
    lam_i = momentum_inflow(ct, mu, mu * tilt)
    lam = lam_i + mu * tilt
    theta0 = 6.0 * ct / (sigma * v.airfoil.lift_slope_per_rad) + 1.5 * lam
    power = (1.15 * weight * lam_i * tip + rho * area * tip**3 * sigma * v.airfoil.cd0 / 8.0
             * (1.0 + 4.65 * mu**2) + drag * airspeed_m_s) / v.drivetrain.transmission_efficiency
    x = np.array([theta0, -1.5 * tilt, -tilt, power, math.radians(12.0)])
    if not heli.full:
        return x
    roll, flap = lateral_estimate(heli, power * v.drivetrain.transmission_efficiency / mr.omega_nominal_rad_s)
    return np.concatenate([x, [flap, roll]])


def lateral_estimate(heli: Helicopter, torque_N_m: float) -> tuple[float, float]:
    """Closed-form roll attitude and lateral disk tilt of steady flight, both in rad.

    The tail rotor balances the main-rotor torque ``Q`` with its side force (to the right)
    ``T_y = Q cos(tau) / l_tr`` (``l_tr`` its distance aft of the CG; cant and the small yaw
    terms neglected). The disk tilts to the left relative to the shaft by ``a`` so that the
    roll moments about the CG cancel: ``z_tr T_y - Q sin(tau) - (h W + K) a = 0`` (tail-rotor
    force ``z_tr`` above the CG; shaft-torque reaction through the forward shaft tilt
    ``tau``; rotor thrust ``W`` at the hub ``h`` above the CG and the hub moment ``K a`` of
    offset flap hinges, ``K = N e S_beta Omega^2 / 2``). The lateral force balance of the
    rotor thrust ``W (a - phi) = T_y`` then gives ``phi = a - T_y / W``: with the UH-60
    numbers ``phi`` is about ``-0.6 T_y/W`` (left side down; the bare ``-T_y/W`` corrected
    by the moment balance). ``a`` also starts the lateral cyclic (``theta1c ~ a`` for a
    flap frequency near 1/rev, positive ``theta1c`` tilting the disk to the left).
    """
    v = heli.vehicle
    mr, tr = v.main_rotor, v.tail_rotor
    weight = heli.mass_kg * GRAVITY_M_S2
    tau = mr.shaft_tilt_rad
    side = torque_N_m * math.cos(tau) / abs(tr.x_m)
    k_hub = 0.5 * mr.blade_count * mr.hinge_offset_m * mr.blade_first_mass_moment_kg_m * mr.omega_nominal_rad_s**2
    tilt = (tr.z_m * side - torque_N_m * math.sin(tau)) / (mr.hub_z_m * weight + k_hub)
    return tilt - side / weight, tilt


class _Evaluator:
    """Residuals of held flight for given unknowns (see module docstring)."""

    def __init__(self, heli: Helicopter, airspeed_m_s: float, altitude_m: float,
                 theta1c_rad: float, settle_windows: int, revolutions: int, turn_rate_rad_s: float = 0.0) -> None:
        self.heli = heli
        self.v, self.alt, self.t1c = airspeed_m_s, altitude_m, theta1c_rad
        self.turn = turn_rate_rad_s
        self.settle, self.revs = settle_windows, revolutions
        mr = heli.vehicle.main_rotor
        self.omega = mr.omega_nominal_rad_s
        self.period_s = 2.0 * math.pi / self.omega
        self.window_s = 0.2
        self.measure_windows = int(math.ceil(revolutions * self.period_s / self.window_s))
        self.weight = heli.mass_kg * GRAVITY_M_S2
        self.scale = np.array([self.weight, self.weight, self.weight * mr.radius_m,
                               heli.power_ref_W / self.omega, self.weight * mr.radius_m])
        if heli.full:
            self.scale = np.concatenate([self.scale, [self.weight, self.weight * mr.radius_m]])

    def controls(self, x: np.ndarray) -> np.ndarray:
        return np.array([x[0], x[4], x[5] if self.heli.full else self.t1c, x[1], x[3]])

    def params(self, x: np.ndarray) -> np.ndarray:
        hold = {"vx_m_s": self.v, "vz_m_s": 0.0, "theta_rad": x[2], "omega_rad_s": self.omega}
        if self.heli.full:
            hold["phi_rad"] = x[6]
            if self.turn:
                hold["turn_rate_rad_s"] = self.turn
        return self.heli.params(self.controls(x), altitude_m=self.alt, hold=hold)

    def __call__(self, state: DAEState, x: np.ndarray) -> tuple[np.ndarray, DAEState, dict[str, float]]:
        h = self.heli
        p = self.params(x)
        ig = h.integrator
        for _ in range(self.settle):
            state = ig.advance(state, self.window_s, p).state
        ts, outs = [], []
        for _ in range(self.measure_windows):
            r = ig.advance(state, self.window_s, p)
            state = r.state
            ts.append(r.t_s)
            outs.append(r.outputs)
        t = np.concatenate(ts)
        o = np.concatenate(outs)
        y = o[:, h.output_slices["y"]]
        d = o[:, h.output_slices["diagnostics"]]
        t1 = t[-1]
        t0 = t1 - self.revs * self.period_s
        grid = np.linspace(t0, t1, 16 * 64 * self.revs + 1)  # fine enough for trapezoids of 4/rev

        def mean(col: np.ndarray) -> float:
            return float(np.trapezoid(np.interp(grid, t, col), grid) / (t1 - t0))

        def rate(col: np.ndarray) -> float:
            return float((col[-1] - np.interp(t0, t, col)) / (t1 - t0))

        cols = h.diagnostics_dict(d)
        di = {k: mean(col) for k, col in cols.items()}
        v = h.vehicle
        res = [
            h.mass_kg * rate(y[:, 2]) - di["hold_force_x_N"],
            h.mass_kg * rate(y[:, 3]) - di["hold_force_z_N"],
            v.airframe.Iyy_kg_m2 * rate(y[:, 5]) - di["hold_moment_N_m"],
            v.main_rotor.rotor_polar_inertia_kg_m2 * rate(y[:, 6]) - di["hold_torque_N_m"],
            di["plane_moment_yaw_N_m"],
        ]
        if h.full:  # the free body's yaw, side force and roll (earth-axis rates: heading ~ 0)
            a = v.airframe
            res[4] = a.Izz_kg_m2 * rate(cols["yaw_rate_rad_s"]) - di["hold_moment_yaw_N_m"]
            res += [h.mass_kg * rate(cols["vy_m_s"]) - di["hold_force_y_N"],
                    a.Ixx_kg_m2 * rate(cols["roll_rate_rad_s"]) - di["hold_moment_roll_N_m"]]
        if h.full and self.turn:  # turning flight: the velocity's rates in axes that turn with it
            psi = cols["yaw_rad"]
            v_f = y[:, 2] * np.cos(psi) + cols["vy_m_s"] * np.sin(psi)
            v_l = -y[:, 2] * np.sin(psi) + cols["vy_m_s"] * np.cos(psi)
            res[0] = h.mass_kg * (rate(v_f) - self.turn * mean(v_l)) - di["hold_force_x_N"]
            res[5] = h.mass_kg * (rate(v_l) + self.turn * (mean(v_f) - self.v)) - di["hold_force_y_N"]
        res = np.array(res) / self.scale
        for i, n in enumerate(("x", "z", "vx", "vz", "theta", "q", "Omega")):
            di[f"mean_{n}"], di[f"end_{n}"] = mean(y[:, i]), float(y[-1, i])
        return res, state, di


def periodic_trim(heli: Helicopter, airspeed_m_s: float, altitude_m: float = 0.0, *,
                  theta1c_rad: float = 0.0, tol: float = 2e-5, max_iter: int = 16,
                  settle_windows: int | None = None, revolutions: int = 2,
                  guess: np.ndarray | None = None, verbose: bool = False,
                  turn_rate_rad_s: float = 0.0) -> PlantTrim:
    """Periodic trim in steady level flight (module docstring gives the method).

    Parameters
    ----------
    heli : the plant model (longitudinal or full configuration).
    airspeed_m_s : true airspeed (m/s), >= 0 (no wind).
    altitude_m : ISA altitude (m).
    theta1c_rad : lateral cyclic held fixed (rad; longitudinal only, a trim unknown in full).
    tol : convergence on ``max |residual|`` (scaled: forces over weight, moments over
        ``W R``, torque over the nominal torque). 2e-5 leaves a pitch acceleration below
        about 0.2 deg/s^2 in free flight.
    settle_windows, revolutions : 0.2 s windows flown before measuring and the whole
        revolutions averaged per evaluation; ``settle_windows=None``: 3 longitudinal, 5
        full (the roll and yaw holds need the extra 0.4 s to settle).
    guess : start of the unknowns (5,) or, full configuration, (7,) (module docstring);
        default :func:`initial_guess` (in a turn with the bank of the turn's kinematics,
        ``-atan(Omega_t V / g)``, added to its roll).
    turn_rate_rad_s : full configuration only: a steady level turn at this heading rate
        (rad/s, positive to the left) at zero sideslip (:mod:`rotorgym.plant.configuration`'s
        turning hold); the force residuals then take the velocity's rates in axes that turn
        with the flight path, ``m (d v_f/dt - Omega_t v_l) - F_f`` and ``m (d v_l/dt +
        Omega_t (v_f - V)) - F_l`` (``v_f``, ``v_l`` along and to the left of the heading), so
        zero residuals are zero mean hold loads in the steady turn. Not disk-cached. The
        returned state is turned to zero heading at the end, as in straight flight.

    Raises
    ------
    ValueError : invalid arguments, or no convergence in ``max_iter`` iterations.
    """
    if not (math.isfinite(airspeed_m_s) and airspeed_m_s >= 0):
        raise ValueError(f"airspeed_m_s must be finite and >= 0, got {airspeed_m_s!r}")
    if not (math.isfinite(altitude_m) and -500.0 <= altitude_m <= 6000.0):
        raise ValueError(f"altitude_m must be within [-500, 6000] m, got {altitude_m!r}")
    # an empty Jacobian bank: the trim then depends on its arguments only (not on what the
    # integrator flew before), so a trim from the disk cache equals a computed one
    heli.integrator.clear_jacobians()
    if not math.isfinite(turn_rate_rad_s) or (turn_rate_rad_s and not heli.full):
        raise ValueError(f"turn_rate_rad_s must be finite, and 0 unless the configuration is full, "
                         f"got {turn_rate_rad_s!r}")
    if settle_windows is None:
        settle_windows = 5 if heli.full else 3
    ev = _Evaluator(heli, airspeed_m_s, altitude_m, theta1c_rad, settle_windows, revolutions, turn_rate_rad_s)
    x = initial_guess(heli, airspeed_m_s, altitude_m) if guess is None else np.array(guess, float)
    if guess is None and turn_rate_rad_s:
        x[6] -= math.atan(turn_rate_rad_s * airspeed_m_s / GRAVITY_M_S2)
    n_x = 7 if heli.full else 5
    if x.shape != (n_x,) or not np.all(np.isfinite(x)):
        raise ValueError(f"guess must be a finite ({n_x},) vector for the {heli.configuration} configuration, "
                         f"got {guess!r}")
    mr = heli.vehicle
    rho = float(density_kg_m3(altitude_m))
    tip = mr.main_rotor.omega_nominal_rad_s * mr.main_rotor.radius_m
    ct = heli.mass_kg * GRAVITY_M_S2 / (rho * math.pi * mr.main_rotor.radius_m**2 * tip**2)
    state = heli.initial_guess_state(airspeed_m_s, x[2], altitude_m, ev.controls(x),
                                     momentum_inflow(ct, airspeed_m_s / tip, 0.0), 0.08,
                                     **({"roll_rad": x[6]} if heli.full else {}))
    # first evaluation with extra settling: the lag mode decays with about 0.8 s
    state = ev(state, x)[1]
    steps = np.array([math.radians(0.5), math.radians(0.5), math.radians(0.5), 5e4, math.radians(1.0)]
                     + [math.radians(0.5)] * (n_x - 5))
    # limit steps (nonlinear near stall and vortex ring): 2 deg, 300 kW, 3 deg of tail pitch
    lim = np.array([math.radians(2.0)] * 3 + [3e5, math.radians(3.0)] + [math.radians(2.0)] * (n_x - 5))

    def jacobian(state: DAEState, x: np.ndarray, active: np.ndarray) -> tuple[np.ndarray, np.ndarray, DAEState, dict]:
        # every column from the same start state, so transients cancel in the differences
        r0, end, d0 = ev(state, x)
        jac = np.zeros((active.size, active.size))
        for k, j in enumerate(active):
            xp = x.copy()
            xp[j] += steps[j]
            jac[:, k] = (ev(state, xp)[0][active] - r0[active]) / steps[j]
        return jac, r0, end, d0

    # Full configuration: first the longitudinal unknowns and residuals with the lateral
    # ones held at their closed-form start (the hold takes side force and roll moment), then
    # all seven: the closed-form lateral start is too rough for the 7 x 7 Newton.
    stages = [(np.arange(5), STAGE_TOL), (np.arange(n_x), tol)] if heli.full else [(np.arange(n_x), tol)]
    it = 0
    for active, stage_tol in stages:
        jac, r_all, state, diag = jacobian(state, x, active)
        r, k = r_all[active], 0
        while np.max(np.abs(r)) > stage_tol:
            if k >= max_iter:
                raise TrimNotConverged(f"trim did not converge at {airspeed_m_s} m/s: residual {r_all}")
            if k and k % 4 == 0:  # Broyden drifts on a noisy residual: refresh the Jacobian
                jac, r_all, state, diag = jacobian(state, x, active)
                r = r_all[active]
            dx = -np.linalg.solve(jac, r)
            dx *= min(1.0, float(np.min(lim[active] / np.maximum(np.abs(dx), 1e-300))))
            x_new = x.copy()
            x_new[active] += dx
            r_all, state, diag = ev(state, x_new)
            r_new = r_all[active]
            jac += np.outer(r_new - r - jac @ dx, dx) / float(dx @ dx)  # Broyden update
            x, r = x_new, r_new
            k += 1
            if verbose:
                print(f"trim {it + k}: x = {x}, |r| = {np.max(np.abs(r)):.2e}")
        it += k
    r = r_all
    y = np.array([diag[f"end_{n}"] for n in ("x", "z", "vx", "vz", "theta", "q", "Omega")])
    # The hold damps velocities, not positions, so the vehicle drifted a few metres while
    # trimming; move the periodic state back to x = 0 at the requested altitude (a
    # translation: only the density changes, by about 1e-4 per metre).
    idx = heli.system.coordinate_index
    if heli.full:  # and turn it so that it flies along earth x at y = 0 (the heading is free)
        y = _turn_to_zero_heading(heli, state, altitude_m)
    else:
        state.q[idx("fuselage.x")] -= y[0]
        state.q[idx("fuselage.z")] += altitude_m - y[1]
        y[0], y[1] = 0.0, altitude_m
    return PlantTrim(y, ev.controls(x), state, airspeed_m_s, altitude_m, r, it, diag,
                     heli.integrator.jacobian_bank)


def _turn_to_zero_heading(heli: Helicopter, state: DAEState, altitude_m: float) -> np.ndarray:
    """Move a full-configuration state to ``x = y = 0`` at ``altitude_m`` and turn it about
    the vertical so that its zero-sideslip flight path (``e_f`` of
    :mod:`rotorgym.plant.configuration`) is earth x (in place); returns its outputs ``y``
    (7,). The body heading is then ``phi theta`` (about 0.1-0.2 deg): the nose of a banked,
    pitched fuselage flying without sideslip points slightly off its path."""
    idx = heli.system.coordinate_index
    i_pos = [idx(f"fuselage.{c}") for c in "xyz"]
    i_quat = [idx(f"fuselage.p{k}") for k in range(4)]
    out = heli.system.functions["outputs"]
    p = heli.params(np.zeros(5), altitude_m=altitude_m)
    e_y = np.array(quaternion_matrix(ca.DM(state.q[i_quat])))[:, 1]
    psi = math.atan2(-e_y[0], e_y[1])
    c, s = math.cos(psi), math.sin(psi)
    turn = np.array([[c, s], [-s, c]])  # earth x-y components turned by -psi
    quat = heading_rotation(-psi)
    for vec in (state.qd, state.a, state.qdd):
        vec[i_pos[:2]] = turn @ vec[i_pos[:2]]
        vec[i_quat] = quat @ vec[i_quat]
    state.q[i_quat] = quat @ state.q[i_quat]
    state.q[i_pos] = [0.0, 0.0, altitude_m]
    return np.asarray(out(state.q, state.qd, state.qdd, state.lam, state.t_s, p, state.z)).ravel()[
        heli.output_slices["y"]]


def release(heli: Helicopter, trim: PlantTrim) -> np.ndarray:
    """Parameters of free flight (hold off) with the trim controls (n_p,)."""
    return heli.params(trim.u, altitude_m=trim.altitude_m)


__all__ = ["FULL_RESIDUAL_NAMES", "PlantTrim", "RESIDUAL_NAMES", "initial_guess", "lateral_estimate", "periodic_trim",
           "release"]

