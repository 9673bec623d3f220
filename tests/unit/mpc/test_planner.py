"""Planning: constraints met, dynamics reproduced, minimum time real, failures raised."""

import dataclasses

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rotorgym.mpc import LIBRARY, Cost, Planner, PlanningError, obstacle_avoidance
from rotorgym.mpc.planner import VIOLATION_TOLERANCE
from rotorgym.mpc.quantities import obstacle_profile_numeric
from rotorgym.reduced.trim import KT_TO_M_S, trim_level_flight

# Scales of the constraint rows (rotorgym.mpc.quantities.QUANTITY_SCALES): a 1e-6 scaled
# tolerance is 1e-6 times these in SI.
TOL_LOAD, TOL_POWER_W, TOL_YAW_NM, TOL_Z_M = 0.5e-6, 0.5, 1e-2, 1e-5


def check_constraints(model, ref):
    """Every constraint of the plan, recomputed from the trajectory with numpy, not the NLP."""
    spec, veh = ref.spec, model.vehicle
    lim, vl = spec.limits, veh.limits
    y, u, t = ref.y, ref.u, ref.times_s
    diag = [model.diagnostic(y[k], u[k]) for k in range(len(t))]
    load = np.array([d["load_factor"] for d in diag])
    assert load.min() >= vl.load_factor_min - TOL_LOAD
    assert load.max() <= vl.load_factor_max + TOL_LOAD
    power_max = veh.drivetrain.power_limit_W
    assert max(d["power_required_W"] for d in diag) <= power_max + TOL_POWER_W
    assert u[:, 4].max() <= power_max + TOL_POWER_W and u[:, 4].min() >= -TOL_POWER_W
    assert max(abs(d["yaw_moment_Nm"]) for d in diag) <= lim.yaw_moment_Nm + TOL_YAW_NM
    om = veh.main_rotor.omega_nominal_rad_s
    assert y[:, 6].min() >= vl.rotor_speed_min_fraction * om - 1e-6
    assert y[:, 6].max() <= vl.rotor_speed_max_fraction * om + 1e-6
    assert np.abs(y[:, 4]).max() <= vl.pitch_max_rad + 1e-7
    assert y[:, 1].min() >= lim.altitude_m[0] - TOL_Z_M and y[:, 1].max() <= lim.altitude_m[1] + TOL_Z_M
    assert y[:, 0].min() >= lim.x_m[0] - 1e-4 and y[:, 0].max() <= lim.x_m[1] + 1e-4
    assert np.abs(u[:, 3]).max() <= vl.cyclic_max_rad + 1e-7
    rates = np.diff(u, axis=0) / np.diff(t)[:, None]
    assert np.abs(rates[:, 0]).max() <= lim.collective_rate_rad_s * (1 + 1e-6)
    assert np.abs(rates[:, 1]).max() <= lim.tail_rate_rad_s * (1 + 1e-6)
    assert np.abs(rates[:, 3]).max() <= lim.cyclic_rate_rad_s * (1 + 1e-6)
    assert np.abs(rates[:, 4]).max() <= lim.power_rate_W_s * (1 + 1e-6)
    # Boundary conditions: start and end in the requested trims (x free at the end).
    start = trim_level_flight(model, spec.initial.airspeed_m_s, spec.initial.altitude_m)
    end = trim_level_flight(model, spec.final.airspeed_m_s, spec.final.altitude_m)
    np.testing.assert_allclose(y[0], start.y, atol=1e-9)
    np.testing.assert_allclose(y[-1, 1:], end.y[1:], atol=1e-8)
    np.testing.assert_allclose(u[-1, [0, 1, 3, 4]], end.u[[0, 1, 3, 4]], rtol=1e-9, atol=1e-9)
    assert spec.final.x_m[0] - 1e-4 <= y[-1, 0] <= spec.final.x_m[1] + 1e-4
    if spec.obstacle is not None:
        o = spec.obstacle
        geometry = (o.distance_m, o.distance_m + o.width_m, o.ramp_m, o.height_m, spec.initial.altitude_m)
        z_min = np.array([obstacle_profile_numeric(x, geometry) for x in y[:, 0]])
        assert np.all(y[:, 1] >= z_min - TOL_Z_M)
        assert y[-1, 0] >= o.distance_m + o.width_m  # the obstacle was passed
    assert ref.stats["max_constraint_violation"] <= VIOLATION_TOLERANCE


