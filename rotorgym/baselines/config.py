"""Training configuration of the Stable-Baselines3 baselines (plain data, JSON round trip).

:data:`DEFAULT_HYPERPARAMETERS` are SB3's documented defaults adapted to a 5 K-dimensional
continuous action and ~60-100-step episodes; ``preset="tuned"`` lays the values of
:mod:`rotorgym.baselines.hyperparams` over them, and ``TrainConfig.hyperparameters``
overrides any of them. Every value used is written out (``resolved_hyperparameters`` in a
run's ``config.json``), so nothing is hidden behind a preset.

Domain randomization (``randomization``; :func:`check_randomization`): env ``i`` of the vector
env flies the ``i % n``-th entry of each list, so a VecEnv of ``n_envs`` envs trains on a few
plants and turbulence levels at once:

* ``"turbulence_sigma_w_m_s"``: Dryden turbulence intensities (m/s), in every stage;
* ``"plant_defects"``: keyword arguments of :func:`rotorgym.envs.plants.synthetic_plant`
  (``drag_area_factor``, ``lift_slope_factor``, ``cg_x_offset_m``; a factor left out takes
  that function's default), in the pre-training
  stage only (``curriculum_reduced_timesteps``): its envs fly these synthetic plants instead
  of the nominal reduced one.

Mass and CG variation are the env's own per-episode ``mass_variation`` and
``cg_variation_m`` (``env_kwargs``).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

ALGORITHMS = ("ppo", "sac", "td3")
PRESETS = ("default", "tuned")
VEC_ENVS = ("subproc", "dummy", "native")
RANDOMIZATION_KEYS = ("turbulence_sigma_w_m_s", "plant_defects")
PLANT_DEFECT_KEYS = ("drag_area_factor", "lift_slope_factor", "cg_x_offset_m")

DEFAULT_HYPERPARAMETERS: dict[str, dict[str, Any]] = {
    # On-policy; n_steps x n_envs = 1024 transitions per update (about 10 episodes).
    # log_std_init -1: initial exploration std 0.37 of the action half range (+-2 deg collective),
    # since full-range random controls crash the unstable vehicle within a few windows.
    "ppo": {"learning_rate": 3e-4, "n_steps": 512, "batch_size": 128, "n_epochs": 10, "gamma": 0.99,
            "gae_lambda": 0.95, "clip_range": 0.2, "ent_coef": 0.0, "max_grad_norm": 0.5, "vf_coef": 0.5,
            "log_std_init": -1.0, "net_arch": [128, 128]},
    # Off-policy, entropy-regularized; one gradient step per env step.
    "sac": {"learning_rate": 3e-4, "buffer_size": 200_000, "batch_size": 256, "learning_starts": 1000,
            "gamma": 0.99, "tau": 0.005, "train_freq": 1, "gradient_steps": 1, "log_std_init": -1.0,
            "net_arch": [256, 256]},
    # Off-policy, deterministic actor with Gaussian exploration noise (std in action units).
    "td3": {"learning_rate": 1e-3, "buffer_size": 200_000, "batch_size": 256, "learning_starts": 1000,
            "gamma": 0.99, "tau": 0.005, "train_freq": 1, "gradient_steps": 1, "action_noise_std": 0.1,
            "net_arch": [256, 256]},
}


def check_randomization(randomization: dict[str, Any]) -> None:
    """Raise ``ValueError`` naming the entry of ``randomization`` (module docstring) that is wrong."""
    if not isinstance(randomization, dict):
        raise ValueError(f"randomization must be a dict, got {type(randomization).__name__}")
    unknown = sorted(set(randomization) - set(RANDOMIZATION_KEYS))
    if unknown:
        raise ValueError(f"randomization: unknown keys {unknown} (known: {', '.join(RANDOMIZATION_KEYS)})")
    sigmas = randomization.get("turbulence_sigma_w_m_s", [])
    if not isinstance(sigmas, list) or not all(isinstance(s, (int, float)) and math.isfinite(s) and s >= 0
                                               for s in sigmas):
        raise ValueError(f"randomization['turbulence_sigma_w_m_s'] must be a list of non-negative numbers, "
                         f"got {sigmas!r}")
    defects = randomization.get("plant_defects", [])
    if not isinstance(defects, list):
        raise ValueError(f"randomization['plant_defects'] must be a list of dicts, got {defects!r}")
    for i, d in enumerate(defects):
        if not isinstance(d, dict) or set(d) - set(PLANT_DEFECT_KEYS) or \
                not all(isinstance(v, (int, float)) and math.isfinite(v) for v in d.values()):
            raise ValueError(f"randomization['plant_defects'][{i}] must map some of {PLANT_DEFECT_KEYS} to "
                             f"numbers, got {d!r}")


def run_folder(path: str | Path) -> Path:
    """The run folder of ``path``: a run folder, or a model zip of one (``model.zip``,
    ``pretrained.zip`` or one in its ``checkpoints/``).

    Raises
    ------
    FileNotFoundError : ``path`` is none of these (naming what is missing).
    """
    p = Path(path)
    if p.suffix == ".zip":
        run_dir = p.parent.parent if p.parent.name == "checkpoints" else p.parent
        missing = [str(f) for f in (p, run_dir / "config.json") if not f.is_file()]
    else:
        run_dir = p
        missing = [f for f in ("config.json", "model.zip") if not (run_dir / f).is_file()]
    if missing:
        raise FileNotFoundError(f"{path}: not a run folder of 'rotorgym train' nor a model zip of one "
                                f"(missing {', '.join(missing)} in {run_dir})")
    return run_dir


def training_env_kwargs(env_kwargs: dict[str, Any]) -> dict[str, Any]:
    """The env's keyword arguments for training: a reduced or synthetic plant without
    ``plant_options`` gets its window compiled (``{"compile": True}``: the same numbers, several
    times faster, compiled once per machine), which pays over a training run's many steps."""
    if env_kwargs.get("plant") in ("reduced", "synthetic") and "plant_options" not in env_kwargs:
        return {**env_kwargs, "plant_options": {"compile": True}}
    return dict(env_kwargs)


