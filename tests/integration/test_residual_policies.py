"""The RL wrappers (rotorgym.envs.wrappers) and the residual training config.

The residual wrapper's zero action is the planned controls open loop bit for bit; the capped
training reward caps window costs and keeps the termination penalty; a residual run's config
round-trips with its randomization and resolves the residual variant's hyper-parameters.
"""

import gymnasium as gym
import numpy as np
import pytest

import rotorgym  # noqa: F401
from rotorgym.envs.wrappers import RESIDUAL_HALF_RANGE, CappedWindowCost, ResidualAction, residual_to_action
from rotorgym.runs.agents import PlannedControlsAgent
from rotorgym.runs.episode import run_episode

PROFILE = {"plant": "reduced", "maneuver": "obstacle_avoidance", "action_mode": "profile", "profile_nodes": 2}


def _first_windows(env, actions, seed, n):
    """``info["u_window"]`` of the first ``n`` windows of ``env`` under ``actions(obs, info)``."""
    obs, info = env.reset(seed=seed)
    out = []
    for _ in range(n):
        obs, _, terminated, truncated, info = env.step(actions(obs, info))
        out.append(info["u_window"])
        if terminated or truncated:
            break
    return out


def test_zero_residual_is_the_planned_controls_open_loop_exactly():
    plain = gym.make("RotorManeuver-v0", **PROFILE, mass_variation=0.03)
    episode = run_episode(plain, PlannedControlsAgent(), seed=7)
    wrapped = ResidualAction(gym.make("RotorManeuver-v0", **PROFILE, mass_variation=0.03))
    flown = _first_windows(wrapped, lambda obs, info: np.zeros(10, np.float32), 7, 6)
    assert len(flown) == 6
    for w, u in zip(episode.windows, flown):
        assert np.array_equal(w.u, u)


def test_residual_moves_the_controls_by_its_half_range_and_checks_its_input():
    env = gym.make("RotorManeuver-v0", **PROFILE)
    env.reset(seed=0)
    task = env.unwrapped.task
    base = residual_to_action(task, 1.0, np.zeros(10))
    one = residual_to_action(task, 1.0, np.r_[0.5, 0, 0, 0, 0, 0, 0, 0, 0, 0])
    u_base, _ = task.controls(base)
    u_one, _ = task.controls(one)
    assert u_one[0, 0] - u_base[0, 0] == pytest.approx(0.5 * RESIDUAL_HALF_RANGE[0], rel=1e-5)
    assert np.allclose(u_one[1], u_base[1])
    with pytest.raises(ValueError, match="residual must have shape"):
        residual_to_action(task, 0.0, np.zeros(5))
    with pytest.raises(ValueError, match="NaN"):
        residual_to_action(task, 0.0, np.full(10, np.nan))
    with pytest.raises(TypeError, match="RotorManeuver"):
        ResidualAction(gym.make("Pendulum-v1"))


def test_capped_window_cost_keeps_the_penalty_and_caps_the_rest():
    """The synthetic plant flown open loop drifts off the plan and crashes (attitude, after
    about 16 windows): its late windows cost more than the cap of 10, and the last one has
    the termination penalty, which the cap keeps."""
    env = CappedWindowCost(ResidualAction(gym.make("RotorManeuver-v0", **{**PROFILE, "plant": "synthetic"})))
    assert env.cap == pytest.approx(50.0 * 0.2)
    env.reset(seed=0)
    capped, uncapped = [], []
    while True:
        _, reward, terminated, truncated, info = env.step(np.zeros(10, np.float32))
        capped.append(float(reward))
        uncapped.append(info["uncapped_reward"])
        if terminated or truncated:
            break
    assert terminated and info["termination"] == "attitude"
    penalty = env.unwrapped.task.termination_penalty(info["t_s"])
    assert capped[-1] == pytest.approx(-min(info["tracking_cost"] + info["rate_cost"], env.cap) - penalty)
    assert all(-env.cap - 1e-12 <= r <= 0.0 for r in capped[:-1])
    assert min(uncapped[:-1]) < -env.cap  # the cap acted
    below = [(c, u) for c, u in zip(capped[:-1], uncapped[:-1]) if u > -env.cap]
    assert below and all(c == u for c, u in below)  # a window cheaper than the cap is unchanged


def test_residual_config_round_trip_and_validation():
    sb3 = pytest.importorskip("stable_baselines3")  # noqa: F841
    from rotorgym.baselines.config import TrainConfig

    cfg = TrainConfig(algo="ppo", residual=True, preset="tuned", vec_env="dummy",
                      randomization={"turbulence_sigma_w_m_s": [0.0, 0.5],
                                     "plant_defects": [{"drag_area_factor": 1.3}]})
    again = TrainConfig.from_dict(cfg.to_dict())
    assert again == cfg and again.residual
    assert cfg.to_dict()["resolved_hyperparameters"]["net_arch"] == [64, 64]
    assert cfg.resolved_hyperparameters()["log_std_init"] == -1.5  # the residual variant's
    for bad, match in [({"residual": 1}, "residual"), ({"preset": "zoo"}, "preset"), ({"vec_env": "ray"}, "vec_env"),
                       ({"randomization": {"wind": [1]}}, "unknown keys"),
                       ({"randomization": {"turbulence_sigma_w_m_s": [-1.0]}}, "turbulence_sigma_w_m_s"),
                       ({"randomization": {"plant_defects": [{"mass": 2.0}]}}, r"plant_defects'\]\[0\]")]:
        with pytest.raises(ValueError, match=match):
            TrainConfig(**bad)
