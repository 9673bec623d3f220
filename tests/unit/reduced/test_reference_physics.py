"""Reference model against momentum theory, blade element theory and trim physics."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rotorgym.reduced import ReducedModel
from rotorgym.reduced.reference_model import inflow_residual, rotor_bet
from rotorgym.reduced.trim import KT_TO_M_S, trim, trim_level_flight, trim_sweep
from rotorgym.vehicle.atmosphere import GRAVITY_M_S2, density_kg_m3


@pytest.fixture(scope="module")
def hover(model):
    return trim(model, 0.0, altitude_m=0.0)


@pytest.mark.parametrize("airframe", ["uniform_downwash", "wake"])
def test_hover_vertical_force_balance(airframe):
    """Main-rotor thrust (along the tip-path plane normal), the canted tail rotor's lift and
    the airframe's vertical force balance the weight (16,000 lb case): within 0.5 %, computed
    from the separate forces here. With the wake airframe the fuselage carries the download
    of the rotor wake: 3-5 % of the weight (the plant's wake model, rotorgym.plant.airframe_aero:
    about 4 %), which the main rotor carries in addition; without it the tail's cant lift takes
    a few percent off the main rotor's share."""
    model = ReducedModel(airframe=airframe)
    hover = trim(model, 0.0, altitude_m=0.0)
    v = model.vehicle
    d = hover.diagnostics
    th = hover.y[4]
    # TPP normal (sin d, cos d) in body axes, rotated by the pitch attitude theta
    tpp_vertical = math.cos(th - d["tpp_tilt_rad"])
    airframe_vertical = d["airframe_fx_N"] * math.sin(th) + d["airframe_fz_N"] * math.cos(th)
    lift = d["thrust_N"] * tpp_vertical + d["thrust_tail_N"] * math.sin(v.tail_rotor.cant_rad) + airframe_vertical
    weight = v.airframe.mass_kg * GRAVITY_M_S2
    assert lift == pytest.approx(weight, rel=5e-3)
    if airframe == "wake":
        assert 0.03 < -airframe_vertical / weight < 0.05
        assert 1.0 < d["thrust_N"] / weight < 1.05
    else:
        assert abs(airframe_vertical) < 1e-3 * weight
        assert 0.97 < d["thrust_N"] / weight < 1.0


def test_hover_induced_velocity_is_momentum_theory(model, hover):
    """v_i = sqrt(T / (2 rho A)) (ideal momentum theory) within 2 %."""
    d = hover.diagnostics
    mr = model.vehicle.main_rotor
    rho = float(density_kg_m3(0.0))
    v_mt = math.sqrt(d["thrust_N"] / (2 * rho * mr.disk_area_m2))
    v_i = d["lambda_i"] * mr.omega_nominal_rad_s * mr.radius_m
    assert v_i == pytest.approx(v_mt, rel=0.02)
    # vehicle-data.md hand calculation at 16,000 lb: ideal induced velocity 11.8 m/s
    assert v_mt == pytest.approx(11.8, rel=0.03)


def test_hover_figure_of_merit(model, hover):
    """FM = T^1.5 / sqrt(2 rho A) / P between 0.6 and 0.8 (typical of a well-designed rotor)."""
    d = hover.diagnostics
    rho = float(density_kg_m3(0.0))
    ideal = d["thrust_N"] ** 1.5 / math.sqrt(2 * rho * model.vehicle.main_rotor.disk_area_m2)
    fm = ideal / d["power_main_W"]
    assert 0.6 < fm < 0.8


def test_trim_sweep_power_bucket(model):
    """Level-flight power has its minimum between 50 and 90 kt (the power bucket)."""
    speeds_kt = np.arange(0.0, 151.0, 5.0)
    sweep = trim_sweep(model, speeds_kt * KT_TO_M_S, altitude_m=0.0)
    power = np.array([t.power_W for t in sweep])
    assert 50.0 <= speeds_kt[np.argmin(power)] <= 90.0
    # bucket shape: hover and 150 kt both above the minimum by a clear margin
    assert power[0] > 1.3 * power.min() and power[-1] > 1.3 * power.min()
    # forward cyclic (theta1s < 0 tilts the disk forward) grows with speed
    cyclic = np.array([t.u[3] for t in sweep])
    assert np.all(np.diff(cyclic[2:]) < 0)
    # nose-down attitude grows at high speed
    pitch = np.array([t.y[4] for t in sweep])
    assert np.all(np.diff(pitch[speeds_kt >= 60]) < 0)


