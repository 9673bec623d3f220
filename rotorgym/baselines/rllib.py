"""Distributed RL on Ray RLlib: PPO or SAC with EnvRunner actors on a local Ray instance or a cluster.

The RL baselines of :mod:`rotorgym.baselines.train` run Stable-Baselines3 in one process; here
the same env is trained by RLlib (its new API stack: EnvRunner actors sample, a Learner
updates), so sampling spreads over every CPU of a Ray cluster. ``address=None`` starts a local
Ray instance with one CPU per EnvRunner; an address joins a cluster (``ray start --head`` on
one node, ``ray start --address=HEAD:6379`` on the others, README). RLlib is part of the
``distributed`` extra (``ray[rllib]``); the core never imports it.

A run folder holds ``config.json`` (the :class:`RLlibConfig` with resolved hyper-parameters),
``checkpoint/`` (RLlib's algorithm checkpoint, replaced as a whole), ``progress.csv`` (one row per
training iteration: env steps, mean episode return and length, wall time) and
``train_stats.json``. :class:`RLlibPolicy` reloads the checkpoint's policy network with SB3's
``predict`` interface, so :class:`rotorgym.runs.agents.PolicyAgent` and the evaluation flies it.

Refuses, before anything starts, more EnvRunners than the Ray instance has CPUs: RLlib would
otherwise wait for resources that never come.
"""

from __future__ import annotations

import csv
import io
import json
import os
import shutil
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rotorgym.envs import ENV_ID
from rotorgym.io import atomic_write, write_json
from rotorgym.runs.sweep.execute import connect

try:
    import ray
    import torch
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.algorithms.sac import SACConfig
    from ray.rllib.core.rl_module.rl_module import RLModule
    from ray.tune.registry import register_env
except ImportError as exc:  # pragma: no cover - depends on the installation
    raise ImportError("distributed RL needs the 'distributed' extra: pip install 'rotorgym[distributed]'") from exc

RLLIB_ALGORITHMS = ("ppo", "sac")
RLLIB_ENV_NAME = "rotorgym-RotorManeuver"
# RLlib's defaults for continuous control, with the batch sized to ~100-step episodes and the
# network to the SB3 baselines' (written out so that config.json says everything used).
DEFAULT_RLLIB_HYPERPARAMETERS: dict[str, dict[str, Any]] = {
    "ppo": {"lr": 3e-4, "gamma": 0.99, "lambda_": 0.95, "clip_param": 0.2, "entropy_coeff": 0.0,
            "train_batch_size_per_learner": 2048, "minibatch_size": 256, "num_epochs": 10,
            "fcnet_hiddens": [128, 128]},
    "sac": {"actor_lr": 3e-4, "critic_lr": 3e-4, "alpha_lr": 3e-4, "gamma": 0.99, "tau": 0.005,
            "train_batch_size_per_learner": 256, "num_steps_sampled_before_learning_starts": 1000,
            "fcnet_hiddens": [256, 256]},
}
# the path of the policy module inside an algorithm checkpoint
_MODULE_PATH = ("learner_group", "learner", "rl_module", "default_policy")


