"""The 6-DOF tracking task without a plant: observation layout, lateral reward, lateral limits.

Expected values come from the definitions in ``rotorgym.envs.task6``'s docstring: the error
block is the MPC's tracking error over S (position error along and across the reference's
nose, heading error wrapped), the reward the trapezoidal integral of ``||e||^2_S`` (exact for a
constant error: ``e^2 / s^2 T``), and the limits name the first row that crosses one. The
scales are :data:`rotorgym.mpc.tracking_cost.DEFAULT_STATE_SCALES` (10 m along track) and
``DEFAULT_LATERAL_SCALES`` (3 m across, 5 deg of heading).
"""

import numpy as np
import pytest

from rotorgym.envs.task import ACTION_HALF_RANGE
from rotorgym.envs.task6 import LateralLimits, TrackingTask6, observation_size6, reference_on_horizon6
from rotorgym.mpc.reference import TabulatedReference as TabulatedReference6
from rotorgym.mpc.reference import trim_hold as trim_hold6
from rotorgym.mpc.tracking_cost import DEFAULT_LATERAL_SCALES, TrackingWeights, wrap_angle
from rotorgym.reduced.conventions import IPHI, IPSI, IVY, IY, IZ, N_Y6

OMEGA = 27.0


def reference(duration_s=4.0, v=30.0, z=100.0, psi=0.0):
    """Straight flight at ``v`` on heading ``psi`` (the nose, and the track, at ``psi`` left of x)."""
    t = np.linspace(0.0, duration_s, 21)
    y = np.zeros((21, N_Y6))
    y[:, 0], y[:, IY] = v * t * np.cos(psi), v * t * np.sin(psi)
    y[:, 2], y[:, IVY] = v * np.cos(psi), v * np.sin(psi)
    y[:, 1], y[:, 6] = z, OMEGA
    y[:, IPSI] = psi
    u = np.tile([0.15, 0.1, 0.01, -0.02, 8e5], (21, 1))
    return TabulatedReference6(t, y, u)


def task(**kw):
    ref = kw.pop("reference", reference())
    lo, hi = np.array([-0.1, -0.3, -0.3, -0.3, 0.0]), np.array([0.4, 0.4, 0.3, 0.3, 2e6])
    return TrackingTask6(ref, lo, hi, OMEGA, **kw)


def test_observation_layout():
    centre = np.array([0.16, 0.1, 0.02, -0.02, 8.5e5])
    t = task(action_centre=centre)
    assert observation_size6(10) == 31 + 13 * 10 == t.observation_space().shape[0]
    np.testing.assert_array_equal(t.u_trim, centre)  # the plant's trim, not the reference's u[0]
    y = t.reference_at(1.0)[0].copy()
    y[IY] += 1.5  # half the 3 m lateral scale
    y[IPSI] += 2 * np.pi + 0.05  # one turn ahead plus 0.05 rad: on heading but for 0.05
    obs = t.observation(1.0, y, centre)
    assert obs.shape == (161,) and obs.dtype == np.float32
    assert obs[IY] == pytest.approx(0.5, rel=1e-6)
    assert obs[IPSI] == pytest.approx(0.05 / DEFAULT_LATERAL_SCALES[3], rel=1e-5)
    assert obs[0] == 0.0 and obs[IZ] == 0.0
    # trim block (10) then sin psi, cos psi, then the controls' deviation (zero at the centre)
    np.testing.assert_allclose(obs[13 + 10:13 + 12], [np.sin(y[IPSI]), np.cos(y[IPSI])], rtol=1e-6)
    np.testing.assert_array_equal(obs[25:30], 0.0)
    obs_u = t.observation(1.0, y, centre + ACTION_HALF_RANGE * 0.5)
    np.testing.assert_allclose(obs_u[25:30], 0.5, rtol=1e-6)
    # preview of x over 0.2 s at 30 m/s: 6 m over the 10 m scale
    assert obs[30] == pytest.approx(0.6, rel=1e-6)
    assert obs[-1] == pytest.approx(0.25)


