"""SB3 baselines: short training beats a random policy; saved policies reload exactly."""

import tempfile

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from rotorgym.baselines.config import TrainConfig  # noqa: E402
from rotorgym.baselines.train import load_policy, train  # noqa: E402
from rotorgym.runs.agents import PolicyAgent, RandomAgent  # noqa: E402
from rotorgym.runs.evaluation import evaluate  # noqa: E402


def test_config_validation_and_round_trip(tmp_path):
    cfg = TrainConfig(algo="sac", total_timesteps=10, hyperparameters={"batch_size": 64})
    assert TrainConfig.from_dict(cfg.to_dict()) == cfg
    with pytest.raises(ValueError, match="algo"):
        TrainConfig(algo="dqn")
    with pytest.raises(ValueError, match="unknown hyperparameters"):
        TrainConfig(algo="ppo", hyperparameters={"buffer_size": 10})


def _train_with_logs_in_the_run(cfg, tmp_path, monkeypatch):
    """Train ``cfg`` into ``tmp_path / "run"`` and check where SB3's log went: into the run
    folder, not into a new SB3-<date> folder in the system temp directory (torch keeps its one
    per-user compile cache there, which is not a run's output). Returns the result and the
    reloaded policy, whose config must be the run's."""
    system_tmp = tmp_path / "system_tmp"
    system_tmp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(system_tmp))
    result = train(cfg, tmp_path / "run")
    assert result.model_path.is_file() and result.env_steps == cfg.total_timesteps
    assert (tmp_path / "run" / "logs" / "progress.csv").stat().st_size > 0
    assert [p.name for p in system_tmp.iterdir() if p.name.startswith("SB3")] == []
    model, cfg2 = load_policy(tmp_path / "run")
    assert cfg2 == cfg
    return result, model


def _assert_reloaded_policy_acts_the_same(model, run_dir, env_kwargs, steps):
    """The policy reloaded from ``run_dir`` acts exactly as the trained ``model`` for ``steps``
    steps of an episode."""
    import gymnasium as gym

    env = gym.make("RotorManeuver-v0", **env_kwargs)
    obs, _ = env.reset(seed=5)
    model_again, _ = load_policy(run_dir)
    for _ in range(steps):
        a1, _ = model.predict(obs, deterministic=True)
        a2, _ = model_again.predict(obs, deterministic=True)
        assert np.array_equal(a1, a2)
        obs, *_ = env.step(a1)


def test_tiny_ppo_run_saves_logs_and_reloads_exactly(tmp_path, monkeypatch):
    """The plumbing, in seconds: a run folder with the model, the config and SB3's log (in the
    run folder, not the system temp directory); the reloaded policy acts exactly as trained."""
    cfg = TrainConfig(algo="ppo", total_timesteps=128, n_envs=1, seed=0, checkpoint_every=0,
                      progress_bar=False, env_kwargs={"plant": "reduced", "maneuver": "trim_hold"},
                      hyperparameters={"n_steps": 64, "batch_size": 32, "n_epochs": 1})
    _, model = _train_with_logs_in_the_run(cfg, tmp_path, monkeypatch)
    _assert_reloaded_policy_acts_the_same(model, tmp_path / "run", cfg.env_kwargs, steps=3)
    _assert_tensorboard_has_the_csv_log(tmp_path / "run")


def _assert_tensorboard_has_the_csv_log(run_dir):
    """SB3's TensorBoard events hold the CSV log's returns; a conversion of the CSV alone (a run
    trained without TensorBoard) holds the same values at the same steps."""
    pytest.importorskip("tensorboard")
    import shutil

    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    from rotorgym.baselines.curves import read_progress, write_tensorboard_events

    def scalars(logs):
        acc = EventAccumulator(str(logs))
        acc.Reload()
        return {(e.step, round(e.value, 3)) for e in acc.Scalars("rollout/ep_rew_mean")}

    cols = read_progress(run_dir)
    expected = {(int(s), round(v, 3)) for s, v in zip(cols["time/total_timesteps"], cols["rollout/ep_rew_mean"])
                if v == v}  # rows without an ended episode have no return
    assert expected
    assert scalars(run_dir / "logs") == expected
    with pytest.raises(FileExistsError, match="event files"):
        write_tensorboard_events(run_dir)
    csv_only = run_dir.parent / "csv_only"
    (csv_only / "logs").mkdir(parents=True)
    shutil.copy(run_dir / "logs" / "progress.csv", csv_only / "logs")
    write_tensorboard_events(csv_only)
    assert scalars(csv_only / "logs") == expected


