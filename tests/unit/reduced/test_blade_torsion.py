"""Quasi-static blade torsion of the reduced model (rotorgym.reduced.blade_torsion).

Hand numbers (UH-60A-class vehicle file): ``I_theta = m_b r_g^2 = 116.5 x 0.11^2 = 1.40965 kg
m^2``; ``omega_0^2 = (4.3^2 - 1) 27^2 = 12750.2 s^-2``; modal stiffness ``I_g (omega_0^2 +
Omega^2) = (8/15) 1.40965 x 13479.2 = 10133.8 N m``; ``x_e = 0.381 / 8.178 = 0.04659``,
``x_0 = 1.063 / 8.178 = 0.1300``, ``B = 0.97``; tip Mach ``220.81 / 340.29 = 0.6489``.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import quad

from rotorgym.reduced.blade_torsion import elastic_cyclic, elastic_twist, torsion_coefficients
from rotorgym.vehicle import load_vehicle

VEHICLE = load_vehicle()
MR = VEHICLE.main_rotor
OMEGA, RHO, A_SOUND = 27.0, 1.225, 340.294
XE, X0, B = MR.hinge_offset_m / MR.radius_m, MR.root_cutout_m / MR.radius_m, MR.tip_loss_factor
TWIST = MR.twist_rad / (1.0 - X0)
I_THETA = MR.blade_mass_kg * MR.blade_structure.torsion_radius_of_gyration_m**2
W0_SQ = (MR.blade_frequency_targets_per_rev.torsion_1**2 - 1.0) * MR.omega_nominal_rad_s**2


def psi(x: float) -> float:
    s = (x - XE) / (1.0 - XE)
    return s * (2.0 - s)


@pytest.fixture(scope="module")
def coeffs():
    return torsion_coefficients(VEHICLE)


def test_hover_twist_is_the_hand_closed_form(coeffs):
    """Hover, sea level, 10 deg at 0.75 R (root pitch 10 - 0.75 (-13 deg / 0.87) = 21.21 deg).

    Section moment: ``Q_m = 1/2 rho (Omega R)^2 c^2 R cm0 int_x0^1 x^2 psi / sqrt(1 - M_t^2
    x^2) dx = 0.5 x 1.225 x 220.81^2 x 0.527^2 x 8.178 x (-0.01) x 0.34938 = -236.97 N m``,
    tip twist ``-236.97 / 10133.8 = -0.02338 rad = -1.340 deg`` (the exact ``1/beta``; the
    module's six-term series is 0.05 % low here). Propeller: ``G_1 = int x psi ds = 0.42831``,
    ``Q_p = -Omega^2 I_theta (theta_root 2/3 + theta_tw G_1) = -729 x 1.40965 x (0.37013 x
    2/3 - 0.26079 x 0.42831) = -138.78 N m``, tip ``-0.785 deg``. Thrust weight ``psi_T =
    int_x0^B x^2 psi dx / J_3 = 0.26749 / 0.30349 = 0.88137``: collective change ``(-1.340 -
    0.785) x 0.88137 = -1.872 deg``.
    """
    theta_root = math.radians(10.0) - 0.75 * TWIST
    k_modal = 8.0 / 15.0 * I_THETA * (W0_SQ + OMEGA**2)
    assert k_modal == pytest.approx(10133.8, rel=1e-4)
    m_tip = OMEGA * MR.radius_m / A_SOUND
    integral = quad(lambda x: x * x * psi(x) / math.sqrt(1.0 - (m_tip * x) ** 2), X0, 1.0)[0]
    assert integral == pytest.approx(0.34938, rel=1e-4)
    q_m = 0.5 * RHO * (OMEGA * MR.radius_m) ** 2 * MR.chord_m**2 * MR.radius_m * VEHICLE.airfoil.cm0 * integral
    assert q_m == pytest.approx(-236.97, rel=1e-4)
    g1 = quad(lambda x: x * psi(x), XE, 1.0)[0] / (1.0 - XE)
    q_p = -OMEGA**2 * I_THETA * (theta_root * 2.0 / 3.0 + TWIST * g1)
    assert q_p == pytest.approx(-138.78, rel=1e-4)
    psi_t = quad(lambda x: x * x * psi(x), X0, B)[0] / ((B**3 - X0**3) / 3.0)
    assert psi_t == pytest.approx(0.88137, rel=1e-4)

    out = elastic_twist(theta_root, TWIST, 0.0, OMEGA, RHO, coeffs)
    assert out["moment_tip_rad"] == pytest.approx(q_m / k_modal, rel=0.001)  # series truncation
    assert out["propeller_tip_rad"] == pytest.approx(q_p / k_modal, rel=1e-9)
    assert out["thrust_weight"] == pytest.approx(psi_t, rel=1e-9)
    assert math.degrees(out["collective_rad"]) == pytest.approx(-1.872, abs=0.005)


def test_propeller_only_limits():
    """cm0 = 0 leaves the propeller moment: ``q = -Omega^2 (theta_root G_0 + theta_tw G_1) /
    ((8/15)(omega_0^2 + Omega^2))``; a uniform pitch theta (no twist) at nominal rotor speed
    gives ``-(15/8)(2/3) theta / 4.3^2 = -0.06760 theta``; Omega -> infinity twists the blade
    flat in the mode's sense, ``int (theta + q psi) psi ds = 0``, ``q = -1.25 theta``; at
    Omega -> 0 nothing is left."""
    c = torsion_coefficients(VEHICLE, cm0=0.0)
    theta = 0.2
    assert elastic_twist(theta, 0.0, 0.1, OMEGA, RHO, c)["tip_rad"] == pytest.approx(-1.25 * theta / 4.3**2, rel=1e-9)
    assert -1.25 * theta / 4.3**2 == pytest.approx(-0.06760 * theta, rel=1e-4)
    assert elastic_twist(theta, 0.0, 0.1, 1e5 * OMEGA, RHO, c)["tip_rad"] == pytest.approx(-1.25 * theta, rel=1e-6)
    assert elastic_twist(theta, 0.0, 0.1, 1e-6, RHO, c)["tip_rad"] == pytest.approx(0.0, abs=1e-12)
    g1 = quad(lambda x: x * psi(x), XE, 1.0)[0] / (1.0 - XE)
    big = elastic_twist(0.3, TWIST, 0.0, 1e5 * OMEGA, RHO, c)["tip_rad"]
    assert big == pytest.approx(-(0.3 * 2.0 / 3.0 + TWIST * g1) * 15.0 / 8.0, rel=1e-6)


@pytest.mark.parametrize("mu", [0.1, 0.25, 0.35])
def test_forward_flight_moment_is_the_azimuth_mean(coeffs, mu):
    """The series in ``mu^2`` and ``M_tip^2`` against a 2D quadrature of the airfoil data's
    ``cm0 / sqrt(1 - M^2)`` at ``M = M_tip (x + mu sin psi)`` times ``(x + mu sin psi)^2``
    (the six-term Mach series is low on the advancing tip: within 1 % up to mu = 0.35)."""
    m_tip = OMEGA * MR.radius_m / A_SOUND
    az = np.linspace(0.0, 2.0 * np.pi, 721)[:-1]

    def mean_q(x: float) -> float:
        u = x + mu * np.sin(az)
        return float(np.mean(u * u / np.sqrt(1.0 - (m_tip * u) ** 2)))

    integral = quad(lambda x: mean_q(x) * psi(x), X0, 1.0, limit=200)[0]
    q_m = 0.5 * RHO * (OMEGA * MR.radius_m) ** 2 * MR.chord_m**2 * MR.radius_m * VEHICLE.airfoil.cm0 * integral
    k_modal = 8.0 / 15.0 * I_THETA * (W0_SQ + OMEGA**2)
    tip = elastic_twist(0.0, 0.0, mu, OMEGA, RHO, coeffs)["moment_tip_rad"]
    assert tip == pytest.approx(q_m / k_modal, rel=0.01)
    assert abs(tip) < abs(q_m / k_modal)  # truncated series of positive terms


def test_collective_change_keeps_the_bet_thrust(coeffs):
    """The BET thrust's pitch term ``int_x0^B (x^2 + mu^2/2) theta dx`` with the twist
    distribution ``q psi(x)`` equals that of the uniform collective change ``q psi_T``."""
    mu = 0.2
    out = elastic_twist(0.35, TWIST, mu, OMEGA, RHO, coeffs)
    q = out["tip_rad"]
    distributed = quad(lambda x: (x * x + 0.5 * mu * mu) * q * psi(x), X0, B)[0]
    uniform = out["collective_rad"] * quad(lambda x: x * x + 0.5 * mu * mu, X0, B)[0]
    assert distributed == pytest.approx(uniform, rel=1e-9)


def test_symbolic_rotor_speed_and_advance_ratio(coeffs):
    """CasADi expressions in, derivatives as finite differences; more rotor speed twists the
    blade more (dynamic pressure and propeller moment grow faster than omega_0^2 + Omega^2)."""
    th, om, mu, rho = (ca.SX.sym(n) for n in ("th", "om", "mu", "rho"))
    dth = elastic_twist(th, TWIST, mu, om, rho, coeffs)["collective_rad"]
    f = ca.Function("f", [th, om, mu, rho], [dth, ca.gradient(dth, ca.vertcat(th, om, mu, rho))])
    x = np.array([0.35, OMEGA, 0.15, 1.1])
    val, grad = f(*x)
    num = lambda z: float(elastic_twist(z[0], TWIST, z[2], z[1], z[3], coeffs)["collective_rad"])  # noqa: E731
    assert float(val) == pytest.approx(num(x), rel=1e-12)
    for i, h in enumerate((1e-6, 1e-4, 1e-6, 1e-6)):
        e = np.zeros(4)
        e[i] = h
        assert float(grad[i]) == pytest.approx((num(x + e) - num(x - e)) / (2 * h), rel=1e-5)
    assert float(grad[1]) < 0.0  # more rotor speed, more nose-down twist
    assert float(grad[0]) == pytest.approx(-1.25 * 0.8772 / 4.3**2, rel=0.02)  # propeller: -1.25 psi_T / nu^2


def test_rigid_blade_gives_no_torsion():
    """No blade structure: no torsion (None); a stiff blade (1000 x the elastic stiffness,
    torsion frequency sqrt(1 + 1000 (4.3^2 - 1)) = 132/rev) twists 1000 times less."""
    assert torsion_coefficients(VEHICLE.replace(main_rotor={"blade_structure": None})) is None
    nu = math.sqrt(1.0 + 1e3 * (4.3**2 - 1.0))
    stiff = VEHICLE.replace(main_rotor={"blade_frequency_targets_per_rev": {"torsion_1": nu}})
    soft = elastic_twist(0.35, TWIST, 0.1, OMEGA, RHO, torsion_coefficients(VEHICLE))["collective_rad"]
    hard = elastic_twist(0.35, TWIST, 0.1, OMEGA, RHO, torsion_coefficients(stiff))["collective_rad"]
    assert hard == pytest.approx(soft * (4.3**2) / nu**2, rel=1e-9)
    assert abs(math.degrees(hard)) < 0.003


def test_reference_model_trim_collective_rises_by_the_twist():
    """In trim the elastic twist leaves thrust, inflow and power as they were: the BET sees the
    same effective root pitch, so the trim collective rises by exactly ``-Delta theta`` (at
    the elastic trim's own pitch; about 1.9 deg in hover)."""
    from rotorgym.reduced import ReducedModel
    from rotorgym.reduced.trim import trim_level_flight

    rigid = ReducedModel(vehicle=VEHICLE.replace(main_rotor={"blade_structure": None}))
    elastic = ReducedModel(vehicle=VEHICLE)
    for speed in (0.0, 30.0):
        r, e = trim_level_flight(rigid, speed, 0.0), trim_level_flight(elastic, speed, 0.0)
        assert e.power_W == pytest.approx(r.power_W, rel=1e-6)
        dth = e.diagnostics["torsion_collective_rad"]
        assert e.u[0] - r.u[0] == pytest.approx(-dth, rel=1e-5)
        assert math.degrees(-dth) == pytest.approx(1.85, abs=0.1)


@pytest.mark.parametrize("mu", [0.1, 0.25, 0.35])
def test_cyclic_twist_is_the_sine_part_of_the_section_moment(coeffs, mu):
    """``q_1s = Q_1s / (I_g omega_0^2)`` with ``Q_1s = 2 <Q(psi) sin psi>`` from a 2D quadrature
    of the airfoil data's ``cm0 (x + mu sin psi)^2 / sqrt(1 - M^2)`` (at 1/rev the mode's
    inertia cancels the propeller stiffness ``Omega^2``); the six-term Mach series is low on
    the advancing tip (9 % at its M = 0.88 for mu = 0.35), which weighs more in the sine part
    than in the mean: within 2 % up to mu = 0.35, and below. The advancing blade twists
    further nose down (cm0 < 0), an equivalent forward cyclic, and the sign follows mu."""
    m_tip = OMEGA * MR.radius_m / A_SOUND
    az = np.linspace(0.0, 2.0 * np.pi, 721)[:-1]

    def sine_q(x: float) -> float:
        u = x + mu * np.sin(az)
        return float(2.0 * np.mean(u * u / np.sqrt(1.0 - (m_tip * u) ** 2) * np.sin(az)))

    integral = quad(lambda x: sine_q(x) * psi(x), X0, 1.0, limit=200)[0]
    q_1s = 0.5 * RHO * (OMEGA * MR.radius_m) ** 2 * MR.chord_m**2 * MR.radius_m * VEHICLE.airfoil.cm0 * integral
    expected = q_1s / (8.0 / 15.0 * I_THETA * W0_SQ)
    out = elastic_cyclic(0.0, mu, OMEGA, RHO, coeffs)
    assert out["tip_1s_rad"] == pytest.approx(expected, rel=0.02)
    assert expected < out["tip_1s_rad"] < 0.0  # truncated series of positive terms
    assert elastic_cyclic(0.0, -mu, OMEGA, RHO, coeffs)["tip_1s_rad"] == pytest.approx(-out["tip_1s_rad"], rel=1e-12)
    psi_f = quad(lambda x: x**3 * psi(x), X0, B)[0] / ((B**4 - X0**4) / 4.0)
    assert out["cyclic_rad"] == pytest.approx(out["tip_1s_rad"] * psi_f, rel=1e-9)


def test_cyclic_propeller_limit():
    """cm0 = 0, or hover: only the propeller moment of the cyclic pitch, ``q_1s = -Omega^2
    I_theta (2/3) theta_1s / ((8/15) I_theta omega_0^2) = -1.25 theta_1s / (4.3^2 - 1)`` at the
    nominal rotor speed: the blade gives back 7 % of the cyclic."""
    c = torsion_coefficients(VEHICLE, cm0=0.0)
    theta1s = math.radians(-4.0)
    expected = -1.25 * theta1s / (4.3**2 - 1.0)
    assert elastic_cyclic(theta1s, 0.2, OMEGA, RHO, c)["tip_1s_rad"] == pytest.approx(expected, rel=1e-9)
    assert elastic_cyclic(theta1s, 0.0, OMEGA, RHO, torsion_coefficients(VEHICLE))["tip_1s_rad"] == pytest.approx(
        expected, rel=1e-9)
    assert elastic_cyclic(0.0, 0.0, OMEGA, RHO, c)["tip_1s_rad"] == 0.0


def test_reference_model_takes_the_cyclic_twist_only_when_asked():
    from rotorgym.reduced import ReducedModel
    from rotorgym.reduced.trim import trim_level_flight

    default = ReducedModel()
    cyclic = ReducedModel(blade_torsion="collective_and_cyclic")
    tr = trim_level_flight(cyclic, airspeed_m_s=50.0, altitude_m=0.0)
    assert default.diagnostic(tr.y, tr.u)["torsion_cyclic_rad"] == 0.0
    d = cyclic.diagnostic(tr.y, tr.u)
    # the trim's advance ratio in the swashplate plane is within a few 1e-3 of the NFP's
    expected = elastic_cyclic(tr.u[3], d["mu"], tr.y[6], 1.225, torsion_coefficients(VEHICLE))["cyclic_rad"]
    assert d["torsion_cyclic_rad"] == pytest.approx(expected, rel=0.02)
    assert math.degrees(d["torsion_cyclic_rad"]) < -0.3  # forward: the plant's trim needs less forward cyclic
