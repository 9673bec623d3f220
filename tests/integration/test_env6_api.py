"""RotorManeuver-v0 with dof=6: the API checkers, determinism, bad input, rendering.

The default suite flies the reduced 6-DOF plant on the trim hold and on a steady level turn
built from the model's turn trim (no planning: a plan of the library's maneuvers costs 15-70 s
of CPU on CasADi's virtual machine whenever the plan cache misses, which every change to
``rotorgym/mpc``, ``reduced`` or ``aero`` causes: ``rotorgym.mpc.planning``); the planned
coordinated turn, lateral reposition, slalom and pirouette, and the comprehensive plant in its
full configuration, are slow.
"""

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import rotorgym  # noqa: F401 - registers the environments
from rotorgym.envs import ENV_ID
from rotorgym.envs.disturbances import TurbulenceConfig
from rotorgym.envs.plants6 import default_model6
from rotorgym.envs.task6 import LateralLimits, observation_size6
from rotorgym.mpc.reference import TabulatedReference as TabulatedReference6
from rotorgym.reduced.conventions import IPSI, IVX, IVY, IX, IY, N_Y6
from rotorgym.reduced.trim6 import trim_turn

KT = 0.514444


def steady_turn(bank_deg=-30.0, airspeed_kt=60.0, altitude_m=100.0, duration_s=20.0, n_nodes=1001):
    """The model's level turn trim (rotorgym.reduced.trim6.trim_turn; a negative bank turns left)
    flown for ``duration_s``: heading ``Omega t``, the earth velocity turned by it, the position
    its integral ``[[sin, cos - 1], [1 - cos, sin]] v0 / Omega``, the body states constant."""
    tr = trim_turn(default_model6(), airspeed_kt * KT, np.radians(bank_deg), altitude_m)
    t = np.linspace(0.0, duration_s, n_nodes)
    a, rate = tr.turn_rate_rad_s * t, tr.turn_rate_rad_s
    y = np.tile(tr.y, (n_nodes, 1))
    vx, vy = tr.y[IVX], tr.y[IVY]
    y[:, IVX], y[:, IVY] = np.cos(a) * vx - np.sin(a) * vy, np.sin(a) * vx + np.cos(a) * vy
    y[:, IX] = (np.sin(a) * vx + (np.cos(a) - 1.0) * vy) / rate
    y[:, IY] = ((1.0 - np.cos(a)) * vx + np.sin(a) * vy) / rate
    y[:, IPSI] = a
    return TabulatedReference6(t, y, np.tile(tr.u, (n_nodes, 1)), name="steady_turn"), tr

REDUCED_HOLD = {"dof": 6, "plant": "reduced", "maneuver": "trim_hold"}
DISTURBED = {**REDUCED_HOLD, "turbulence": TurbulenceConfig(sigma_w_m_s=1.0), "mass_variation": 0.05,
             "cg_variation_m": 0.1}
SLOW = pytest.mark.slow
CONFIGS = {
    "reduced_hold": REDUCED_HOLD,
    "reduced_disturbed_profile": {**DISTURBED, "action_mode": "profile", "profile_nodes": 2},
    "reduced_planned_turn": {"dof": 6, "plant": "reduced", "maneuver": "coordinated_turn"},
    "reduced_reposition": {"dof": 6, "plant": "reduced", "maneuver": "lateral_reposition"},
    "reduced_slalom": {"dof": 6, "plant": "reduced", "maneuver": "slalom"},
    "reduced_pirouette": {"dof": 6, "plant": "reduced", "maneuver": "pirouette"},
    "comprehensive_hold": {"dof": 6, "plant": "comprehensive", "maneuver": "trim_hold"},
}


@pytest.mark.parametrize("name", ["reduced_hold", "reduced_disturbed_profile", "reduced_steady_turn",
                                  pytest.param("reduced_planned_turn", marks=SLOW),
                                  pytest.param("reduced_reposition", marks=SLOW),
                                  pytest.param("reduced_slalom", marks=SLOW),
                                  pytest.param("reduced_pirouette", marks=SLOW),
                                  pytest.param("comprehensive_hold", marks=SLOW)])