@pytest.mark.parametrize("algo", [pytest.param("sac", marks=pytest.mark.slow), "td3"])
def test_off_policy_algorithms_train_on_profile_actions(tmp_path, algo):
    """Profile actions (two control nodes per window) are one flat (10,) vector, so the
    off-policy algorithms' action noise, squashing and replay buffer (built on the action's
    size) fit it: TD3 crashed at its first step when the space was (2, 5)."""
    env_kwargs = {"plant": "reduced", "maneuver": "trim_hold", "action_mode": "profile", "profile_nodes": 2}
    cfg = TrainConfig(algo=algo, total_timesteps=48, n_envs=1, seed=0, checkpoint_every=0, progress_bar=False,
                      env_kwargs=env_kwargs,
                      hyperparameters={"learning_starts": 16, "batch_size": 16, "buffer_size": 1000,
                                       "net_arch": [16, 16]})
    result = train(cfg, tmp_path / algo)
    assert result.env_steps == 48
    model, _ = load_policy(tmp_path / algo)
    import gymnasium as gym

    env = gym.make("RotorManeuver-v0", **env_kwargs)
    obs, _ = env.reset(seed=1)
    action, _ = model.predict(obs, deterministic=True)
    assert action.shape == env.action_space.shape == (10,)
    env.step(action)


@pytest.mark.slow
def test_short_ppo_run_beats_random_and_reloads_exactly(tmp_path, monkeypatch):
    # 8192 steps: measured on the trim-hold task, PPO beats the random policy (-1175) on
    # training seeds 0-3 by 170-610 in return; at 4096 steps the margin is within the
    # seed-to-seed spread (seed 0 ended at -1191 after the reference model's BET gained its
    # root cutout and tip loss, seeds 1-3 at -1030 to -1105).
    cfg = TrainConfig(algo="ppo", total_timesteps=8192, n_envs=2, seed=0, checkpoint_every=0,
                      progress_bar=False, env_kwargs={"plant": "reduced", "maneuver": "trim_hold"},
                      hyperparameters={"n_steps": 256, "batch_size": 128, "n_epochs": 5})
    _, model = _train_with_logs_in_the_run(cfg, tmp_path, monkeypatch)
    seeds = (10, 11)
    trained = evaluate(PolicyAgent(model), cfg.env_kwargs, seeds)
    random = evaluate(RandomAgent(seed=0), cfg.env_kwargs, seeds)
    assert trained.mean_return > random.mean_return
    _assert_reloaded_policy_acts_the_same(model, tmp_path / "run", cfg.env_kwargs, steps=5)


