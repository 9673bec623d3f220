"""Airframe loads of the reference model: the paper's kind, or the plant's in the rotor wake.

:func:`airframe_loads` (``ReducedModel(airframe="wake")``) has the same aerodynamics as the
comprehensive plant's airframe (``rotorgym.plant.airframe_aero``,
whose module notes give the sources), written for flight in the vertical plane (no sideslip,
no roll or yaw rate), so that the airframe contributes no plant-model defect of its own: only
the induced velocity differs, the reference model's uniform momentum inflow against the plant's
Pitt-Peters state. ``tests/unit/reduced/test_airframe_cross_check.py`` checks the two against
each other. The two packages may not import each other (DESIGN.md), hence the second copy of
these few formulas, kept to the plant's form term by term:

* fuselage: drag area between zero and 90 deg incidence, lift and Munk-type pitching moment at
  the CG, in the local velocity including the rotor's downwash at the CG;
* stabilator: attached lift slope blended into flat-plate normal force past stall
  (``C_L = (1 - s) a sin(a) cos(a) + s C_Nmax sin(a) cos(a)``, ``s`` a tanh blend at the stall
  angle), profile and induced drag, dynamic-pressure ratio, in the rotor's wake;
* fin at zero sideslip: profile drag only (no lift);
* rotor wake: a skewed cylinder of the rotor radius leaving the disk along the transport
  velocity (free stream plus induced flow), immersion of a point smoothed over the shear-layer
  width, induced velocity ``k v_i`` growing from ``v_i`` at the disk to ``2 v_i`` far
  downstream (``k = 1 + t / sqrt(t^2 + R^2)`` at distance ``t`` along the wake).

:func:`uniform_downwash_airframe_loads` (the default, ``airframe="uniform_downwash"``) is the
simpler airframe of the paper's kind of reference model: the fuselage without downwash, an
attached-flow stabilator (lift ``a/2 sin 2(alpha + i)``, no stall, no drag) in the uniform
downwash ``downwash_factor v_i`` at every speed, no fin. What each does to the figures:
``README.md`` and ``benchmarks/tracking.py --airframe``.

Axes: body x forward, z up; pitch moment positive nose up. Velocities are of the airframe
relative to the air (m/s); ``v_induced`` is the rotor's induced velocity, positive down
through the disk.
"""

from __future__ import annotations

import math

import casadi as ca

from rotorgym.vehicle.vehicle import LiftingSurface, Vehicle

EPS_M_S = 1e-3  # velocity regularisation (m/s), the plant's
WAKE_EDGE_FRACTION = 0.1  # wake shear-layer width over R, the plant's assumption


def _smooth_max(a, b, width: float):  # noqa: ANN001, ANN202
    return 0.5 * (a + b + ca.sqrt((a - b) ** 2 + width * width))


def wake_at(point_x_m: float, point_z_m: float, hub_x_m: float, hub_z_m: float, u_hub, w_hub,  # noqa: ANN001
            v_induced, vehicle: Vehicle) -> tuple:
    """Immersion (0-1) and development factor ``k`` of the main-rotor wake at a body point.

    Parameters
    ----------
    point_x_m, point_z_m, hub_x_m, hub_z_m : body positions relative to the CG (m).
    u_hub, w_hub : hub velocity relative to the air, body x and z (m/s).
    v_induced : rotor induced velocity (m/s, positive down through the disk).

    Returns
    -------
    (immersion, k, n_x, n_z): the induced air velocity at the point is ``-immersion k v_i n``
    with ``n = (n_x, n_z)`` the shaft axis (up, tilted forward by the shaft tilt).
    """
    mr = vehicle.main_rotor
    n_x, n_z = math.sin(mr.shaft_tilt_rad), math.cos(mr.shaft_tilt_rad)
    radius, width = mr.radius_m, WAKE_EDGE_FRACTION * mr.radius_m
    uw_x, uw_z = -u_hub - v_induced * n_x, -w_hub - v_induced * n_z
    norm = ca.sqrt(uw_x * uw_x + uw_z * uw_z + EPS_M_S**2)
    ew_x, ew_z = uw_x / norm, uw_z / norm
    e_n = -(ew_x * n_x + ew_z * n_z)  # cos(skew): > 0 when the wake leaves downwards
    rel_x, rel_z = point_x_m - hub_x_m, point_z_m - hub_z_m
    # a floor keeps t finite when the wake runs in the disk plane (the point is then far out)
    t = -(rel_x * n_x + rel_z * n_z) / _smooth_max(e_n, 0.005, 0.005)
    d_x, d_z = rel_x - t * ew_x, rel_z - t * ew_z
    d_norm = ca.sqrt(d_x * d_x + d_z * d_z + EPS_M_S**2)
    immersion = 0.5 * (1.0 - ca.tanh((d_norm - radius) / width))
    k = 1.0 + t / ca.sqrt(t * t + radius * radius)
    return immersion, k, n_x, n_z