def test_gymnasium_check_env_without_warnings(name):
    config = CONFIGS[name] if name != "reduced_steady_turn" else {**REDUCED_HOLD, "maneuver": steady_turn()[0]}
    env = gym.make(ENV_ID, **config)
    assert env.observation_space.shape == (observation_size6(10),)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    env.close()


@pytest.mark.parametrize("name", ["reduced_hold", pytest.param("comprehensive_hold", marks=SLOW)])
def test_sb3_check_env(name):
    sb3_checker = pytest.importorskip("stable_baselines3.common.env_checker")
    env = gym.make(ENV_ID, **CONFIGS[name])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_checker.check_env(env.unwrapped, warn=True)


def rollout(seed, actions, **kwargs):
    env = gym.make(ENV_ID, **kwargs)
    obs, _ = env.reset(seed=seed)
    out, rewards, winds = [obs], [], []
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out.append(obs)
        rewards.append(r)
        winds.append(info["wind_window_m_s"])
        if term or trunc:
            break
    return np.array(out), np.array(rewards), np.array(winds)


def test_same_seed_same_actions_bit_identical_and_three_wind_components():
    actions = np.random.default_rng(0).uniform(-0.2, 0.2, size=(8, 5)).astype(np.float32)
    o1, r1, w1 = rollout(3, actions, **DISTURBED)
    o2, r2, w2 = rollout(3, actions, **DISTURBED)
    assert np.array_equal(o1, o2) and np.array_equal(r1, r2) and np.array_equal(w1, w2)
    o3, _, _ = rollout(4, actions, **DISTURBED)
    assert not np.array_equal(o1, o3)  # the seed reaches turbulence and vehicle variation
    assert w1.shape[-1] == 3 and np.all(np.std(w1.reshape(-1, 3), axis=0) > 0.0)


def test_trim_actions_hold_the_trim_to_the_maneuvers_end():
    """The reduced plant flies the model its trim hold was trimmed on: zero action (the
    plant's trim) costs nothing and runs to the end (100 windows of 0.2 s)."""
    env = gym.make(ENV_ID, **REDUCED_HOLD)
    _, info = env.reset(seed=0)
    assert info["y"].shape == (N_Y6,)
    np.testing.assert_array_equal(env.unwrapped.u_trim, info["u"])  # the centre: the plant's trim
    steps, total = 0, 0.0
    while True:
        _, r, term, trunc, info = env.step(np.zeros(5, dtype=np.float32))
        steps, total = steps + 1, total + r
        if term or trunc:
            break
    assert not term and trunc and steps == 100
    assert abs(total) < 1e-9


def test_bad_input_is_refused_like_2d():
    for dof in (4, True, "6", 6.0):
        with pytest.raises(ValueError, match="dof"):
            gym.make(ENV_ID, dof=dof, plant="reduced", maneuver="trim_hold")
    with pytest.raises(ValueError, match="dof=3"):
        gym.make(ENV_ID, dof=6, plant="reduced", maneuver="obstacle_avoidance")
    with pytest.raises(ValueError, match="dof=6"):
        gym.make(ENV_ID, plant="reduced", maneuver="coordinated_turn")
    with pytest.raises(ValueError, match="maneuver"):
        gym.make(ENV_ID, dof=6, plant="reduced", maneuver="loop_the_loop")
    with pytest.raises(ValueError, match="synthetic"):
        gym.make(ENV_ID, dof=6, plant="synthetic", maneuver="trim_hold")
    with pytest.raises(ValueError, match="configuration"):
        gym.make(ENV_ID, dof=6, plant="comprehensive", plant_options={"configuration": "longitudinal"})
    with pytest.raises(ValueError, match="lateral_limits"):
        gym.make(ENV_ID, plant="reduced", maneuver="trim_hold", lateral_limits=LateralLimits())
    env = gym.make(ENV_ID, **REDUCED_HOLD)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="NaN"):
        env.step(np.array([np.nan, 0, 0, 0, 0], dtype=np.float32))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(4, dtype=np.float32))
    _, _, _, _, info = env.step(np.full(5, 3.0, dtype=np.float32))
    assert info["action_clipped"] is True