def test_obstacle_avoidance_meets_every_constraint(model, obstacle_plan):
    check_constraints(model, obstacle_plan)


def test_obstacle_is_cleared_between_nodes(obstacle_plan):
    spec = obstacle_plan.spec
    top = spec.initial.altitude_m + spec.obstacle.height_m
    t = np.linspace(0.0, obstacle_plan.duration_s, 4000)
    y = obstacle_plan.y_at(t)
    over = (y[:, 0] >= spec.obstacle.distance_m) & (y[:, 0] <= spec.obstacle.distance_m + spec.obstacle.width_m)
    assert over.sum() > 10  # the path does pass the obstacle
    # The clearance profile equals the obstacle top over the whole top; between nodes the
    # cubic interpolant may sag by its O(h^4) error only.
    assert y[over, 1].min() >= top - 1e-3


def test_reintegration_reproduces_planned_states(model, obstacle_plan):
    ref = obstacle_plan
    sol = solve_ivp(lambda t, y: model.ydot(y, ref.u_at(t)), (0.0, ref.duration_s), ref.y[0],
                    t_eval=ref.times_s, rtol=1e-9, atol=1e-9,
                    max_step=ref.duration_s / (len(ref.times_s) - 1))
    assert sol.success
    err = np.abs(sol.y.T - ref.y).max(axis=0)
    state_range = np.ptp(ref.y, axis=0)
    assert np.all(err <= 0.01 * state_range), err / state_range


def test_minimum_time_is_shorter_than_a_feasible_slower_trajectory(model, planner, obstacle_plan):
    # A feasible trajectory of the same maneuver that is not time-optimal: the smoothest one
    # (minimum control-rate effort) flown over the initial guess's duration, 2 x distance / speed.
    base = obstacle_plan.spec
    t_slow = base.duration_guess_s
    slow_spec = dataclasses.replace(base, cost=Cost(kind="control_effort"), duration_s=(t_slow, t_slow))
    slow = planner.plan(slow_spec)
    check_constraints(model, slow)
    assert slow.duration_s == pytest.approx(t_slow)
    assert obstacle_plan.duration_s < 0.9 * t_slow


def test_minimum_time_beats_trim_cruise_bound(obstacle_plan):
    # Any trajectory must at least fly to the far edge of the obstacle top; flying there at
    # the vx upper bound gives a hard lower bound on T.
    spec = obstacle_plan.spec
    lower = (spec.obstacle.distance_m + spec.obstacle.width_m) / spec.limits.vx_m_s[1]
    assert obstacle_plan.duration_s > lower


# quick_stop, the costliest of them, runs with the slow tests; obstacle_avoidance has its own tests
@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n == "quick_stop" else n
                                  for n in sorted(set(LIBRARY) - {"obstacle_avoidance"})])
def test_library_maneuvers_plan_within_constraints(model, planner, name):
    ref = planner.plan(LIBRARY[name]())
    check_constraints(model, ref)
    assert ref.stats["status"] == "Solve_Succeeded"


def test_threads_plan_the_same_bits(model):
    """The blocks are independent: evaluating them on two threads changes no bit of the plan."""
    one, two = Planner(model, threads=1), Planner(model, threads=2)
    a, b = one.plan(LIBRARY["bob_up"]()), two.plan(LIBRARY["bob_up"]())
    assert two.threads == 2 and a.stats["iterations"] == b.stats["iterations"]
    assert a.y.tobytes() == b.y.tobytes() and a.u.tobytes() == b.u.tobytes()
    with pytest.raises(ValueError, match="threads"):
        Planner(model, threads=0)