def test_lateral_reward_is_the_integral_of_the_weighted_error():
    t = task()
    grid = np.linspace(0.0, 0.2, 11)
    y_ref = t.reference_at(grid)
    u = np.tile(t.u_trim, (11, 1))
    assert t.window_reward(grid, y_ref, u)[0] == pytest.approx(0.0, abs=1e-12)
    y = y_ref.copy()
    y[:, IY] += 3.0  # one scale: M_lat = 1 over 0.2 s
    y[:, IPHI] += 0.05  # one scale again
    y[:, IPSI] += 2 * np.pi  # wrapped: no heading error
    reward, track, rate = t.window_reward(grid, y, u)
    assert track == pytest.approx(0.4, rel=1e-12) and rate == 0.0 and reward == -track
    heavy = task(weights=TrackingWeights(lateral_scales=(1.5, 1.0, 0.05, 0.1, 0.1, 0.1)))
    assert heavy.window_reward(grid, y, u)[1] == pytest.approx(0.2 * (4.0 + 1.0), rel=1e-12)


def test_position_error_is_weighed_along_and_across_the_reference_nose():
    # Northbound (heading 90 deg, flying along +y): 3 m behind is a timing error, weighed at the
    # 10 m along-track scale, (3 / 10)^2 = 0.09 per second; 3 m east of the track is a track
    # error at the 3 m cross-track scale, 1 per second. Over 0.2 s: 0.018 and 0.2.
    t = task(reference=reference(psi=np.pi / 2))
    grid = np.linspace(0.0, 0.2, 11)
    y_ref = t.reference_at(grid)
    u = np.tile(t.u_trim, (11, 1))
    behind, beside = y_ref.copy(), y_ref.copy()
    behind[:, IY] -= 3.0
    beside[:, 0] += 3.0  # x is south of the track's left side: to the right of the nose
    assert t.window_reward(grid, behind, u)[1] == pytest.approx(0.018, rel=1e-12)
    assert t.window_reward(grid, beside, u)[1] == pytest.approx(0.2, rel=1e-12)
    obs = t.observation(0.0, beside[0], t.u_trim)
    assert obs[0] == pytest.approx(0.0, abs=1e-6) and obs[IY] == pytest.approx(-1.0, rel=1e-6)  # right: -y
    # lost along the track (70 m behind) is within the 200 m along-track limit, 70 m beside is off track
    behind[5:, IY] -= 67.0
    beside[5:, 0] += 67.0
    assert t.termination(behind, y_ref, 1.0) is None
    assert t.termination(beside, y_ref, 1.0) == "off_track"


def test_the_task_reads_the_same_on_every_heading_and_place():
    # A rotation about the vertical and a shift of the whole situation (reference and vehicle,
    # no wind) change nothing the agent sees or earns: the observation and reward are those of
    # the same maneuver flown northward from elsewhere.
    psi0, shift = 1.1, np.array([250.0, -40.0])
    base, turned = task(reference=reference(psi=0.0)), task(reference=reference(psi=psi0))
    grid = 0.6 + np.linspace(0.0, 0.2, 11)
    rng = np.random.default_rng(5)
    y = base.reference_at(grid) + rng.normal(0.0, 0.5, (11, N_Y6))
    c, s = np.cos(psi0), np.sin(psi0)
    y_turned = y.copy()
    y_turned[:, 0], y_turned[:, IY] = c * y[:, 0] - s * y[:, IY] + shift[0], s * y[:, 0] + c * y[:, IY] + shift[1]
    y_turned[:, 2], y_turned[:, IVY] = c * y[:, 2] - s * y[:, IVY], s * y[:, 2] + c * y[:, IVY]
    y_turned[:, IPSI] = y[:, IPSI] + psi0
    ref_turned = turned.reference_at(grid)
    ref_turned[:, [0, IY]] += shift
    u = np.tile(base.u_trim, (11, 1)) + rng.normal(0.0, 0.01, (11, 5))
    assert turned.window_reward(grid, y_turned, u, ref_turned)[0] == pytest.approx(
        base.window_reward(grid, y, u)[0], rel=1e-12)
    # the observation: the reference and its preview shifted too (positions enter only as differences)
    refs = base.reference_at(0.8 + base._observation_times_s)
    refs_turned = turned.reference_at(0.8 + turned._observation_times_s)
    refs_turned[:, [0, IY]] += shift
    obs, obs_turned = base.observation_from(0.8, y[-1], u[-1], refs), turned.observation_from(0.8, y_turned[-1], u[-1],
                                                                                              refs_turned)
    head = slice(13 + 10, 13 + 12)  # sin psi, cos psi: the one place the absolute heading shows
    keep = np.ones(obs.size, bool)
    keep[head] = False
    np.testing.assert_allclose(obs_turned[keep], obs[keep], rtol=1e-5, atol=1e-5)


