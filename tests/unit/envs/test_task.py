"""The tracking task without any plant: actions, observation, reward, termination.

Expected values come from the task's definitions (``rotorgym.envs.task`` docstring): the reward
of a window is minus the trapezoidal integral of ``||y - y*||^2_S`` plus the exact integral of
``||udot||^2_R`` for piecewise-linear controls; the termination penalty is the rate times the
maneuver time left.
"""

import numpy as np
import pytest

from rotorgym.envs.task import ACTION_HALF_RANGE, OBS_LIMIT, TerminationLimits, TrackingTask, observation_size
from rotorgym.mpc.reference import TabulatedReference
from rotorgym.mpc.tracking_cost import TrackingWeights

OMEGA = 27.0


def level_reference(duration_s=4.0, v=30.0, z=100.0):
    t = np.linspace(0.0, duration_s, 21)
    y = np.zeros((21, 7))
    y[:, 0], y[:, 1], y[:, 2], y[:, 6] = v * t, z, v, OMEGA
    u = np.tile([0.15, 0.1, 0.0, -0.02, 8e5], (21, 1))
    return TabulatedReference(t, y, u)


def task(**kw):
    ref = kw.pop("reference", level_reference())
    lo, hi = np.array([-0.1, -0.3, -0.3, -0.3, 0.0]), np.array([0.4, 0.4, 0.3, 0.3, 2e6])
    return TrackingTask(ref, lo, hi, OMEGA, **kw)


def test_shapes_and_derived_quantities():
    t = task()
    assert t.action_shape == (5,) and t.n_steps == 20 and t.duration_s == 4.0
    assert t.observation_space().shape == (observation_size(10),)
    p = task(action_mode="profile", profile_nodes=2)
    assert p.action_shape == (10,) and p.action_space().shape == (10,) and p.action_nodes == 2
    np.testing.assert_array_equal(t.u_trim, t.reference.u[0])
    with pytest.raises(ValueError, match="action_mode"):
        task(action_mode="bang")


def test_actions_round_trip_clip_and_reject_bad_input():
    t = task(action_mode="profile", profile_nodes=2)
    nodes = t.u_trim + np.array([[0.01, 0.0, 0.0, 0.02, 1e5], [0.02, 0.0, 0.0, -0.01, -1e5]])
    u, clipped = t.controls(t.encode_action(nodes))
    assert not clipped
    np.testing.assert_allclose((u - nodes) / ACTION_HALF_RANGE, 0.0, atol=1e-7)  # float32 resolution
    u, clipped = t.controls(np.full(10, 3.0, np.float32))
    assert clipped and np.all(u <= t.control_max)
    np.testing.assert_array_equal(u[0], np.minimum(t.u_trim + ACTION_HALF_RANGE, t.control_max))
    assert np.all(np.abs(t.encode_action(np.tile(t.u_trim + 10 * ACTION_HALF_RANGE, (2, 1)))) == 1.0)
    with pytest.raises(ValueError, match="u_nodes"):
        t.encode_action(t.u_trim)
    with pytest.raises(ValueError, match="shape"):
        t.controls(np.zeros(5))
    with pytest.raises(ValueError, match="NaN"):
        t.controls(np.full(10, np.nan))


def test_observation_layout():
    t = task(preview_nodes=2, preview_s=1.0)
    y = t.reference_at(1.0)[0] + np.array([1.0, -0.5, 0.2, 0.1, 0.01, 0.02, -0.1])
    u = t.u_trim + 0.5 * ACTION_HALF_RANGE
    obs = t.observation(1.0, y, u)
    s = np.asarray(t.weights.state_scales)
    np.testing.assert_allclose(obs[:7], (y - t.reference_at(1.0)[0]) / s, rtol=1e-6)
    np.testing.assert_allclose(obs[13:18], 0.5, rtol=1e-6)
    # the preview: 30 m/s for 0.5 and 1.0 s ahead, over the 10 m along-track scale
    np.testing.assert_allclose(obs[18:32:7], [1.5, 3.0], rtol=1e-6)
    assert obs[-1] == pytest.approx(0.25)
    far = t.observation(1.0, y + 1e6, u)
    assert far.max() == OBS_LIMIT and far.dtype == np.float32