@dataclass(frozen=True)
class TrainConfig:
    """One training run.

    Attributes
    ----------
    algo : "ppo", "sac" or "td3".
    total_timesteps : env steps on the target plant (after any curriculum stage).
    n_envs : envs of the vector env.
    seed : seeds SB3, the envs (``seed + i`` for env i) and evaluation.
    env_kwargs : keyword arguments of ``gym.make("RotorManeuver-v0", ...)`` (JSON values only).
    hyperparameters : overrides of the resolved hyper-parameters.
    curriculum_reduced_timesteps : if > 0, first train this many steps on ``plant="reduced"``
        (or on the synthetic plants of ``randomization["plant_defects"]``), then continue on
        ``env_kwargs["plant"]``.
    checkpoint_every : save a checkpoint every this many env steps (0: none).
    progress_bar : show SB3's progress bar (needs tqdm and rich).
    residual : the policy's action corrects the reference's planned controls
        (:class:`rotorgym.envs.wrappers.ResidualAction`); a reloaded policy is wrapped the same way.
    preset : "default" (:data:`DEFAULT_HYPERPARAMETERS`) or "tuned" (those overlaid with
        :data:`rotorgym.baselines.hyperparams.TUNED`).
    vec_env : "subproc" (one process per env when ``n_envs > 1``), "dummy" (all envs in
        this process: one core, no fork) or "native": the stages on the reduced or synthetic
        plants run on the compiled batch (:class:`rotorgym.envs.vector.RotorManeuverVectorEnv`,
        one batch per plant of ``randomization["plant_defects"]``, so ``pretrain_n_envs`` must
        be a multiple of their number), the others on subprocesses.
    pretrain_n_envs : envs of the pre-training stage (0: ``n_envs``); e.g. 64 on the native
        batch, then ``n_envs`` subprocesses on the comprehensive plant. When the two differ
        the pre-trained model is reloaded on the new envs (SB3's ``load``; an off-policy
        replay buffer starts empty there).
    randomization : domain randomization across the vector env's envs (module docstring).
    capped_reward : train on :class:`rotorgym.envs.wrappers.CappedWindowCost`'s reward (each
        window's cost capped at a window of termination penalty, so that crashing never pays).
    """

    algo: str = "ppo"
    total_timesteps: int = 200_000
    n_envs: int = 2
    seed: int = 0
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    hyperparameters: dict[str, Any] = field(default_factory=dict)
    curriculum_reduced_timesteps: int = 0
    checkpoint_every: int = 50_000
    progress_bar: bool = True
    residual: bool = False
    preset: str = "default"
    vec_env: str = "subproc"
    randomization: dict[str, Any] = field(default_factory=dict)
    capped_reward: bool = False
    pretrain_n_envs: int = 0

    def __post_init__(self) -> None:
        if self.algo not in ALGORITHMS:
            raise ValueError(f"algo must be one of {ALGORITHMS}, got {self.algo!r}")
        if self.preset not in PRESETS:
            raise ValueError(f"preset must be one of {PRESETS}, got {self.preset!r}")
        if self.vec_env not in VEC_ENVS:
            raise ValueError(f"vec_env must be one of {VEC_ENVS}, got {self.vec_env!r}")
        for name in ("residual", "capped_reward", "progress_bar"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name} must be True or False, got {getattr(self, name)!r}")
        for name in ("total_timesteps", "n_envs"):
            if not isinstance(getattr(self, name), int) or getattr(self, name) < 1:
                raise ValueError(f"{name} must be a positive integer, got {getattr(self, name)!r}")
        for name in ("curriculum_reduced_timesteps", "checkpoint_every", "pretrain_n_envs"):
            if not isinstance(getattr(self, name), int) or getattr(self, name) < 0:
                raise ValueError(f"{name} must be a non-negative integer, got {getattr(self, name)!r}")
        unknown = set(self.hyperparameters) - set(DEFAULT_HYPERPARAMETERS[self.algo])
        if unknown:
            raise ValueError(f"unknown hyperparameters for {self.algo}: {sorted(unknown)}")
        check_randomization(self.randomization)
        n_plants = len(self.randomization.get("plant_defects", []))
        if self.vec_env == "native" and self.curriculum_reduced_timesteps > 0 and n_plants and \
                self.pretraining_n_envs % n_plants:
            raise ValueError(f"pretrain_n_envs ({self.pretraining_n_envs}) must be a multiple of the "
                             f"{n_plants} plant_defects for vec_env='native' (one batch per plant)")
        try:
            json.dumps(self.env_kwargs)
        except TypeError as exc:
            raise ValueError(f"env_kwargs must hold JSON values only: {exc}") from exc

    @property
    def pretraining_n_envs(self) -> int:
        """Envs of the pre-training stage."""
        return self.pretrain_n_envs or self.n_envs

    def resolved_hyperparameters(self) -> dict[str, Any]:
        """SB3's hyper-parameters of this run: the defaults, the preset's values, the overrides."""
        preset: dict[str, Any] = {}
        if self.preset == "tuned":
            from rotorgym.baselines.hyperparams import tuned_hyperparameters

            preset = tuned_hyperparameters(self.algo, self.residual)
        return {**DEFAULT_HYPERPARAMETERS[self.algo], **preset, **self.hyperparameters}

    def to_dict(self) -> dict[str, Any]:
        return {**asdict(self), "resolved_hyperparameters": self.resolved_hyperparameters()}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> TrainConfig:
        """The config of ``data`` (:meth:`to_dict`'s; a config.json of a run that predates a
        field gets its default)."""
        data = {k: v for k, v in data.items() if k != "resolved_hyperparameters"}
        return cls(**data)

    @classmethod
    def load(cls, path: str | Path) -> TrainConfig:
        return cls.from_dict(json.loads(Path(path).read_text()))