def test_the_adapter_numbers_several_batches_batch_after_batch(monkeypatch):
    """Two batches in one SB3 VecEnv: env j of the whole is env j - 2 of the second batch, seeded
    seed + j, so it starts as a lone batch reset with that seed (the vector env's contract)."""
    from gymnasium.vector import AutoresetMode

    from rotorgym.baselines.vec_adapter import RotorSB3VecEnv
    from rotorgym.envs.vector import RotorManeuverVectorEnv

    monkeypatch.setenv("ROTORGYM_COMPILE", "0")
    kw = {"autoreset_mode": AutoresetMode.SAME_STEP, "mass_variation": 0.05}
    adapter = RotorSB3VecEnv([RotorManeuverVectorEnv(2, plant="reduced", **kw),
                              RotorManeuverVectorEnv(2, plant="synthetic", **kw)])
    adapter.seed(7)
    obs = adapter.reset()
    lone = RotorManeuverVectorEnv(1, plant="synthetic", **kw)
    obs_lone, info_lone = lone.reset(seed=10)
    assert obs.shape == (4, lone.single_observation_space.shape[0])
    assert obs[3].tobytes() == obs_lone[0].tobytes()
    assert adapter.reset_infos[3]["mass_kg"] == info_lone["mass_kg"][0]
    assert [p.name for p in adapter.get_attr("plant")] == ["reduced", "reduced", "synthetic", "synthetic"]
    obs, rewards, dones, infos = adapter.step(np.zeros((4, *adapter.action_space.shape), np.float32))
    assert obs.shape[0] == rewards.shape[0] == dones.shape[0] == len(infos) == 4
    with pytest.raises(AttributeError, match="venvs"):
        _ = adapter.venv
    with pytest.raises(ValueError, match="SAME_STEP"):
        RotorSB3VecEnv(RotorManeuverVectorEnv(1, plant="reduced"))
    with pytest.raises(TypeError, match="RotorManeuverVectorEnv"):
        RotorSB3VecEnv([object()])


@pytest.mark.parametrize("algo", ["ppo", "td3"])  # TD3: its action noise follows the new number of envs
def test_native_pretraining_on_two_plants_then_fewer_envs(tmp_path, monkeypatch, algo):
    """The recipe's plumbing on the native batch: residual actions, the capped reward, one batch
    per synthetic plant with a turbulence intensity per env, then the target stage on another
    number of envs (the model reloaded there), with the stages' env counts in train_stats.json."""
    import json

    monkeypatch.setenv("ROTORGYM_COMPILE", "0")
    with pytest.raises(ValueError, match="pretrain_n_envs"):
        TrainConfig(vec_env="native", curriculum_reduced_timesteps=10, pretrain_n_envs=3,
                    randomization={"plant_defects": [{}, {"drag_area_factor": 1.1}]})
    with pytest.raises(ValueError, match="pretrain_n_envs"):
        TrainConfig(pretrain_n_envs=-1)
    env_kwargs = {"plant": "reduced", "maneuver": "obstacle_avoidance", "action_mode": "profile", "profile_nodes": 2}
    hyper = {"n_steps": 16, "batch_size": 16, "n_epochs": 1} if algo == "ppo" else \
        {"learning_starts": 16, "batch_size": 16, "train_freq": 1, "gradient_steps": 1}
    cfg = TrainConfig(algo=algo, total_timesteps=32, n_envs=2, seed=0, checkpoint_every=0, progress_bar=False,
                      env_kwargs=env_kwargs, curriculum_reduced_timesteps=64, pretrain_n_envs=4, vec_env="native",
                      residual=True, capped_reward=True,
                      randomization={"turbulence_sigma_w_m_s": [0.0, 0.5],
                                     "plant_defects": [{"drag_area_factor": 1.0, "lift_slope_factor": 1.0,
                                                        "cg_x_offset_m": 0.0}, {}]},
                      hyperparameters=hyper)
    result = train(cfg, tmp_path / "run")
    stats = json.loads((tmp_path / "run" / "train_stats.json").read_text())
    assert [(s["stage"], s["n_envs"], s["env_steps"]) for s in stats["stages"]] == [("reduced", 4, 64),
                                                                                  ("target", 2, 32)]
    assert result.env_steps == 96 and (tmp_path / "run" / "pretrained.zip").is_file()
    model, cfg2 = load_policy(tmp_path / "run")
    assert cfg2 == cfg and model.num_timesteps == 96
    # a model zip is the model loaded, not the run's final one
    pretrained, _ = load_policy(tmp_path / "run" / "pretrained.zip")
    assert pretrained.num_timesteps == 64
    with pytest.raises(FileNotFoundError, match="missing"):
        load_policy(tmp_path / "run" / "checkpoints" / "none.zip")