def test_failed_solve_raises_planning_error(model):
    tight = Planner(model, ipopt_options={"max_iter": 3})
    with pytest.raises(PlanningError) as info:
        tight.plan(obstacle_avoidance())
    assert info.value.status == "Maximum_Iterations_Exceeded"
    assert info.value.iterations == 3


def test_bad_weights_raise(planner):
    with pytest.raises(ValueError, match="p must"):
        planner.plan(obstacle_avoidance(), p=np.zeros(3))
    with pytest.raises(ValueError, match="spec"):
        planner.plan({"name": "obstacle_avoidance"})


def test_new_weights_reuse_the_built_solver(model, planner, obstacle_plan):
    n_cached = len(planner._cache)
    p = model.p0.copy()
    # A nonzero output bias on the vertical network: a small constant extra vertical
    # acceleration of 0.05 m/s^2 (downward is negative) changes the plan, not the solver.
    p[model.net.slices()[1]][-1] = -0.05
    ref = planner.plan(obstacle_avoidance(), p=p)
    assert len(planner._cache) == n_cached
    assert ref.duration_s != pytest.approx(obstacle_plan.duration_s, rel=1e-6)


@pytest.mark.slow
def test_grid_refinement_changes_final_time_by_under_one_percent(planner, obstacle_plan):
    fine = planner.plan(obstacle_avoidance(n_intervals=120))
    assert abs(fine.duration_s - obstacle_plan.duration_s) < 0.01 * fine.duration_s


@pytest.mark.slow
def test_shorter_fixed_time_is_infeasible(planner, obstacle_plan):
    # Local minimality of T*: with the duration fixed 3 % below it, no feasible trajectory.
    t = 0.97 * obstacle_plan.duration_s
    spec = dataclasses.replace(obstacle_plan.spec, cost=Cost(kind="control_effort"), duration_s=(t, t),
                               duration_guess_s=t)
    with pytest.raises(PlanningError):
        planner.plan(spec, guess=obstacle_plan)


def test_default_obstacle_condition():
    spec = obstacle_avoidance()
    assert spec.initial.airspeed_m_s == pytest.approx(60 * KT_TO_M_S)
    assert spec.initial.altitude_m == 30.0 and spec.final == dataclasses.replace(spec.final)


def test_primal_dual_warm_start_replans_quickly(model, planner, obstacle_plan):
    p = model.p0.copy()
    p[model.net.slices()[0].stop - 1] = 0.05  # horizontal defect bias: +0.05 m/s^2
    warm = planner.plan(obstacle_avoidance(), p=p, guess=obstacle_plan)
    cold = planner.plan(obstacle_avoidance(), p=p)
    # Same optimum; an interior-point restart from the previous multipliers needs far fewer
    # iterations than the cold start (whose barrier parameter starts at 0.1).
    assert warm.duration_s == pytest.approx(cold.duration_s, rel=1e-5)
    assert warm.stats["iterations"] < 0.5 * cold.stats["iterations"]
    check_constraints_p(model, warm, p)


def check_constraints_p(model, ref, p):
    # Start and end trims are those of the adapted model (weights p), not of p0.
    start = trim_level_flight(model, ref.spec.initial.airspeed_m_s, ref.spec.initial.altitude_m, p)
    np.testing.assert_allclose(ref.y[0], start.y, atol=1e-9)
    assert ref.stats["max_constraint_violation"] <= VIOLATION_TOLERANCE


@pytest.mark.slow
@pytest.mark.parametrize(
    "kwargs",
    [{"obstacle_height_m": 10.0}, {"obstacle_height_m": 60.0}, {"obstacle_distance_m": 150.0},
     {"obstacle_distance_m": 600.0}, {"airspeed_kt": 40.0}, {"airspeed_kt": 100.0},
     {"altitude_m": 100.0}],
)
def test_obstacle_variants_solve_from_the_trim_guess(model, planner, kwargs):
    ref = planner.plan(obstacle_avoidance(**kwargs))
    check_constraints(model, ref)