def test_window_reward_is_minus_the_tracking_cost():
    """Constant 2 m height error (scale 2 m) over 0.2 s: 0.2; a collective ramp of 0.5 rad/s
    (scale 0.5 rad/s) over 0.2 s: 0.2."""
    t = task(weights=TrackingWeights())
    grid = np.linspace(0.0, 0.2, 11)
    y = t.reference_at(grid)
    y[:, 1] += 2.0
    u = np.tile(t.u_trim, (11, 1))
    u[:, 0] += np.linspace(0.0, 0.1, 11)
    reward, track, rate = t.window_reward(grid, y, u)
    assert track == pytest.approx(0.2, rel=1e-12) and rate == pytest.approx(0.2, rel=1e-12)
    assert reward == pytest.approx(-0.4, rel=1e-12)


@pytest.mark.parametrize("change, load, reason", [
    ({1: -200.0}, 1.0, "ground_contact"),
    ({6: 0.5 * OMEGA}, 1.0, "rotor_speed"),
    ({4: np.radians(60.0)}, 1.0, "attitude"),
    ({}, 4.0, "load_factor"),
    ({1: 100.0}, 1.0, "off_track"),
    ({}, 1.0, None),
])
def test_termination_names_the_limit(change, load, reason):
    t = task(limits=TerminationLimits())
    grid = np.linspace(0.0, 0.2, 3)
    y_ref = t.reference_at(grid)
    y = y_ref.copy()
    for col, delta in change.items():
        y[-1, col] += delta
    assert t.termination(y, y_ref, load) == reason


def test_termination_penalty_is_the_rate_times_the_time_left():
    t = task(termination_penalty_per_s=50.0)
    assert t.termination_penalty(1.0) == pytest.approx(150.0)
    assert t.termination_penalty(10.0) == 0.0


def test_with_reference_switches_only_the_reference():
    t = task(action_mode="profile", profile_nodes=2)
    other = level_reference(duration_s=8.0, v=40.0)
    t2 = t.with_reference(other)
    assert t2.reference is other and t2.n_steps == 40 and t2.action_shape == t.action_shape
    np.testing.assert_array_equal(t2.u_trim, other.u[0])


def test_window_termination_is_the_row_by_row_check():
    """The vectorized screen names the same limit at the same row as :meth:`check` applied
    row after row (random windows crossing each limit, alone and together)."""
    limits = TerminationLimits()
    omega = 27.0
    rng = np.random.default_rng(7)
    for trial in range(300):
        y = np.tile([100.0, 50.0, 30.0, 0.0, 0.05, 0.0, omega], (21, 1)) + rng.normal(0.0, 0.01, (21, 7))
        y_ref = y + rng.normal(0.0, 0.01, (21, 7))
        for _ in range(rng.integers(0, 3)):
            row, kind = rng.integers(0, 21), rng.integers(0, 5)
            if kind == 0:
                y[row:, 1] = -1.0  # below ground
            elif kind == 1:
                y[row:, 6] = omega * rng.choice([0.8, 1.2])
            elif kind == 2:
                y[row:, 4] = rng.choice([-1.0, 1.0])
            elif kind == 3:
                y_ref[row:, 0] += rng.choice([-250.0, 250.0])
            else:
                y_ref[row:, 1] += rng.choice([-70.0, 70.0])
        lf = float(rng.choice([1.0, 1.0, 4.0]))
        expected = next((r for r in (limits.check(y[k], y_ref[k], lf, omega) for k in range(21)) if r), None)
        assert limits.first_crossed(y, y_ref, lf, omega) == expected, trial


def test_step_references_are_two_reference_evaluations_in_one(check_step_references):
    # the env reads the window's reference and the next observation's in one pass: the same
    # numbers as evaluating them apart, also past the maneuver's end
    ref = level_reference()
    wavy = ref.y.copy()
    wavy[:, 1] += 3.0 * np.sin(ref.times_s)  # not linear in t: the interpolation's every branch
    t = task(reference=TabulatedReference(ref.times_s, wavy, ref.u))
    check_step_references(t)