@dataclass(frozen=True)
class RLlibConfig:
    """One distributed training run.

    Attributes
    ----------
    algo : "ppo" or "sac".
    total_timesteps : env steps to sample (training stops at the first iteration past them).
    num_env_runners : EnvRunner actors (one CPU each).
    envs_per_runner : envs stepped by each EnvRunner.
    env_kwargs : keyword arguments of ``gym.make("RotorManeuver-v0", ...)`` (JSON values only).
    seed : RLlib's seed (each EnvRunner's envs are seeded from it).
    hyperparameters : overrides of :data:`DEFAULT_RLLIB_HYPERPARAMETERS`.
    address : a Ray cluster's address, or None (a local instance).
    """

    algo: str = "ppo"
    total_timesteps: int = 100_000
    num_env_runners: int = 2
    envs_per_runner: int = 1
    env_kwargs: dict[str, Any] = field(default_factory=lambda: {"plant": "reduced"})
    seed: int = 0
    hyperparameters: dict[str, Any] = field(default_factory=dict)
    address: str | None = None

    def __post_init__(self) -> None:
        if self.algo not in RLLIB_ALGORITHMS:
            raise ValueError(f"algo must be one of {RLLIB_ALGORITHMS}, got {self.algo!r}")
        for name in ("total_timesteps", "num_env_runners", "envs_per_runner"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{name} must be a positive integer, got {value!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {self.seed!r}")
        unknown = set(self.hyperparameters) - set(DEFAULT_RLLIB_HYPERPARAMETERS[self.algo])
        if unknown:
            raise ValueError(f"hyperparameters: unknown for {self.algo}: {sorted(unknown)}")
        if self.address is not None and (not isinstance(self.address, str) or not self.address.strip()):
            raise ValueError(f"address must be a non-empty string or None, got {self.address!r}")
        try:
            json.dumps(self.env_kwargs)
        except TypeError as exc:
            raise ValueError(f"env_kwargs must hold JSON values only: {exc}") from exc

    def resolved_hyperparameters(self) -> dict[str, Any]:
        return {**DEFAULT_RLLIB_HYPERPARAMETERS[self.algo], **self.hyperparameters}

    def to_dict(self) -> dict[str, Any]:
        return {**asdict(self), "resolved_hyperparameters": self.resolved_hyperparameters()}


@dataclass(frozen=True)
class RLlibResult:
    run_dir: Path
    checkpoint_dir: Path
    env_steps: int
    iterations: int
    wall_s: float


def _make_env(env_config: dict[str, Any]) -> Any:
    import gymnasium as gym

    import rotorgym  # noqa: F401 - registers the env in the EnvRunner's process

    return gym.make(ENV_ID, **dict(env_config))


def algorithm_config(config: RLlibConfig) -> Any:
    """The RLlib ``AlgorithmConfig`` of ``config`` (nothing is started)."""
    hp = config.resolved_hyperparameters()
    model = {"fcnet_hiddens": list(hp.pop("fcnet_hiddens"))}
    base = PPOConfig() if config.algo == "ppo" else SACConfig()
    return (base.environment(RLLIB_ENV_NAME, env_config=dict(config.env_kwargs))
            .env_runners(num_env_runners=config.num_env_runners, num_envs_per_env_runner=config.envs_per_runner,
                         num_cpus_per_env_runner=1)
            .learners(num_learners=0)  # the update runs in the driver, which holds no CPU of its own
            .resources(num_cpus_for_main_process=0)
            .training(**hp)
            .rl_module(model_config=model)
            .debugging(seed=config.seed))


def _check_cpus(config: RLlibConfig) -> None:
    cpus = int(ray.cluster_resources().get("CPU", 0))
    if config.num_env_runners > cpus:
        raise ValueError(f"num_env_runners: {config.num_env_runners} EnvRunners need as many CPUs, and the Ray "
                         f"instance has {cpus} (RLlib would wait for them for ever)")


def _write_progress(path: Path, rows: list[dict[str, float]]) -> None:
    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)
    atomic_write(path, lambda fh: fh.write(text.getvalue().encode()))


def _save_checkpoint(algo: Any, dest: Path) -> None:
    """Replace ``dest`` by a new checkpoint; a reader sees the old one or the new one whole."""
    tmp = dest.with_name(f".{dest.name}.tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    algo.save_to_path(str(tmp))
    old = dest.with_name(f".{dest.name}.old")
    shutil.rmtree(old, ignore_errors=True)
    if dest.exists():
        os.replace(dest, old)
    os.replace(tmp, dest)
    shutil.rmtree(old, ignore_errors=True)


def train_rllib(config: RLlibConfig, run_dir: str | Path, say: Any = None) -> RLlibResult:
    """Train ``config`` on Ray RLlib and save the run to ``run_dir`` (module docstring).

    Parameters
    ----------
    config : the run; run_dir : its folder (created); say : callable for one progress line per
        iteration (None: quiet).

    Raises
    ------
    ValueError : more EnvRunners than the Ray instance has CPUs.
    """
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    write_json(run_dir / "config.json", config.to_dict())
    tic = time.perf_counter()
    started = connect(ray, None if config.address else max(config.num_env_runners, 1), config.address)
    algo = None
    try:
        _check_cpus(config)
        register_env(RLLIB_ENV_NAME, _make_env)
        algo = algorithm_config(config).build_algo()
        rows: list[dict[str, float]] = []
        steps = 0
        while steps < config.total_timesteps:
            result = algo.train()
            runners = result.get("env_runners", {})
            steps = int(result.get("num_env_steps_sampled_lifetime", runners.get("num_env_steps_sampled_lifetime", 0)))
            rows.append({"iteration": len(rows) + 1, "env_steps": steps,
                         "episode_return_mean": float(runners.get("episode_return_mean", np.nan)),
                         "episode_len_mean": float(runners.get("episode_len_mean", np.nan)),
                         "wall_s": time.perf_counter() - tic})
            _write_progress(run_dir / "progress.csv", rows)
            if say is not None:
                row = rows[-1]
                say(f"iteration {row['iteration']}: {steps} env steps, mean return "
                    f"{row['episode_return_mean']:.1f}, {row['wall_s']:.0f} s")
        checkpoint = run_dir / "checkpoint"
        _save_checkpoint(algo, checkpoint)
    finally:
        if algo is not None:
            algo.stop()
        if started:
            ray.shutdown()
    wall = time.perf_counter() - tic
    write_json(run_dir / "train_stats.json", {"env_steps": steps, "iterations": len(rows), "wall_s": wall})
    return RLlibResult(run_dir, checkpoint, steps, len(rows), wall)


class RLlibPolicy:
    """The policy network of an RLlib run, with SB3's ``predict`` interface.

    Parameters
    ----------
    run_dir : a folder written by :func:`train_rllib` (its ``checkpoint/``).

    Deterministic actions are the action distribution's mode (the Gaussian's mean), clipped to
    the env's [-1, 1] box, as RLlib's own action connector clips them.
    """

    def __init__(self, run_dir: str | Path) -> None:
        path = Path(run_dir, "checkpoint", *_MODULE_PATH)
        if not path.is_dir():
            raise ValueError(f"run_dir: {run_dir!s} holds no RLlib checkpoint (no {path})")
        self.module = RLModule.from_checkpoint(str(path))
        self._dist = self.module.get_inference_action_dist_cls()

    def predict(self, observation: NDArray[np.float32], state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[NDArray[np.float32], None]:
        """``(action, None)`` for one observation (n_obs,) or a batch (n, n_obs)."""
        obs = np.asarray(observation, dtype=np.float32)
        batch = obs[None] if obs.ndim == 1 else obs
        with torch.no_grad():
            out = self.module.forward_inference({"obs": torch.from_numpy(batch)})
            dist = self._dist.from_logits(out["action_dist_inputs"])
            sample: Any = (dist.to_deterministic() if deterministic else dist).sample()
        action = np.clip(np.asarray(sample.numpy()), -1.0, 1.0).astype(np.float32)
        return (action[0] if obs.ndim == 1 else action), None