def test_lateral_limits_name_the_first_crossing():
    t = task()
    grid = np.linspace(0.0, 0.2, 11)
    y_ref = t.reference_at(grid)
    assert t.termination(y_ref, y_ref, 1.0) is None
    for row, value, reason in ((IPHI, np.radians(61.0), "attitude"), (IY, 61.0, "off_track"),
                               (IPSI, np.radians(46.0), "heading")):
        y = y_ref.copy()
        y[5:, row] += value
        assert t.termination(y, y_ref, 1.0) == reason
    y = y_ref.copy()
    y[3:, IPSI] += np.radians(50.0)  # heading lost at row 3 ...
    y[6:, IZ] = -1.0  # ... before the ground at row 6
    assert t.termination(y, y_ref, 1.0) == "heading"
    y[2:, IZ] = -1.0  # the ground first
    assert t.termination(y, y_ref, 1.0) == "ground_contact"
    assert t.termination(y_ref, y_ref, 4.0) == "load_factor"  # the 2-D limits hold in 6-DOF
    y = y_ref.copy()
    y[:, IPSI] += 2 * np.pi  # a full turn ahead is on heading
    assert t.termination(y, y_ref, 1.0) is None


def test_bad_weights_limits_and_references():
    with pytest.raises(ValueError, match="weights.lateral_scales"):
        TrackingWeights(lateral_scales=(1.0, 2.0))
    with pytest.raises(ValueError, match="weights.lateral_scales"):
        TrackingWeights(lateral_scales=(1.0, 2.0, 3.0, -1.0, 1.0, 1.0))
    with pytest.raises(ValueError, match="lateral_limits.max_lateral_error_m"):
        LateralLimits(max_lateral_error_m=0.0)
    with pytest.raises(ValueError, match="13 states"):
        task(reference=type("R", (), {"y": np.zeros((3, 7)), "u": np.zeros((3, 5)), "duration_s": 1.0})())
    with pytest.raises(ValueError, match="times_s"):
        TabulatedReference6(np.array([0.0, 0.0]), np.zeros((2, 13)), np.zeros((2, 5)))


def test_reference_continues_past_its_end_and_wraps():
    ref = reference()
    y = ref.y.copy()
    y[:, IVY] = 2.0
    ref = TabulatedReference6(ref.times_s, y, ref.u)
    late = reference_on_horizon6(ref, [4.0, 5.0])
    assert late[1, 0] - late[0, 0] == pytest.approx(30.0) and late[1, IY] - late[0, IY] == pytest.approx(2.0)
    np.testing.assert_allclose(wrap_angle([np.pi, -np.pi, 3 * np.pi / 2]), [np.pi, np.pi, -np.pi / 2])
    hold = trim_hold6(type("T", (), {"y": y[0], "u": ref.u[0], "airspeed_m_s": 30.0, "altitude_m": 100.0})(), 10.0)
    assert hold.y_at(10.0)[0, 0] == pytest.approx(300.0) and hold.y_at(10.0)[0, IY] == pytest.approx(20.0)


def test_step_references_are_two_reference_evaluations_in_one(check_step_references):
    # the env reads the window's reference and the next observation's in one pass
    check_step_references(task(reference=reference(psi=0.4), action_centre=np.array([0.16, 0.1, 0.0, -0.02, 8e5])))
