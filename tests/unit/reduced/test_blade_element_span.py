"""The reference model's blade-element rotor over the lifting span x0..B, against quadrature.

Expected values are not closed-form numbers copied from the code: each test integrates the
blade-element definitions numerically (Gauss-Legendre in ``x``, uniform in azimuth) and
compares them with the closed forms of :mod:`rotorgym.reduced.reference_model`:

* thrust ``C_T = sigma a / 2 avg_psi int_x0^B (theta(x) u_T^2 - lambda u_T) dx`` with
  ``u_T = x + mu sin psi`` and ``theta(x) = theta_root + theta_tw x`` (Johnson, *Helicopter
  Theory*, sec. 5.4);
* flapping: the flap equation of a centrally hinged blade, ``beta'' + beta = gamma/2
  int_x0^B x (theta u_T^2 - u_P u_T) dx`` with ``u_P = lambda + x beta' + mu beta cos psi``,
  is satisfied by ``beta = beta0 - a1 cos psi - b1 sin psi`` up to higher harmonics: the mean
  of the aerodynamic moment is ``beta0`` and its first harmonics vanish;
* the full-span case ``x0 = 0, B = 1`` gives the textbook forms the model used before.

Numbers of the lifting span: root cutout 1.063 m of 8.178 m (about 0.13 R, CR-166309) and
the tip-loss factor 0.97 of the vehicle file (the plant's lifting line uses the same).
"""

import math

import numpy as np
import pytest

from rotorgym.reduced.reference_model import (
    flapping_coning_and_lateral,
    main_rotor_span,
    rotor_bet,
    span_integrals,
)
from rotorgym.vehicle import load_vehicle

X0 = 1.063 / 8.178
B = 0.97
SIGMA, A = 0.0821, 5.73


def _span_quadrature(x0: float, b: float, n: int = 24) -> tuple[np.ndarray, np.ndarray]:
    t, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (b - x0) * t + 0.5 * (b + x0), 0.5 * (b - x0) * w


def test_span_integrals_and_vehicle_span():
    j = span_integrals(X0, B)
    x, w = _span_quadrature(X0, B)
    assert j == pytest.approx([float(np.sum(w * x ** (n - 1))) for n in range(1, 6)], rel=1e-12)
    assert span_integrals() == pytest.approx([1.0, 1 / 2, 1 / 3, 1 / 4, 1 / 5], rel=1e-15)
    x0, tip_b, tw = main_rotor_span(load_vehicle())
    assert (x0, tip_b) == pytest.approx((X0, B), rel=1e-12)
    # -13 deg between root cutout and tip, as the plant's built-in twist
    assert tw * (1.0 - x0) == pytest.approx(math.radians(-13.0), rel=1e-12)
    with pytest.raises(ValueError):
        span_integrals(0.5, 0.4)


@pytest.mark.parametrize("mu", [0.0, 0.14, 0.3])
def test_thrust_is_the_blade_element_integral(mu):
    theta_root, tw = 0.25, math.radians(-13.0) / (1.0 - X0)
    ct, lam, _ = rotor_bet(theta_root, tw, mu, 0.01, SIGMA, A, 8, X0, B)
    ct, lam = float(ct), float(lam)
    x, w = _span_quadrature(X0, B)
    psi = np.linspace(0.0, 2.0 * math.pi, 256, endpoint=False)
    u_t = x[None, :] + mu * np.sin(psi)[:, None]
    integrand = (theta_root + tw * x[None, :]) * u_t**2 - lam * u_t
    expected = 0.5 * SIGMA * A * float(np.mean(integrand @ w))
    assert ct == pytest.approx(expected, rel=1e-10)
    # and the momentum balance holds at that inflow (the model smooths the root by 1e-8, a
    # relative 1e-8 / (2 lambda^2) ~ 1e-5 in hover)
    assert lam - 0.01 == pytest.approx(ct / (2.0 * math.sqrt(mu**2 + lam**2)), rel=1e-4)


