"""Train, save and reload Stable-Baselines3 policies on RotorManeuver-v0.

A run folder holds ``config.json`` (the :class:`TrainConfig` with resolved hyper-parameters),
``model.zip`` (the final policy), ``checkpoints/``, ``train_stats.json`` (env steps and wall
time, per stage too), ``command.txt`` (when the caller gives the command that made the run),
``learning_curve.png`` (:mod:`rotorgym.baselines.curves`) and ``logs/``: SB3's training log as
``progress.csv`` and, when TensorBoard is installed, its event files (without a logger of its
own SB3 would write to a fresh folder under the system's temp directory on every run). Files
other than the logs are replaced atomically. :func:`load_policy` reloads a run so that
``predict(obs, deterministic=True)`` gives exactly the saved policy's actions, and
:func:`load_agent` flies it (a residual policy's actions added to the planned controls, as in
training).

The training recipe (``docs/rl.md``): pre-train on compiled reduced or synthetic plants
(``curriculum_reduced_timesteps``, with ``randomization``), then fine-tune on the target plant.
Torch runs on one thread (:func:`train`): the networks are small, and the machine's other
cores belong to the envs and to other jobs.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import rotorgym  # noqa: F401 - registers the environments
from rotorgym.baselines.config import TrainConfig, run_folder, training_env_kwargs
from rotorgym.envs import ENV_ID
from rotorgym.envs.disturbances import TurbulenceConfig
from rotorgym.envs.plants import synthetic_plant
from rotorgym.envs.registration import WINDOW_S
from rotorgym.envs.wrappers import CappedVectorWindowCost, CappedWindowCost, ResidualAction, ResidualVectorAction
from rotorgym.interfaces import Agent
from rotorgym.io import atomic_write, write_json
from rotorgym.runs.agents import PolicyAgent, ResidualPolicyAgent

try:
    import torch
    from stable_baselines3 import PPO, SAC, TD3
    from stable_baselines3.common.base_class import BaseAlgorithm
    from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback
    from stable_baselines3.common.logger import configure as configure_logger
    from stable_baselines3.common.noise import NormalActionNoise
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecEnv, VecMonitor, VecNormalize
except ImportError as exc:  # pragma: no cover - depends on the installation
    raise ImportError("the RL baselines need the 'rl' extra: pip install 'rotorgym[rl]'") from exc

_ALGOS: dict[str, type[BaseAlgorithm]] = {"ppo": PPO, "sac": SAC, "td3": TD3}


@dataclass(frozen=True)
class TrainResult:
    run_dir: Path
    model_path: Path
    env_steps: int
    wall_s: float


def _env_factory(env_kwargs: dict[str, Any], seed: int, residual: bool = False,
                 turbulence_sigma_w_m_s: float | None = None,
                 plant_defect: dict[str, float] | None = None, capped_reward: bool = False
                 ) -> Callable[[], gym.Env]:
    """A maker of one seeded training env: ``env_kwargs`` (:func:`training_env_kwargs`), in
    Dryden turbulence of ``turbulence_sigma_w_m_s`` if given, on the compiled synthetic plant
    of ``plant_defect`` (:func:`rotorgym.envs.plants.synthetic_plant`'s factors) if given,
    wrapped in :class:`rotorgym.envs.wrappers.ResidualAction` if ``residual`` and in
    :class:`rotorgym.envs.wrappers.CappedWindowCost` if ``capped_reward``."""
    def make() -> gym.Env:
        kwargs = training_env_kwargs(env_kwargs)
        if plant_defect is not None:
            kwargs = {k: v for k, v in kwargs.items() if k != "plant_options"}
            kwargs["plant"] = _synthetic(plant_defect)
        if turbulence_sigma_w_m_s is not None:
            kwargs["turbulence"] = TurbulenceConfig(turbulence_sigma_w_m_s)
        env: gym.Env = gym.make(ENV_ID, **kwargs)
        if residual:
            env = ResidualAction(env)
        if capped_reward:
            env = CappedWindowCost(env)
        env.reset(seed=seed)
        env.action_space.seed(seed)
        return env

    return make


def make_vec_env(env_kwargs: dict[str, Any], n_envs: int, seed: int, gamma: float = 0.99, *,
                 residual: bool = False, vec_env: str = "subproc", randomization: dict[str, Any] | None = None,
                 defects: bool = False, capped_reward: bool = False) -> VecEnv:
    """``n_envs`` seeded envs: subprocesses when ``n_envs > 1`` and ``vec_env == "subproc"``
    (one per core), else all in this process.

    Env ``i`` flies the ``i % n``-th turbulence intensity of ``randomization`` and, when
    ``defects``, the ``i % n``-th of its synthetic plants (:mod:`rotorgym.baselines.config`).

    Rewards are normalized by a running estimate of the return's scale (``VecNormalize``,
    rewards only): the termination penalty makes raw returns span three orders of magnitude,
    which destabilizes value learning. Observations are already normalized by the env, so
    inference needs no wrapper and a saved policy is self-contained.
    """
    rnd = randomization or {}
    sigmas = rnd.get("turbulence_sigma_w_m_s") or []
    plants = (rnd.get("plant_defects") or []) if defects else []
    fns = [_env_factory(env_kwargs, seed + i, residual,
                        float(sigmas[i % len(sigmas)]) if sigmas else None,
                        dict(plants[i % len(plants)]) if plants else None, capped_reward) for i in range(n_envs)]
    vec: VecEnv = (SubprocVecEnv(fns, start_method="fork") if n_envs > 1 and vec_env == "subproc"
                   else DummyVecEnv(fns))
    vec.seed(seed)
    return VecNormalize(VecMonitor(vec), norm_obs=False, norm_reward=True, gamma=gamma)


def _synthetic(defect: dict[str, float], compile: bool = True) -> Any:
    """The synthetic plant of ``defect`` (its factors; one left out takes the default), its
    window compiled if ``compile``."""
    return synthetic_plant(WINDOW_S, drag_area_factor=defect.get("drag_area_factor", 1.3),
                           lift_slope_factor=defect.get("lift_slope_factor", 0.92),
                           cg_x_offset_m=defect.get("cg_x_offset_m", 0.07), compile=compile)


def make_native_vec_env(env_kwargs: dict[str, Any], n_envs: int, seed: int, gamma: float = 0.99, *,
                        residual: bool = False, randomization: dict[str, Any] | None = None,
                        defects: bool = False, capped_reward: bool = False) -> VecEnv:
    """``n_envs`` envs on the compiled native batch (:mod:`rotorgym.baselines.vec_adapter`),
    wrapped as :func:`make_vec_env`'s.

    With ``defects`` and ``randomization["plant_defects"]`` there is one batch per synthetic
    plant (``n_envs`` a multiple of their number): env ``i`` flies plant ``i // (n_envs / n)``.
    Env ``i`` flies the ``i % n``-th turbulence intensity of ``randomization``, each env its
    own (:class:`rotorgym.envs.batch_turbulence.BatchedDryden`). Each plant's kernel is
    compiled once per machine (minutes of gcc the first time).

    Raises
    ------
    ValueError : ``n_envs`` not a multiple of the number of plants, or a plant the batch cannot fly.
    """
    from gymnasium.vector import AutoresetMode

    from rotorgym.baselines.vec_adapter import RotorSB3VecEnv
    from rotorgym.envs.vector import RotorManeuverVectorEnv

    rnd = randomization or {}
    sigmas = rnd.get("turbulence_sigma_w_m_s") or []
    plants = (rnd.get("plant_defects") or []) if defects else []
    n_batches = max(len(plants), 1)
    if n_envs % n_batches:
        raise ValueError(f"n_envs ({n_envs}) must be a multiple of the {n_batches} plant_defects (one batch per plant)")
    per = n_envs // n_batches
    kwargs = training_env_kwargs(env_kwargs)
    venvs = []
    for b in range(n_batches):
        batch_kwargs = dict(kwargs)
        if plants:
            batch_kwargs.pop("plant_options", None)
            batch_kwargs["plant"] = _synthetic(dict(plants[b]), compile=False)  # the batch compiles its own kernel
        envs = range(b * per, (b + 1) * per)
        venv: Any = RotorManeuverVectorEnv(
            per, autoreset_mode=AutoresetMode.SAME_STEP,
            turbulence_sigma_w_m_s=[float(sigmas[i % len(sigmas)]) for i in envs] if sigmas else None, **batch_kwargs)
        if residual:
            venv = ResidualVectorAction(venv)
        if capped_reward:
            venv = CappedVectorWindowCost(venv)
        venv.action_space.seed(seed + b * per)
        venvs.append(venv)
    vec = RotorSB3VecEnv(venvs)
    vec.seed(seed)
    return VecNormalize(VecMonitor(vec), norm_obs=False, norm_reward=True, gamma=gamma)


def _build_model(config: TrainConfig, env: VecEnv) -> BaseAlgorithm:
    hp = config.resolved_hyperparameters()
    policy_kwargs: dict[str, Any] = {"net_arch": list(hp.pop("net_arch"))}
    if "log_std_init" in hp:
        policy_kwargs["log_std_init"] = hp.pop("log_std_init")
    kwargs: dict[str, Any] = {"policy_kwargs": policy_kwargs, "seed": config.seed, "verbose": 0, "device": "cpu"}
    if config.algo == "td3":
        hp.pop("action_noise_std")
        kwargs["action_noise"] = _action_noise(config, env)
    return _ALGOS[config.algo]("MlpPolicy", env, **hp, **kwargs)


def _action_noise(config: TrainConfig, env: VecEnv) -> NormalActionNoise:
    """TD3's exploration noise for one env's action; SB3 vectorizes it over ``env``'s envs when
    learning starts (a model reloaded on another number of envs needs it anew: the saved one is
    vectorized over the old envs)."""
    std = config.resolved_hyperparameters()["action_noise_std"]
    n = int(np.prod(env.action_space.shape or (1,)))
    return NormalActionNoise(np.zeros(n), std * np.ones(n))


def _log_formats() -> list[str]:
    try:
        import tensorboard  # noqa: F401
    except ImportError:
        return ["csv"]
    return ["csv", "tensorboard"]


def _save_model(model: Any, path: Path) -> None:
    tmp = path.with_name(f".{path.stem}.tmp.zip")
    model.save(tmp)
    os.replace(tmp, path)


def _stage_env(config: TrainConfig, env_kwargs: dict[str, Any], stage: str) -> VecEnv:
    """The vector env of a stage ("reduced": pre-training, "target"): the native batch for
    reduced and synthetic plants when ``config.vec_env == "native"``, else SB3's."""
    gamma = config.resolved_hyperparameters()["gamma"]
    n_envs = config.pretraining_n_envs if stage == "reduced" else config.n_envs
    common: dict[str, Any] = {"residual": config.residual, "randomization": config.randomization,
                              "defects": stage == "reduced", "capped_reward": config.capped_reward}
    if config.vec_env == "native" and env_kwargs.get("plant", "comprehensive") in ("reduced", "synthetic"):
        return make_native_vec_env(env_kwargs, n_envs, config.seed, gamma, **common)
    vec_env = "subproc" if config.vec_env == "native" else config.vec_env
    return make_vec_env(env_kwargs, n_envs, config.seed, gamma, vec_env=vec_env, **common)