@pytest.mark.parametrize("mu", [0.0, 0.015, 0.1, 0.3])
@pytest.mark.parametrize("mu_z", [-0.01, 0.0, 0.005, 0.03])
def test_inflow_newton_solves_momentum_balance_at_negative_thrust(mu, mu_z):
    """A rotor at negative pitch (a tail rotor with negative pedal) near hover: Newton's method
    started on the positive branch diverged there; from the axial-flow solution on the
    thrust's branch it converges. Tail-rotor numbers: solidity 0.188, a = 5.73, -9 deg."""
    args = (math.radians(-9.0), 0.0, mu, mu_z, 0.188, 5.73)
    ct, lam, _ = rotor_bet(*args, newton_iterations=8)
    assert abs(float(inflow_residual(*args, lam))) < 1e-12
    assert float(ct) < 0


@pytest.mark.parametrize("mu", [0.0, 0.1, 0.25, 0.4])
@pytest.mark.parametrize("mu_z", [-0.01, 0.0, 0.03, 0.08])
def test_inflow_newton_solves_momentum_balance(model, mu, mu_z):
    mr = model.vehicle.main_rotor
    args = (0.18 - 0.75 * mr.twist_rad, mr.twist_rad, mu, mu_z, mr.solidity, 5.73)
    ct, lam, _ = rotor_bet(*args, newton_iterations=8)
    assert abs(float(inflow_residual(*args, lam))) < 1e-12
    assert float(ct) > 0


def test_high_speed_inflow_tends_to_glauert(model):
    """For mu >> lambda: lambda_i -> C_T / (2 mu) (Glauert high-speed limit)."""
    mr = model.vehicle.main_rotor
    ct, lam, lam_i = rotor_bet(0.15, mr.twist_rad, 0.35, 0.0, mr.solidity, 5.73, 8)
    # the momentum balance (smoothed by a 1e-8 term under the root, far below mu^2)
    assert float(lam_i) == pytest.approx(float(ct) / (2 * math.sqrt(0.35**2 + float(lam) ** 2)), rel=1e-6)
    assert float(lam_i) == pytest.approx(float(ct) / (2 * 0.35), rel=0.01)


def test_climb_needs_more_power(model):
    level = trim(model, 30.0)
    climb = trim(model, 30.0, flight_path_angle_rad=math.radians(5.0), guess=level)
    w = model.vehicle.airframe.mass_kg * GRAVITY_M_S2
    # Extra power close to W * climb rate (induced power falls slightly in climb).
    extra = climb.power_W - level.power_W
    climb_power = w * 30.0 * math.sin(math.radians(5.0)) / model.vehicle.drivetrain.transmission_efficiency
    assert extra == pytest.approx(climb_power, rel=0.15)


def test_trim_holds_under_solve_ivp(model):
    """Integrating the reference model from trim with trim controls stays in trim:
    velocity drift < 0.1 m/s over 10 s."""
    tr = trim_level_flight(model, 60.0 * KT_TO_M_S, altitude_m=100.0)
    sol = solve_ivp(lambda t, y: model.ydot(y, tr.u), (0.0, 10.0), tr.y, method="RK45",
                    rtol=1e-10, atol=1e-10, dense_output=False)
    assert sol.success
    drift = np.abs(sol.y[2:4, -1] - tr.y[2:4]).max()
    assert drift < 0.1


def test_trim_input_errors(model):
    with pytest.raises(ValueError, match="airspeed_m_s"):
        trim(model, -1.0)
    with pytest.raises(ValueError, match="altitude_m"):
        trim(model, 10.0, altitude_m=float("nan"))
    with pytest.raises(ValueError, match="p"):
        trim(model, 10.0, p=np.zeros(3))


def test_wake_airframe_trims_with_the_plants_pitch_up_as_the_wake_leaves_the_tail():
    """With the plant's airframe in its rotor wake the reference model trims like the plant
    through the speeds where the wake leaves the stabilator (measured on the comprehensive
    plant, sea level: attitude 3.7 / 5.6 / 3.8 deg and longitudinal cyclic -3.4 / -5.0 / -4.0
    deg at 40 / 50 / 60 kt): the attitude peaks near 50 kt and the cyclic moves back aft after
    it, the UH-60's low-speed pitch-up (the reason its stabilator is scheduled; Prouty,
    Helicopter Performance, Stability, and Control, ch. 8). The uniform-downwash airframe has
    neither: its cyclic moves forward monotonically."""
    speeds = np.array([40.0, 50.0, 60.0]) * KT_TO_M_S
    wake = trim_sweep(ReducedModel(airframe="wake"), speeds, altitude_m=0.0)
    pitch = [t.y[4] for t in wake]
    cyclic = [t.u[3] for t in wake]
    assert pitch[1] > pitch[0] + math.radians(1.0) and pitch[1] > pitch[2] + math.radians(1.0)
    assert cyclic[2] > cyclic[1]
    simple = trim_sweep(ReducedModel(airframe="uniform_downwash"), speeds, altitude_m=0.0)
    assert np.all(np.diff([t.u[3] for t in simple]) < 0)
