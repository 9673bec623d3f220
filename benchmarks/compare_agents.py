"""MPC versus RL on the same env, objective, seeds and disturbances (issue: SB3 baselines).

Agents on RotorManeuver-v0 (obstacle avoidance, profile actions with 2 nodes per window,
Dryden turbulence sigma_w = 0.5 m/s, 3 % mass variation, seeds 100..104): adaptive MPC,
reference-only MPC, the planned controls open loop, and PPO / SAC trained here on the same
env (``--rl-timesteps`` each on the target plant, after ``--curriculum-reduced-timesteps``
on the reduced plant; 0 skips them). The plant is the comprehensive one (``--plant``
overrides). RL trains without turbulence (the env's JSON-only training kwargs) and is
evaluated with it, like the MPC, which never sees it in advance either.

``--pretrained`` trains nothing: it flies the policies stored in ``benchmarks/policies/<name>/``
(``--policies`` another folder; each made by the ``rotorgym train`` command in its
``command.txt``, with the recipe of ``docs/rl.md``), one row per folder, ``train_env_steps``
and ``train_wall_s`` from its ``train_stats.json``. A residual policy flies its actions added
to the planned controls, as it was trained (``rotorgym.envs.wrappers``).

Figures (``--json PATH``): ``agents``, a dict per agent with ``rms`` (per output),
``success_rate``, ``mean_return``, ``train_env_steps``, ``train_wall_s``,
``inference_ms_per_step``, ``episode_windows`` (windows flown per episode; the maneuver is
``n_windows``) and ``terminations`` (the limit that ended each failed episode), and for a
stored policy ``policy`` (its folder), ``algo`` and ``residual``; plus ``plant`` and
``env_kwargs``; a figure of the seed-100
trajectories next to the JSON (its name with ``.png``).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import gymnasium as gym

import rotorgym  # noqa: F401
from rotorgym.cli import DEFAULT_PLANT
from rotorgym.envs import ENV_ID
from rotorgym.envs.disturbances import TurbulenceConfig
from rotorgym.interfaces import Agent
from rotorgym.io import write_json
from rotorgym.runs.agents import PlannedControlsAgent, PolicyAgent, env_kwargs_for, make_agent
from rotorgym.runs.evaluation import evaluate

SEEDS = (100, 101, 102, 103, 104)
POLICIES = Path(__file__).resolve().parent / "policies"


def stored_policies(folder: Path) -> list[Path]:
    """The run folders (with config.json and model.zip) in ``folder``, by name.

    Raises
    ------
    FileNotFoundError : ``folder`` holds none (naming it).
    """
    runs = sorted(p for p in folder.iterdir() if (p / "config.json").is_file() and (p / "model.zip").is_file()) \
        if folder.is_dir() else []
    if not runs:
        raise FileNotFoundError(f"--policies {folder}: no trained policies (folders with config.json and model.zip)")
    return runs


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--json", metavar="PATH")
    parser.add_argument("--plant", default=None)
    parser.add_argument("--rl-timesteps", type=int, default=30_000)
    parser.add_argument("--algos", default="ppo,sac")
    parser.add_argument("--curriculum-reduced-timesteps", type=int, default=0,
                        help="pre-train each RL agent this many steps on plant='reduced' first")
    parser.add_argument("--pretrained", action="store_true",
                        help="train nothing: fly the policies stored in --policies")
    parser.add_argument("--policies", type=Path, default=POLICIES, help="folder of stored policies (--pretrained)")
    args = parser.parse_args(argv)
    policies = stored_policies(args.policies) if args.pretrained else []
    plant = args.plant or DEFAULT_PLANT
    env_kwargs = {"plant": plant, "maneuver": "obstacle_avoidance", **env_kwargs_for("mpc"), "mass_variation": 0.03}
    env = gym.make(ENV_ID, **env_kwargs, turbulence=TurbulenceConfig(0.5))
    u = env.unwrapped
    results: dict[str, dict] = {}
    trajectories = {}

    def record(name: str, agent: Agent, train_steps: int = 0, train_wall: float = 0.0, **extra: object) -> None:
        res = evaluate(agent, env=env, seeds=SEEDS)
        windows = [len(t) - 1 for t in res.trajectories]
        results[name] = {**res.to_dict(), "train_env_steps": train_steps, "train_wall_s": train_wall,
                         "episode_windows": windows, **extra}
        trajectories[name] = res.trajectories[0]
        print(f"{name:<22} success {res.success_rate:5.0%}  return {res.mean_return:10.2f}  "
              f"airspeed rms {res.rms['airspeed_m_s']:7.3f}  altitude rms {res.rms['altitude_m']:7.3f}  "
              f"pitch rms {res.rms['pitch_rad']:6.3f}  {res.inference_ms_per_step:7.2f} ms/step  "
              f"train {train_steps:>8d} steps {train_wall:7.0f} s  windows {windows} {res.terminations}", flush=True)

    record("adaptive_mpc", make_agent("mpc", env))
    record("reference_only_mpc", make_agent("mpc-reference-only", env))
    record("planned_open_loop", PlannedControlsAgent())
    if policies:
        from rotorgym.baselines.train import load_agent, load_policy

        for run in policies:
            stats = json.loads((run / "train_stats.json").read_text()) if (run / "train_stats.json").is_file() else {}
            _, cfg = load_policy(run)
            record(run.name, load_agent(run), int(stats.get("env_steps", 0)), float(stats.get("wall_s", 0.0)),
                   policy=str(run.relative_to(POLICIES.parent) if run.is_relative_to(POLICIES.parent) else run),
                   algo=cfg.algo, residual=cfg.residual)
    elif args.rl_timesteps > 0:
        try:
            from rotorgym.baselines.config import TrainConfig
            from rotorgym.baselines.train import train
        except ImportError as exc:
            print(f"RL baselines skipped: {exc}")
        else:
            for algo in [a for a in args.algos.split(",") if a]:
                with tempfile.TemporaryDirectory() as tmp:
                    cfg = TrainConfig(algo=algo, total_timesteps=args.rl_timesteps, n_envs=2, seed=0,
                                      env_kwargs=env_kwargs, checkpoint_every=0, progress_bar=False,
                                      curriculum_reduced_timesteps=args.curriculum_reduced_timesteps)
                    tic = time.perf_counter()
                    res = train(cfg, Path(tmp) / algo)
                    wall = time.perf_counter() - tic
                    from rotorgym.baselines.train import load_policy

                    model, _ = load_policy(Path(tmp) / algo)
                    record(algo, PolicyAgent(model), res.env_steps, wall)
    out = {"plant": plant, "env_kwargs": {**env_kwargs, "turbulence_sigma_w_m_s": 0.5}, "seeds": list(SEEDS),
           "n_windows": int(env.unwrapped.n_steps), "agents": results}  # type: ignore[attr-defined]
    if args.json:
        write_json(args.json, out)
        try:
            import matplotlib

            matplotlib.use("Agg")
            import matplotlib.pyplot as plt

            fig, ax = plt.subplots(figsize=(8, 3.5))
            ax.plot(u.reference.y[:, 0], u.reference.y[:, 1], "k--", label="plan")
            for name, traj in trajectories.items():
                ax.plot(traj[:, 0], traj[:, 1], label=name)
            ax.set(xlabel="x (m)", ylabel="altitude (m)", title=f"seed {SEEDS[0]}, {plant} plant")
            ax.legend(fontsize=8)
            fig.savefig(Path(args.json).with_suffix(".png"), dpi=110, bbox_inches="tight")
        except ImportError:
            pass
    return 0


if __name__ == "__main__":
    sys.exit(main())