def fuselage_loads(u, w, rho, vehicle: Vehicle) -> tuple:  # noqa: ANN001
    """Fuselage force (body x, z; N) and pitch moment (nose up, N m) at the CG for the local
    velocity ``(u, w)`` relative to the air (m/s): drag area between zero and 90 deg
    incidence, written without atan2 (smooth at V = 0), lift and Munk-type moment."""
    fus = vehicle.fuselage
    v = ca.sqrt(u * u + w * w + EPS_M_S**2)
    drag_v = -0.5 * rho * (fus.drag_area_m2 * u * u + fus.vertical_drag_area_m2 * w * w) / v
    lift_v = 0.5 * rho * fus.lift_area_slope_m2_per_rad * (-w * u) / v  # x V^2 sin a cos a / V
    return drag_v * u - lift_v * w, drag_v * w + lift_v * u, -0.5 * rho * fus.pitching_moment_volume_m3 * u * w


def surface_loads(u, w_n, rho, s: LiftingSurface) -> tuple:  # noqa: ANN001
    """Chordwise and normal force (N) of a lifting surface for velocity components ``u`` along
    its chord (forward) and ``w_n`` along its normal (m/s), relative to the local air."""
    v = ca.sqrt(u * u + w_n * w_n + EPS_M_S**2)
    s0, c0 = -w_n / v, u / v
    ci, si = math.cos(s.incidence_rad), math.sin(s.incidence_rad)
    sa, ca_ = s0 * ci + c0 * si, c0 * ci - s0 * si
    blend = 0.5 * (1.0 + ca.tanh((ca.sqrt(sa * sa + 1e-6) - math.sin(s.stall_aoa_rad)) / 0.03))
    cl_att = s.lift_slope_per_rad * sa * ca_
    cl = (1.0 - blend) * cl_att + blend * s.cn_max * sa * ca_
    cd = s.cd0 + (1.0 - blend) * cl_att**2 / (math.pi * s.oswald_factor * s.aspect_ratio) \
        + blend * s.cn_max * sa * sa
    qs_v = 0.5 * rho * s.dynamic_pressure_ratio * s.area_m2 * v  # q S / V: unit vectors carry 1/V
    return qs_v * (-cl * w_n - cd * u), qs_v * (cl * u - cd * w_n)