def test_a_steady_turn_flown_at_its_trim_controls_and_render():
    """The reduced plant at the turn trim's controls flies the analytic steady turn; its cost
    over 20 s is that of the table's chords (sagitta ``R (Omega h)^2 / 8``, about 0.3 mm with
    ``h = 0.02 s``, a cost of order 1e-8) and the float32 action's resolution (6e-8 of each
    half range), so below 1e-6; the plant's trim at the turn's entry speed is the centre."""
    ref, tr = steady_turn()
    env = gym.make(ENV_ID, render_mode="rgb_array", **REDUCED_HOLD)
    _, info = env.reset(seed=0, options={"reference": ref})  # as the MMSA switches to a re-plan
    assert env.unwrapped.task.reference is ref
    task = env.unwrapped.task
    np.testing.assert_array_equal(info["u"], tr.u)  # the reduced plant starts in the reference's trim ...
    straight = env.unwrapped.plant.trim(60 * KT, 100.0)
    np.testing.assert_allclose(env.unwrapped.u_trim, straight.u)  # ... the centre is its straight trim
    action = task.encode_action(tr.u)
    total, steps = 0.0, 0
    while True:
        _, r, term, trunc, info = env.step(action)
        total, steps = total + r, steps + 1
        if term or trunc:
            break
    assert trunc and not term and steps == 100 and abs(total) < 1e-6
    assert info["y"][IPSI] == pytest.approx(20.0 * tr.turn_rate_rad_s, rel=1e-6)  # 3.4 rad: past 180 deg
    frame = env.render()
    assert frame.shape == (270, 960, 3) and frame.dtype == np.uint8
    top = frame[:, 480:].reshape(-1, 3)
    assert np.any(np.all(top == (40, 90, 200), axis=1)) and np.any(np.all(top == (210, 40, 40), axis=1))


@SLOW
def test_planned_turn_feedforward_turns_left():
    env = gym.make(ENV_ID, **CONFIGS["reduced_planned_turn"])
    env.reset(seed=0)
    task = env.unwrapped.task
    ref = task.reference
    assert ref.y.shape[1] == N_Y6 and ref.y[-1, IPSI] == pytest.approx(np.pi / 2, abs=1e-6)  # 90 deg left
    for _ in range(10):  # feed the reference's controls forward
        u = ref.u_at(np.array([env.unwrapped._t + 0.2]))[0]
        _, r, term, _, info = env.step(task.encode_action(u))
        assert not term
    assert info["y"][IPSI] > 0.05 and info["y"][IY] > 0.0  # turning left, moving left


def test_a_3d_maneuver_is_planned_on_the_virtual_machine(tmp_path, monkeypatch):
    """An env never starts the 6-DOF planner's gcc compile (minutes, docs/validation.md): on a
    plan-cache miss it builds ``Planner(model)`` with ``compiled=False``."""
    import rotorgym.mpc.planning as planning
    from rotorgym.envs.plants6 import ReducedPlant6
    from rotorgym.envs.references6 import make_reference6

    built = []

    class Recorder:
        def __init__(self, model, **kwargs):
            built.append(kwargs.get("compiled", False))

        def plan(self, spec, p=None):
            raise RuntimeError(f"planned {spec.name}")

    monkeypatch.setenv("ROTORGYM_CACHE_DIR", str(tmp_path))  # an empty cache: the plan is made
    monkeypatch.setattr(planning, "Planner", Recorder)
    with pytest.raises(RuntimeError, match="planned lateral_reposition"):
        make_reference6("lateral_reposition", ReducedPlant6(), 0.0, 0.0)
    assert built == [False]
