"""The benchmark's stored policies (benchmarks/policies/): complete, small, and they fly.

Every policy folder has what ``rotorgym train`` writes plus the command that made it; a
residual policy reloads from its folder or its ``model.zip`` and flies the reduced plant with
its actions added to the planned controls (``ResidualPolicyAgent``).
"""

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import rotorgym  # noqa: F401
from rotorgym.interfaces import StepState

pytest.importorskip("stable_baselines3")

from rotorgym.baselines.train import load_agent, load_policy  # noqa: E402

POLICIES = Path(__file__).resolve().parents[2] / "benchmarks" / "policies"
PROFILE = {"plant": "reduced", "maneuver": "obstacle_avoidance", "action_mode": "profile", "profile_nodes": 2}


def _stored():
    return sorted(p for p in POLICIES.iterdir() if (p / "model.zip").is_file()) if POLICIES.is_dir() else []


def test_stored_policies_are_complete_and_small():
    runs = _stored()
    assert runs, "benchmarks/policies/ holds no trained policy"
    for run in runs:
        for name in ("model.zip", "config.json", "command.txt", "train_stats.json", "learning_curve.png"):
            assert (run / name).is_file(), f"{run.name}/{name}"
        # a few hundred kB: [64, 64] networks; the off-policy zips hold target networks and
        # optimizer states too (TD3 570 kB)
        assert (run / "model.zip").stat().st_size < 650_000, run.name
        assert (run / "command.txt").read_text().startswith("rotorgym train ")


def test_a_stored_policy_reloads_from_its_zip_and_flies_the_reduced_plant():
    run = next((r for r in _stored() if load_policy(r)[1].residual), None)
    assert run is not None, "benchmarks/policies/ holds no residual policy"
    _, cfg = load_policy(run / "model.zip")
    assert cfg.residual
    env = gym.make("RotorManeuver-v0", **{**PROFILE, "maneuver": cfg.env_kwargs.get("maneuver", "obstacle_avoidance")})
    agent = load_agent(run)
    obs, info = env.reset(seed=1)
    state = StepState(0.0, info["y"], info["u"])
    agent.begin_episode(env.unwrapped.task, state)
    for _ in range(3):
        action = agent.act(obs, state)
        assert action.shape == (10,) and np.all(np.abs(action) <= 1.0)
        obs, _, terminated, _, info = env.step(action)
        assert not terminated
        state = StepState(float(info["t_s"]), info["y"], info["u"])
    with pytest.raises(FileNotFoundError, match="missing"):
        load_policy(POLICIES)


def test_rotorgym_evaluate_flies_a_stored_policy_from_its_zip(tmp_path):
    """``rotorgym evaluate --agent .../model.zip`` takes the policy's action mode from its
    config.json (the reduced plant's default env would give hold actions of another shape).
    Only the plumbing: fine-tuned for the comprehensive plant, residual PPO over-speeds the
    reduced plant's rotor in the maneuver's last window (docs/rl.md)."""
    import json

    from rotorgym.cli import main

    run = next(r for r in _stored() if load_policy(r)[1].residual)
    path = tmp_path / "eval.json"
    assert main(["evaluate", "--agent", str(run / "model.zip"), "--plant", "reduced", "--episodes", "1",
                 "--seed", "3", "--json", str(path)]) == 0
    data = json.loads(path.read_text())
    assert data["episodes"] == 1 and set(data["rms"]) == {"airspeed_m_s", "altitude_m", "pitch_rad",
                                                          "pitch_rate_rad_s"}