def test_full_span_recovers_the_textbook_thrust():
    theta_root, tw, mu, lam = 0.2, -0.2269, 0.2, 0.05
    ct, lam_s, _ = rotor_bet(theta_root, tw, mu, 0.0, SIGMA, A, 8)
    lam_s = float(lam_s)
    textbook = 0.5 * SIGMA * A * (theta_root * (1 / 3 + mu**2 / 2) + tw * (1 + mu**2) / 4 - lam_s / 2)
    assert float(ct) == pytest.approx(textbook, rel=1e-12)
    beta0, b1 = flapping_coning_and_lateral(theta_root, tw, mu, lam, 8.1)
    assert beta0 == pytest.approx(8.1 * (theta_root * (1 + mu**2) / 8 + tw * (0.1 + mu**2 / 12) - lam / 6), rel=1e-12)
    assert b1 == pytest.approx(4 / 3 * mu * beta0 / (1 + mu**2 / 2), rel=1e-12)


@pytest.mark.parametrize("mu", [0.05, 0.14, 0.3])
def test_flapping_satisfies_the_harmonic_balance(mu):
    """beta0, a1 (the model's blow-back, module docstring) and b1 make the flap equation's
    mean and first harmonics balance over the lifting span x0..B."""
    gamma, theta_root, lam = 8.1, 0.25, 0.03
    tw = math.radians(-13.0) / (1.0 - X0)
    j = span_integrals(X0, B)
    a1 = mu * (2 * theta_root * j[2] + 2 * tw * j[3] - lam * j[1]) / (j[3] - 0.25 * mu**2 * j[1])
    beta0, b1 = flapping_coning_and_lateral(theta_root, tw, mu, lam, gamma, X0, B)
    psi = np.linspace(0.0, 2.0 * math.pi, 512, endpoint=False)[:, None]
    x, w = _span_quadrature(X0, B)
    beta = beta0 - a1 * np.cos(psi) - b1 * np.sin(psi)
    dbeta = a1 * np.sin(psi) - b1 * np.cos(psi)
    u_t = x + mu * np.sin(psi)
    u_p = lam + x * dbeta + mu * beta * np.cos(psi)
    moment = 0.5 * gamma * ((x * ((theta_root + tw * x) * u_t**2 - u_p * u_t)) @ w)
    assert float(np.mean(moment)) == pytest.approx(beta0, rel=1e-9)
    scale = abs(beta0)
    assert abs(float(np.mean(moment * np.cos(psi[:, 0])))) < 1e-10 * scale
    assert abs(float(np.mean(moment * np.sin(psi[:, 0])))) < 1e-10 * scale


@pytest.mark.parametrize("airspeed_m_s", [15.0, 30.87, 50.0])
def test_trim_lateral_cyclic_cancels_the_flapping_of_the_thrust_pitch(airspeed_m_s):
    """The trim's lateral cyclic zeroes the lateral flapping b1 of the pitch that makes the
    trim's thrust. That pitch is recovered here from the trim's own C_T, lambda and mu by
    inverting the span-integrated thrust (linear in theta_root), so it includes whatever
    the model adds to the control (the blade's elastic twist, about -1.8 deg): a lateral
    cyclic computed from the bare control pitch would be off by about 0.3 deg at 60 kt."""
    from rotorgym.reduced import ReducedModel
    from rotorgym.reduced.trim import trim_level_flight

    model = ReducedModel()
    tr = trim_level_flight(model, airspeed_m_s, 100.0)
    d = tr.diagnostics
    x0, b, tw = main_rotor_span(model.vehicle)
    j = span_integrals(x0, b)
    mu, lam = d["mu"], d["lambda"]
    a_l = model.section.lift_slope_per_rad
    sigma = model.vehicle.main_rotor.solidity
    # C_T = sigma a / 2 [theta_root (J3 + mu^2 J1 / 2) + tw (J4 + mu^2 J2 / 2) - lambda J2]
    theta_root = ((2.0 * d["ct"] / (sigma * a_l) + lam * j[1] - tw * (j[3] + 0.5 * mu**2 * j[1]))
                  / (j[2] + 0.5 * mu**2 * j[0]))
    _, b1 = flapping_coning_and_lateral(theta_root, tw, mu, lam, d["gamma"], x0, b)
    assert tr.u[2] == pytest.approx(-b1, rel=1e-9, abs=1e-12)
