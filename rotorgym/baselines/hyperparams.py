"""Tuned hyper-parameters of the SB3 baselines (``TrainConfig(preset="tuned")``), rl-zoo3 style.

How they were chosen: from rl-baselines3-zoo's published values for the continuous-control
tasks nearest to this one (``hyperparams/ppo.yml``, ``sac.yml``, ``td3.yml``: the PyBullet
locomotion tasks and Pendulum / LunarLanderContinuous, read at DLR-RM/rl-baselines3-zoo),
adapted with the reasons given next to each value; no search was run here. What is shared:

* ``gamma`` 0.98 (the zoo's value for every PyBullet task): an episode is 60 windows (12 s) of
  obstacle avoidance, and 0.98 looks ~50 windows ahead, the whole maneuver, without the
  variance of longer horizons.
* ``net_arch`` [64, 64] instead of the zoo's [256, 256] / [400, 300]: a residual policy
  (:mod:`rotorgym.envs.wrappers`) learns a small feedback correction around the planned
  controls, not a locomotion gait, and the benchmark's stored policies must stay small
  (a few hundred kB) in the repository.
* the zoo's ``learning_starts`` 10 000 is ~170 of our episodes; 2 000 (~30 episodes) is
  enough to fill the replay buffer past the first crashes, at our few-hundred-k-step budgets.

The residual variants explore less: a residual action of 1 is already the full correction
half range (5 deg collective), while a non-residual action must reach the whole maneuver.
The merged values are written to each run's ``config.json`` (``resolved_hyperparameters``).
"""

from __future__ import annotations

from typing import Any

TUNED: dict[str, dict[str, Any]] = {
    # zoo HalfCheetahBulletEnv-v0 / Walker2DBulletEnv-v0 PPO: n_steps 512, batch 128,
    # gae_lambda 0.9, n_epochs 20, clip 0.4, max_grad_norm 0.5, log_std_init -2. Kept:
    # n_steps, batch, gae_lambda, max_grad_norm. Changed: lr 3e-4 (the zoo's 3e-5 is for
    # 16 envs x 2 M steps; we have 4-8 envs and ~1 M steps), n_epochs 10 and clip 0.2 (SB3's
    # defaults: 20 epochs at clip 0.4 overfit one batch of a few thousand transitions).
    "ppo": {"learning_rate": 3e-4, "n_steps": 512, "batch_size": 128, "n_epochs": 10, "gamma": 0.98,
            "gae_lambda": 0.9, "clip_range": 0.2, "ent_coef": 0.0, "max_grad_norm": 0.5,
            "log_std_init": -1.0, "net_arch": [64, 64]},
    # zoo HalfCheetahBulletEnv-v0 SAC: lr 7.3e-4, buffer 3e5, batch 256, gamma 0.98, tau 0.02,
    # train_freq 8, gradient_steps 8, learning_starts 1e4, log_std_init -3, net [400, 300].
    # Kept all but learning_starts and net_arch (module docstring).
    "sac": {"learning_rate": 7.3e-4, "buffer_size": 300_000, "batch_size": 256, "learning_starts": 2000,
            "gamma": 0.98, "tau": 0.02, "train_freq": 8, "gradient_steps": 8, "log_std_init": -3.0,
            "net_arch": [64, 64]},
    # zoo HalfCheetahBulletEnv-v0 TD3: gamma 0.98, buffer 2e5, learning_starts 1e4, normal
    # noise std 0.1, lr 1e-3, net [400, 300], one gradient step per env step (the zoo's
    # train_freq [1, "episode"] with gradient_steps -1). Here train_freq 8 / gradient_steps 8
    # (SAC's: the same ratio, fewer optimizer wake-ups on a shared CPU).
    "td3": {"learning_rate": 1e-3, "buffer_size": 200_000, "batch_size": 256, "learning_starts": 2000,
            "gamma": 0.98, "tau": 0.005, "train_freq": 8, "gradient_steps": 8, "action_noise_std": 0.1,
            "net_arch": [64, 64]},
}

# Residual policies: smaller initial exploration (module docstring). PPO log_std_init -1.5:
# std 0.22 of the residual half range (1.1 deg collective, 1.8 deg longitudinal cyclic); TD3
# noise 0.1 stays (0.5 deg collective).
RESIDUAL_OVERRIDES: dict[str, dict[str, Any]] = {
    "ppo": {"log_std_init": -1.5},
    "sac": {},
    "td3": {},
}


def tuned_hyperparameters(algo: str, residual: bool) -> dict[str, Any]:
    """The tuned values of ``algo`` (with the residual variant's overrides when ``residual``).

    Raises
    ------
    ValueError : an unknown ``algo``.
    """
    if algo not in TUNED:
        raise ValueError(f"algo must be one of {tuple(TUNED)}, got {algo!r}")
    return {**TUNED[algo], **(RESIDUAL_OVERRIDES[algo] if residual else {})}