def train(config: TrainConfig, run_dir: str | Path, command: str | None = None) -> TrainResult:
    """Train a policy and save it (with its config) to ``run_dir``.

    Parameters
    ----------
    config : the run.
    run_dir : the run folder (module docstring: what it holds).
    command : the command line that made the run, saved as ``command.txt`` (None: not saved).
    """
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    torch.set_num_threads(1)
    write_json(run_dir / "config.json", config.to_dict())
    if command is not None:
        atomic_write(run_dir / "command.txt", lambda fh: fh.write((command.rstrip("\n") + "\n").encode()))
    tic = time.perf_counter()
    stages = []
    if config.curriculum_reduced_timesteps > 0:
        # the target plant's options are not the reduced plant's
        reduced = {k: v for k, v in config.env_kwargs.items() if k != "plant_options"}
        stages.append(({**reduced, "plant": "reduced"}, config.curriculum_reduced_timesteps, "reduced"))
    stages.append((config.env_kwargs, config.total_timesteps, "target"))
    model = None
    steps = 0
    stage_stats: list[dict[str, Any]] = []
    logger = configure_logger(str(run_dir / "logs"), _log_formats())
    try:
        # the stages share one log (steps continue across them; config.json says where each ends)
        for env_kwargs, timesteps, name in stages:
            stage_tic = time.perf_counter()
            env = _stage_env(config, env_kwargs, name)
            if model is None:
                model = _build_model(config, env)
                model.set_logger(logger)
            elif env.num_envs != model.n_envs:  # SB3's set_env keeps n_envs: reload on the new envs
                _save_model(model, run_dir / "pretrained.zip")
                model = _ALGOS[config.algo].load(run_dir / "pretrained.zip", env=env, device="cpu")
                model.set_logger(logger)
                if config.algo == "td3":
                    model.action_noise = _action_noise(config, env)
            else:
                model.set_env(env)
            callbacks: list[BaseCallback] = []
            if config.checkpoint_every:
                every = max(config.checkpoint_every // env.num_envs, 1)
                callbacks.append(CheckpointCallback(every, str(run_dir / "checkpoints"), name_prefix=name))
            try:
                model.learn(timesteps, callback=callbacks or None, progress_bar=config.progress_bar,
                            reset_num_timesteps=False)
            finally:
                env.close()
            # SB3 runs whole rollouts (PPO: n_steps x n_envs), so a stage may take a few more
            # steps than asked: count what it ran
            ran = int(model.num_timesteps) - steps
            steps += ran
            stage_stats.append({"stage": name, "plant": str(env_kwargs.get("plant", "comprehensive")),
                                "n_envs": env.num_envs, "env_steps": ran, "requested_env_steps": timesteps,
                                "wall_s": time.perf_counter() - stage_tic})
    finally:
        logger.close()  # flushes and closes logs/progress.csv (and the TensorBoard writer)
    assert model is not None
    path = run_dir / "model.zip"
    _save_model(model, path)
    wall = time.perf_counter() - tic
    write_json(run_dir / "train_stats.json", {"env_steps": steps, "wall_s": wall, "stages": stage_stats})
    from rotorgym.baselines.curves import plot_learning_curve

    plot_learning_curve(run_dir)
    return TrainResult(run_dir, path, steps, wall)


def load_agent(run_dir: str | Path) -> Agent:
    """The policy trained in ``run_dir`` (or its ``model.zip``) as an agent of the episode
    runner (deterministic actions); a residual policy's actions correct the planned controls,
    as in training, so it flies the unwrapped env."""
    policy, config = load_policy(run_dir)
    return ResidualPolicyAgent(policy) if config.residual else PolicyAgent(policy)


def load_policy(run_dir: str | Path) -> tuple[Any, TrainConfig]:
    """Reload a trained policy and its config from ``run_dir``: the final ``model.zip`` of a run
    folder, or the model zip given (:func:`run_folder`: e.g. ``pretrained.zip``, a checkpoint)."""
    folder = run_folder(run_dir)
    config = TrainConfig.load(folder / "config.json")
    zip_path = Path(run_dir) if Path(run_dir).suffix == ".zip" else folder / "model.zip"
    model = _ALGOS[config.algo].load(zip_path, device="cpu")
    return model, replace(config)