def airframe_loads(ub, wb, q, rho, v_induced, vehicle: Vehicle, cg_x_offset_m=0.0) -> dict:  # noqa: ANN001
    """Airframe force and pitch moment at the CG (CasADi expressions).

    Parameters
    ----------
    ub, wb : CG velocity relative to the air, body x (forward) and z (up) (m/s).
    q : pitch rate (rad/s, nose up). rho : air density (kg/m^3).
    v_induced : main-rotor induced velocity (m/s, positive down through the disk).
    vehicle : vehicle data; cg_x_offset_m : forward CG shift (m; every x position moves aft).

    Returns
    -------
    dict: ``fx_N``, ``fz_N`` (body axes), ``moment_Nm`` (nose up), and the stabilator's
    ``stabilator_immersion`` (0-1, a diagnostic).
    """
    stab, fin, mr = vehicle.horizontal_stabilator, vehicle.vertical_fin, vehicle.main_rotor
    hub_x, hub_z = mr.hub_x_m - cg_x_offset_m, mr.hub_z_m
    u_hub, w_hub = ub - q * hub_z, wb + q * hub_x

    def local(x_m: float, z_m: float) -> tuple:  # noqa: ANN202 - velocity relative to the local air
        immersion, k, n_x, n_z = wake_at(x_m, z_m, hub_x, hub_z, u_hub, w_hub, v_induced, vehicle)
        down = immersion * k * v_induced
        return ub - q * z_m + down * n_x, wb + q * x_m + down * n_z, immersion

    # fuselage, in the downwash at the CG
    u_f, w_f, _ = local(0.0, 0.0)
    fx_f, fz_f, m_f = fuselage_loads(u_f, w_f, rho, vehicle)
    # stabilator (chord x, normal z)
    stab_x = stab.x_m - cg_x_offset_m
    u_s, w_s, immersion_s = local(stab_x, stab.z_m)
    fx_s, fz_s = surface_loads(u_s, w_s, rho, stab)
    # fin at zero sideslip (chord x, normal y): the normal velocity is zero, so drag only
    fin_x = fin.x_m - cg_x_offset_m
    u_fin, _, _ = local(fin_x, fin.z_m)
    fx_fin, _ = surface_loads(u_fin, 0.0 * u_fin, rho, fin)
    moment = m_f + stab_x * fz_s - stab.z_m * fx_s - fin.z_m * fx_fin
    return {"fx_N": fx_f + fx_s + fx_fin, "fz_N": fz_f + fz_s, "moment_Nm": moment,
            "stabilator_immersion": immersion_s}


def uniform_downwash_airframe_loads(ub, wb, q, rho, v_induced, vehicle: Vehicle,  # noqa: ANN001
                                    cg_x_offset_m=0.0) -> dict:
    """The simpler airframe (module notes); arguments and result as :func:`airframe_loads`
    (the stabilator is always in the downwash: immersion 1)."""
    stab = vehicle.horizontal_stabilator
    fx_f, fz_f, m_f = fuselage_loads(ub, wb, rho, vehicle)  # no downwash on the fuselage
    stab_x = stab.x_m - cg_x_offset_m
    a_s = ub - q * stab.z_m
    b_s = wb + q * stab_x + stab.downwash_factor * v_induced
    vs2 = a_s * a_s + b_s * b_s + EPS_M_S**2
    c2i, s2i = math.cos(2.0 * stab.incidence_rad), math.sin(2.0 * stab.incidence_rad)
    v2_sin2a = (-2.0 * b_s * a_s) * c2i + (a_s * a_s - b_s * b_s) * s2i  # V^2 sin 2(alpha + i)
    lift_s = 0.5 * rho * stab.area_m2 * 0.5 * stab.lift_slope_per_rad * v2_sin2a / ca.sqrt(vs2)
    fx_s, fz_s = lift_s * (-b_s), lift_s * a_s
    return {"fx_N": fx_f + fx_s, "fz_N": fz_f + fz_s, "moment_Nm": m_f + stab_x * fz_s - stab.z_m * fx_s,
            "stabilator_immersion": 1.0 + 0.0 * ub}


# name -> loads function, for ReducedModel(airframe=...) and reference_terms
AIRFRAME_LOADS = {"uniform_downwash": uniform_downwash_airframe_loads, "wake": airframe_loads}
AIRFRAMES: tuple[str, ...] = tuple(AIRFRAME_LOADS)
