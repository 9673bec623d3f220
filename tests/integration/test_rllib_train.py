"""Distributed RL on Ray RLlib (issue 22): a short PPO run on a local two-CPU Ray instance.

Two EnvRunner actors sample the reduced-plant env; the run folder, the checkpoint and the
reloaded policy are checked, and a configuration that would wait for ever for CPUs is refused.
"""

from __future__ import annotations

import csv
import json

import gymnasium as gym
import numpy as np
import pytest

ray = pytest.importorskip("ray")
pytest.importorskip("ray.rllib")
rllib = pytest.importorskip("rotorgym.baselines.rllib")

ENV_KWARGS = {"plant": "reduced", "maneuver": "trim_hold"}
TINY_PPO = {"train_batch_size_per_learner": 200, "minibatch_size": 100, "num_epochs": 1, "fcnet_hiddens": [16, 16]}


@pytest.fixture(scope="module")
def local_ray():
    ray.init(address="local", num_cpus=2, include_dashboard=False, log_to_driver=False, logging_level="error")
    yield
    ray.shutdown()


@pytest.mark.parametrize("kwargs, name", [
    ({"algo": "dqn"}, "algo"), ({"num_env_runners": 0}, "num_env_runners"),
    ({"envs_per_runner": True}, "envs_per_runner"),
    ({"total_timesteps": -5}, "total_timesteps"), ({"seed": -1}, "seed"),
    ({"hyperparameters": {"learning_rate": 1e-3}}, "hyperparameters"), ({"address": " "}, "address"),
    ({"env_kwargs": {"plant": object()}}, "env_kwargs"),
])
def test_bad_configuration_is_rejected_by_name(kwargs, name):
    with pytest.raises(ValueError, match=name):
        rllib.RLlibConfig(**kwargs)


def test_more_env_runners_than_cpus_is_refused_before_anything_starts(local_ray, tmp_path):
    config = rllib.RLlibConfig(num_env_runners=3, total_timesteps=10, env_kwargs=ENV_KWARGS, hyperparameters=TINY_PPO)
    with pytest.raises(ValueError, match="num_env_runners"):
        rllib.train_rllib(config, tmp_path / "run")
    assert not (tmp_path / "run" / "checkpoint").exists()


def test_short_ppo_run_on_two_env_runners(local_ray, tmp_path):
    config = rllib.RLlibConfig(algo="ppo", total_timesteps=200, num_env_runners=2, env_kwargs=ENV_KWARGS,
                               hyperparameters=TINY_PPO, seed=3)
    lines: list[str] = []
    result = rllib.train_rllib(config, tmp_path / "run", say=lines.append)
    # one iteration samples the 200-step train batch from both runners
    assert result.env_steps >= 200 and result.iterations == len(lines) >= 1
    saved = json.loads((tmp_path / "run" / "config.json").read_text())
    assert saved["resolved_hyperparameters"]["fcnet_hiddens"] == [16, 16] and saved["num_env_runners"] == 2
    with open(tmp_path / "run" / "progress.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == result.iterations and int(rows[-1]["env_steps"]) == result.env_steps
    assert np.isfinite(float(rows[-1]["episode_return_mean"]))
    policy = rllib.RLlibPolicy(tmp_path / "run")
    env = gym.make("RotorManeuver-v0", **ENV_KWARGS)
    obs, _ = env.reset(seed=0)
    for _ in range(3):
        action, state = policy.predict(obs)
        again, _ = policy.predict(obs)
        assert state is None and action.tobytes() == again.tobytes()  # deterministic: the mode
        assert env.action_space.contains(action)
        obs, *_ = env.step(action)
    batch, _ = policy.predict(np.stack([obs, obs]))
    assert batch.shape == (2, *env.action_space.shape)
    with pytest.raises(ValueError, match="run_dir"):
        rllib.RLlibPolicy(tmp_path)


@pytest.mark.parametrize("argv", [["--env-runners", "0"], ["--algo", "td3"], ["--timesteps", "-1"]])
def test_cli_refuses_bad_arguments(argv, capsys):
    from rotorgym.cli import main

    with pytest.raises(SystemExit) as exit_info:
        main(["train-distributed", *argv])
    assert exit_info.value.code == 2 and argv[0] in capsys.readouterr().err
