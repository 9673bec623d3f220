"""The ``rotorgym`` command.

Sub-commands
------------
fly       the main job: plan the maneuver, track it for several passes with the adaptive
          MPC while the reduced model learns (with --replan: re-plan when learning stalls, the
          full MMSA); tables, data and figures in an output folder
trim      a level-flight trim sweep of the reduced model, as a table (and JSON)
train     train a Stable-Baselines3 policy on RotorManeuver-v0 (needs the ``rl`` extra)
evaluate  fly an agent (trim, random, planned controls, a trained policy) and report tracking
sweep     many MMSA, tracking or evaluation jobs over a grid, as Ray tasks (needs the
          ``distributed`` extra); locally, or on a cluster with --address
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

import numpy as np

from rotorgym import __version__

if TYPE_CHECKING:
    from rotorgym.reduced.reference_model import ReferenceOptions

EXIT_USER_ERROR, EXIT_INTERRUPTED, EXIT_INTERNAL_ERROR = 2, 130, 1
PLANTS = ("comprehensive", "reduced", "synthetic")


class UserError(Exception):
    """A wrong invocation found after parsing (a path that cannot be written, an unknown agent)."""


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``prog: error: message (see prog --help)``, exit status 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USER_ERROR, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _int_at_least(minimum: int) -> Callable[[str], int]:
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"{value} is below {minimum}")
        return value

    return parse


def _finite(minimum: float = -math.inf, strict: bool = False) -> Callable[[str], float]:
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        if not math.isfinite(value) or value < minimum or (strict and value == minimum):
            bound = f" {'>' if strict else '>='} {minimum:g}" if math.isfinite(minimum) else ""
            raise argparse.ArgumentTypeError(f"{text!r} must be a finite number{bound}")
        return value

    return parse


def _check_writable_folder(path: str, argument: str) -> None:
    """``path`` is (or can be created as) a folder this process can write; else a UserError."""
    folder = Path(path)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".rotorgym-write-check-"):
            pass
    except OSError as exc:
        raise UserError(f"{argument} {path}: cannot write there ({exc.strerror or exc})") from None


def _check_writable_file(path: str | None, argument: str) -> None:
    if path is None:
        return
    if Path(path).is_dir():
        raise UserError(f"{argument} {path}: is a folder, not a file")
    _check_writable_folder(str(Path(path).parent), argument)


def _cmd_trim(args: argparse.Namespace) -> int:
    from rotorgym.io import write_json
    from rotorgym.reduced import ReducedModel
    from rotorgym.reduced.trim import KT_TO_M_S, trim_sweep

    if args.max_kt < args.min_kt:
        raise UserError(f"--max-kt {args.max_kt:g} is below --min-kt {args.min_kt:g}")
    if (args.max_kt - args.min_kt) / args.step_kt > 1000:
        raise UserError("--min-kt, --max-kt and --step-kt make more than 1000 trims")
    if not -500.0 <= args.altitude_m <= 11000.0:
        raise UserError(f"--altitude-m must be within [-500, 11000] m (the ISA troposphere), got {args.altitude_m:g}")
    _check_writable_file(args.json, "--json")
    options = reference_model_options(args)
    model = ReducedModel(**options)
    speeds_kt = np.arange(args.min_kt, args.max_kt + 1e-9, args.step_kt)
    sweep = trim_sweep(model, speeds_kt * KT_TO_M_S, altitude_m=args.altitude_m)
    rows = []
    print(f"{'kt':>5} {'coll deg':>9} {'tail deg':>9} {'long cyc deg':>13} {'pitch deg':>10} {'power kW':>9}")
    for kt, t in zip(speeds_kt, sweep):
        row = {"airspeed_kt": float(kt), "collective_deg": float(np.degrees(t.u[0])),
               "tail_collective_deg": float(np.degrees(t.u[1])),
               "long_cyclic_deg": float(np.degrees(t.u[3])), "pitch_deg": float(np.degrees(t.y[4])),
               "power_kw": t.power_W / 1e3}
        rows.append(row)
        print(f"{kt:5.0f} {row['collective_deg']:9.2f} {row['tail_collective_deg']:9.2f} "
              f"{row['long_cyclic_deg']:13.2f} {row['pitch_deg']:10.2f} {row['power_kw']:9.1f}")
    if args.json:
        write_json(args.json, {"model": "reduced (reference)", "reference_model": options,
                               "altitude_m": args.altitude_m, "trim": rows})
    return 0


def add_reference_model_arguments(parser: argparse.ArgumentParser) -> None:
    """``--reference-model`` (a preset of :data:`rotorgym.reduced.model.REFERENCE_PRESETS`) and
    ``--airframe``, ``--tail-rotor``, ``--blade-torsion`` (each overrides the preset's)."""
    from rotorgym.reduced.model import REFERENCE_PRESETS
    from rotorgym.reduced.reference_model import REFERENCE_OPTION_CHOICES

    parser.add_argument("--reference-model", choices=tuple(REFERENCE_PRESETS), default="paper",
                        help="reference model: 'paper' (default; the simpler one of the paper's kind) or "
                             "'plant_matched' (the plant's airframe in its rotor wake, delta-3 tail rotor, 1/rev "
                             "blade torsion)")
    for name, choices in REFERENCE_OPTION_CHOICES.items():
        parser.add_argument(f"--{name.replace('_', '-')}", choices=choices, default=None,
                            help=f"reference model's {name.replace('_', ' ')} (default: the preset's)")


def reference_model_options(args: argparse.Namespace) -> ReferenceOptions:
    """The ``ReducedModel`` options the arguments of :func:`add_reference_model_arguments` select."""
    from rotorgym.reduced.model import preset_options

    return preset_options(args.reference_model, airframe=args.airframe, tail_rotor=args.tail_rotor,
                             blade_torsion=args.blade_torsion)


# the plant the main job flies by default: the comprehensive multibody plant
DEFAULT_PLANT = "comprehensive"


def _cmd_fly(args: argparse.Namespace) -> int:
    from rotorgym.io import write_json
    from rotorgym.runs.mmsa import MMSAConfig, run_mmsa

    _check_writable_folder(args.out, "--out")
    _check_writable_file(args.json, "--json")
    plant = args.plant or DEFAULT_PLANT
    options = reference_model_options(args)
    from rotorgym.mpc.maneuvers3d import LIBRARY_3D

    args.maneuver = args.maneuver or ("slalom" if args.dof == 6 else "obstacle_avoidance")
    if (args.maneuver in LIBRARY_3D) != (args.dof == 6):
        raise UserError(f"--maneuver {args.maneuver} is a {'3-D' if args.maneuver in LIBRARY_3D else '2-D'} "
                         f"maneuver: use it with --dof {6 if args.maneuver in LIBRARY_3D else 3}")
    config = MMSAConfig(maneuver=args.maneuver, plant=plant, passes=args.passes, adaptive=not args.reference_only,
                        replan=args.replan, seed=args.seed, **options)
    print(f"rotorgym fly: {args.maneuver} on the {plant} plant, {args.passes} passes of adaptive MPC"
          f"{' (reference-only)' if args.reference_only else ''}"
          f"{', re-planning when a pass stops improving' if args.replan else ', every pass on the first plan'}"
          f"; output in {args.out}")
    if plant == "synthetic":
        print("  (the synthetic plant: the reduced model of a vehicle with known defects)")
    try:
        results = run_mmsa(config, args.out, resume=not args.no_resume,
                           progress=lambda m: print("  " + m, flush=True))
    except KeyboardInterrupt:
        print(f"rotorgym fly: interrupted; the passes completed so far are saved in {args.out}: the same "
              f"command resumes after them", file=sys.stderr)
        return EXIT_INTERRUPTED
    print(f"{'pass':>4} {'airspeed rms m/s':>17} {'altitude rms m':>15} {'pitch rms deg':>14} "
          f"{'q rms deg/s':>12} {'MPC ms med':>11} {'q prediction vs reference model':>32}")
    for r in results:
        print(f"{r.index:4d} {r.rms['airspeed_m_s']:17.3f} {r.rms['altitude_m']:15.3f} "
              f"{np.degrees(r.rms['pitch_rad']):14.3f} {np.degrees(r.rms['pitch_rate_rad_s']):12.3f} "
              f"{r.solve_ms['median']:11.1f} {r.prediction_fraction():32.0%}")
    print("  (q prediction: the adapted model's one-window pitch-rate prediction error after the first 2 s,"
          " as a fraction of the reference model's alone; the paper's Fig. 1)")
    try:
        from rotorgym.runs.figures import mmsa_figures

        for path in mmsa_figures(args.out):
            print(f"  figure: {path}")
    except ImportError:
        print("  (figures need matplotlib: matplotlib is a rotorgym dependency: reinstall rotorgym)")
    if args.json:
        write_json(args.json, {"config": {"maneuver": args.maneuver, "plant": plant, "passes": args.passes,
                                          "replan": args.replan, "reference_model": options},
                               "passes": [r.to_dict() for r in results]})
    return 0


# env settings a trained policy's inputs and outputs depend on: rotorgym evaluate takes them
# from the run's config.json
POLICY_ENV_KEYS = ("action_mode", "profile_nodes", "preview_s", "preview_nodes", "filter_cutoff_hz")
RL_EXTRA_MESSAGE = "this command needs the 'rl' extra: python -m pip install 'rotorgym[rl]'"


def _env_kwargs(args: argparse.Namespace) -> dict:
    return {"plant": args.plant, "maneuver": args.maneuver}


def _json_of(kind: type, argument: str) -> Callable[[str], Any]:
    """argparse type: a JSON value of ``kind`` (dict: "a JSON object", list: "a JSON list")."""
    name = "object" if kind is dict else "list"

    def parse(text: str) -> Any:
        import json

        try:
            value = json.loads(text)
        except json.JSONDecodeError as exc:
            raise argparse.ArgumentTypeError(f"{argument}: not JSON ({exc})") from None
        if not isinstance(value, kind):
            raise argparse.ArgumentTypeError(f"{argument}: must be a JSON {name}, got {text!r}")
        return value

    return parse


def _sigma_list(text: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a comma-separated list of numbers") from None
    if not values or not all(math.isfinite(v) and v >= 0 for v in values):
        raise argparse.ArgumentTypeError(f"{text!r}: intensities must be finite and >= 0")
    return values


def _train_env_kwargs(args: argparse.Namespace) -> dict:
    kwargs = _env_kwargs(args)
    if args.action_mode != "hold":
        kwargs.update(action_mode=args.action_mode, profile_nodes=args.profile_nodes)
    if args.mass_variation:
        kwargs["mass_variation"] = args.mass_variation
    if args.cg_variation:
        kwargs["cg_variation_m"] = args.cg_variation
    return kwargs


def _cmd_train(args: argparse.Namespace) -> int:
    import shlex

    _check_writable_folder(args.out, "--out")
    try:
        from rotorgym.baselines.config import TrainConfig
        from rotorgym.baselines.train import train
    except ImportError:
        print(RL_EXTRA_MESSAGE, file=sys.stderr)
        return 2
    randomization: dict = {}
    if args.turbulence:
        randomization["turbulence_sigma_w_m_s"] = args.turbulence
    if args.plant_defects:
        randomization["plant_defects"] = args.plant_defects
    try:
        config = TrainConfig(algo=args.algo, total_timesteps=args.timesteps, n_envs=args.n_envs, seed=args.seed,
                             env_kwargs=_train_env_kwargs(args), curriculum_reduced_timesteps=args.curriculum_reduced,
                             checkpoint_every=args.checkpoint_every, progress_bar=not args.no_progress,
                             residual=args.residual, preset=args.preset, vec_env=args.vec_env,
                             randomization=randomization, hyperparameters=args.hyperparameters or {},
                             capped_reward=args.capped_reward, pretrain_n_envs=args.pretrain_n_envs)
    except ValueError as exc:
        raise UserError(str(exc)) from None
    result = train(config, args.out, command=shlex.join(["rotorgym", *sys.argv[1:]]))
    print(f"trained {args.algo} for {result.env_steps} env steps in {result.wall_s:.1f} s -> {result.model_path}")
    return 0


def _cmd_evaluate(args: argparse.Namespace) -> int:
    import gymnasium as gym

    from rotorgym.baselines.config import run_folder
    from rotorgym.envs import ENV_ID
    from rotorgym.interfaces import Agent
    from rotorgym.io import write_json
    from rotorgym.runs.agents import AGENT_NAMES, env_kwargs_for, make_agent
    from rotorgym.runs.evaluation import evaluate

    trained = args.agent not in AGENT_NAMES
    try:
        run_dir = run_folder(args.agent) if trained else Path(".")
    except FileNotFoundError as exc:
        raise UserError(f"--agent {args.agent!r}: not one of {', '.join(AGENT_NAMES)} nor the folder (or a "
                        f"model zip) of a run trained by 'rotorgym train' ({exc})") from None
    _check_writable_file(args.json, "--json")
    env_kwargs = {**_env_kwargs(args), **env_kwargs_for(args.agent)}
    if trained:  # the policy's action and observation layout are its training env's
        import json

        trained_env = json.loads((run_dir / "config.json").read_text()).get("env_kwargs", {})
        env_kwargs.update({k: v for k, v in trained_env.items() if k in POLICY_ENV_KEYS})
    if args.mass_variation:
        env_kwargs["mass_variation"] = args.mass_variation
    if args.cg_variation:
        env_kwargs["cg_variation_m"] = args.cg_variation
    if args.turbulence:
        from rotorgym.envs.disturbances import TurbulenceConfig

        if len(args.turbulence) > 1:
            raise UserError(f"--turbulence: evaluate flies one intensity, got {len(args.turbulence)}")
        env_kwargs["turbulence"] = TurbulenceConfig(args.turbulence[0])
    env = gym.make(ENV_ID, **env_kwargs)
    agent: Agent
    if args.agent in AGENT_NAMES:
        agent = make_agent(args.agent, env, seed=args.seed)
    else:
        try:
            from rotorgym.baselines.train import load_agent
        except ImportError:
            print(RL_EXTRA_MESSAGE, file=sys.stderr)
            return 2
        agent = load_agent(args.agent)
    seeds = tuple(range(args.seed, args.seed + args.episodes))
    result = evaluate(agent, env=env, seeds=seeds)
    print(f"agent {args.agent}: success {result.success_rate:.0%}, mean return {result.mean_return:.1f}, "
          f"{result.inference_ms_per_step:.2f} ms/step")
    for k, v in result.rms.items():
        print(f"  rms {k:<18} {v:10.4f}")
    if args.json:
        write_json(args.json, {"agent": args.agent, **result.to_dict()})
    return 0


def _comma_list(parse: Callable[[str], object], choices: tuple[str, ...] = ()) -> Callable[[str], tuple]:
    """argparse type: a comma-separated list, each item parsed by ``parse`` (and one of ``choices``);
    ``a-b`` is the range of integers a..b where ``parse`` is int."""
    def split(text: str) -> tuple:
        items: list[object] = []
        for item in (t.strip() for t in text.split(",")):
            if not item:
                raise argparse.ArgumentTypeError(f"{text!r} has an empty item")
            if choices and item not in choices:
                raise argparse.ArgumentTypeError(f"{item!r} is not one of {', '.join(choices)}")
            low, dash, high = item.partition("-")
            if parse is int and dash and low.isdigit() and high.isdigit() and int(low) <= int(high):
                items.extend(range(int(low), int(high) + 1))
                continue
            try:
                items.append(parse(item))
            except ValueError:
                raise argparse.ArgumentTypeError(f"{item!r} is not a valid item") from None
        return tuple(items)

    return split


def _cmd_sweep(args: argparse.Namespace) -> int:
    from dataclasses import fields

    from rotorgym.runs.sweep import DistributedExtraMissing, SweepGrid, run_sweep

    _check_writable_folder(args.out, "--out")
    if args.workers is not None and args.address is not None:
        raise UserError("--workers sets the CPUs of the local Ray instance: a cluster (--address) has its own")
    from rotorgym.mpc.maneuvers import LIBRARY

    maneuvers = tuple(LIBRARY) if args.maneuvers == ("all",) else args.maneuvers
    try:
        grid = SweepGrid(kinds=args.kinds, maneuvers=maneuvers, seeds=args.seeds, mass_variations=args.mass_variations,
                         cg_variations_m=args.cg_variations_m, reference_models=args.reference_models,
                         plant=args.plant, passes=args.passes)
    except ValueError as exc:  # the grid names its field: name the option instead
        name = next((f.name for f in fields(SweepGrid) if str(exc).startswith(f.name)), None)
        raise UserError(f"--{name.replace('_', '-')}{str(exc)[len(name):]}" if name else str(exc)) from None
    try:
        result = run_sweep(grid, args.out, workers=args.workers, address=args.address, resume=not args.no_resume,
                           warm=not args.no_warm, progress=lambda m: print("  " + m, flush=True))
    except DistributedExtraMissing as exc:
        print(f"rotorgym sweep: {exc}", file=sys.stderr)
        return EXIT_USER_ERROR
    except KeyboardInterrupt:
        print(f"rotorgym sweep: interrupted; the jobs finished so far are recorded in {args.out}: the same command "
              f"resumes after them", file=sys.stderr)
        return EXIT_INTERRUPTED
    groups: dict[tuple[str, str, str], list[dict]] = {}
    for row in result.table["rows"]:
        groups.setdefault((row["maneuver"], row["kind"], row["reference_model"] or "-"), []).append(row)
    print(f"{'maneuver':<26} {'kind':<24} {'ref. model':<14} {'done':>5} {'failed':>6} {'airspeed rms':>13} "
          f"{'altitude rms':>13}")
    for (maneuver, kind, model), rows in groups.items():
        done = [r for r in rows if r["status"] == "done" and r["airspeed_rms_m_s"] is not None]
        mean = {k: np.mean([r[k] for r in done]) if done else math.nan for k in ("airspeed_rms_m_s", "altitude_rms_m")}
        print(f"{maneuver:<26} {kind:<24} {model:<14} {len(done):5d} {sum(r['status'] == 'failed' for r in rows):6d} "
              f"{mean['airspeed_rms_m_s']:13.3f} {mean['altitude_rms_m']:13.3f}")
    print(f"  ran {result.ran} jobs ({result.failed} of the grid failed), skipped {result.skipped} done before; "
          f"table: {Path(args.out) / 'sweep.json'}, {Path(args.out) / 'sweep.csv'}")
    print(f"  figure: {result.figure}" if result.figure else "  (no figure: matplotlib is missing or no job is done)")
    return 0


def _cmd_train_distributed(args: argparse.Namespace) -> int:
    _check_writable_folder(args.out, "--out")
    try:
        from rotorgym.baselines.config import training_env_kwargs
        from rotorgym.baselines.rllib import RLlibConfig, train_rllib
    except ImportError:
        print("this command needs the 'distributed' extra: python -m pip install 'rotorgym[distributed]'",
              file=sys.stderr)
        return 2
    env_kwargs = training_env_kwargs(_env_kwargs(args))
    config = RLlibConfig(algo=args.algo, total_timesteps=args.timesteps, num_env_runners=args.env_runners,
                         envs_per_runner=args.envs_per_runner, env_kwargs=env_kwargs, seed=args.seed,
                         address=args.address)
    result = train_rllib(config, args.out, say=print)
    print(f"trained {args.algo} on RLlib for {result.env_steps} env steps ({result.iterations} iterations) in "
          f"{result.wall_s:.1f} s -> {result.checkpoint_dir}")
    return 0


def _add_env_args(parser: argparse.ArgumentParser) -> None:
    from rotorgym.mpc.maneuvers import LIBRARY

    parser.add_argument("--plant", default="comprehensive", choices=PLANTS,
                        help="comprehensive (default) | reduced | synthetic")
    parser.add_argument("--maneuver", default="obstacle_avoidance", choices=("trim_hold", *sorted(LIBRARY)),
                        help="maneuver name (default obstacle_avoidance; trim_hold: 60 kt level flight)")
    parser.add_argument("--seed", type=_int_at_least(0), default=0, help="env seed (disturbances, vehicle variation)")


def _add_variation_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--mass-variation", type=_finite(0.0), default=0.0,
                        help="relative std of the gross mass per episode")
    parser.add_argument("--cg-variation", type=_finite(0.0), default=0.0, help="std of the CG shift per episode (m)")
    parser.add_argument("--turbulence", type=_sigma_list, default=None,
                        help="Dryden sigma_w (m/s); train: a comma-separated list, one per env in turn")


def build_parser() -> argparse.ArgumentParser:
    from rotorgym.mpc.maneuvers import LIBRARY
    from rotorgym.mpc.maneuvers3d import LIBRARY_3D

    parser = _Parser(
        prog="rotorgym",
        description="Maneuver simulation with a comprehensive helicopter model: planning, "
        "adaptive NMPC tracking and on-line reduced-model learning.",
    )
    parser.add_argument("--version", action="version", version=f"rotorgym {__version__}")
    parser.add_argument("--debug", action="store_true", help="show the traceback of an error")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser)
    fly = sub.add_parser("fly", help="the main job: plan, then track with adaptive MPC over passes (MMSA)")
    fly.add_argument("--maneuver", default=None, choices=sorted(LIBRARY) + sorted(LIBRARY_3D),
                     help="library maneuver to plan and track (default obstacle_avoidance; with --dof 6 slalom)")
    fly.add_argument("--dof", type=int, choices=(3, 6), default=3,
                     help="3 (default): longitudinal; 6: the 3-D maneuvers on the 6-DOF model and env")
    fly.add_argument("--plant", default=None, choices=PLANTS, help="comprehensive (default) | synthetic | reduced")
    fly.add_argument("--passes", type=_int_at_least(1), default=4,
                     help="trackings of the maneuver (default 4); a finished run in --out extends to this many")
    fly.add_argument("--out", default="runs/fly", help="output folder (pass data, weights, figures)")
    fly.add_argument("--json", metavar="PATH", help="also write the per-pass metrics to PATH")
    fly.add_argument("--reference-only", action="store_true", help="no learning (the comparison baseline)")
    fly.add_argument("--replan", action="store_true",
                     help="the full MMSA: re-plan with the adapted model when a pass stops improving "
                          "(default: every pass tracks the first plan, as in the paper's Figs. 1-3)")
    fly.add_argument("--no-resume", action="store_true", help="start over instead of resuming a run in --out")
    add_reference_model_arguments(fly)
    fly.add_argument("--seed", type=_int_at_least(0), default=0, help="env seed (disturbances, if configured)")
    fly.set_defaults(func=_cmd_fly)
    trim = sub.add_parser("trim", help="level-flight trim sweep of the reduced model")
    trim.add_argument("--min-kt", type=_finite(0.0), default=0.0, help="lowest airspeed (kt)")
    trim.add_argument("--max-kt", type=_finite(0.0), default=150.0, help="highest airspeed (kt)")
    trim.add_argument("--step-kt", type=_finite(0.0, strict=True), default=10.0, help="airspeed step (kt)")
    trim.add_argument("--altitude-m", type=_finite(), default=0.0, help="altitude (m, ISA)")
    trim.add_argument("--json", metavar="PATH", help="also write the sweep to PATH")
    add_reference_model_arguments(trim)
    trim.set_defaults(func=_cmd_trim)
    tr = sub.add_parser("train", help="train an SB3 policy (PPO, SAC, TD3) on RotorManeuver-v0")
    tr.add_argument("--algo", choices=["ppo", "sac", "td3"], default="ppo")
    tr.add_argument("--timesteps", type=_int_at_least(1), default=200_000, help="env steps on the target plant")
    tr.add_argument("--n-envs", type=_int_at_least(1), default=2, help="parallel env workers")
    tr.add_argument("--curriculum-reduced", type=_int_at_least(0), default=0,
                    help="pre-train this many steps on the reduced plant first")
    tr.add_argument("--checkpoint-every", type=_int_at_least(0), default=50_000,
                    help="env steps between checkpoints (0: none)")
    tr.add_argument("--no-progress", action="store_true", help="no progress bar")
    tr.add_argument("--out", default="runs/train", help="run folder (config, model, checkpoints, logs)")
    tr.add_argument("--residual", action="store_true",
                    help="the policy's action corrects the reference's planned controls (rotorgym.envs.wrappers)")
    tr.add_argument("--capped-reward", action="store_true",
                    help="train with window costs capped at a window of termination penalty (crashing never pays)")
    tr.add_argument("--preset", choices=("default", "tuned"), default="default",
                    help="hyper-parameters: SB3-based defaults, or the tuned ones (rotorgym.baselines.hyperparams)")
    tr.add_argument("--hyperparameters", type=_json_of(dict, "--hyperparameters"), default=None,
                    help='JSON object of hyper-parameter overrides, e.g. \'{"learning_rate": 1e-4}\'')
    tr.add_argument("--vec-env", choices=("subproc", "dummy", "native"), default="subproc",
                    help="envs in subprocesses (default), all in this process, or native: the reduced and "
                    "synthetic stages on the compiled batch (rotorgym.envs.vector), the others in subprocesses")
    tr.add_argument("--pretrain-n-envs", type=_int_at_least(0), default=0,
                    help="envs of the pre-training stage (0: --n-envs), e.g. 64 on the native batch")
    tr.add_argument("--action-mode", choices=("hold", "profile"), default="hold", help="the env's action mode")
    tr.add_argument("--profile-nodes", type=_int_at_least(1), default=2, help="control nodes per window (profile)")
    tr.add_argument("--plant-defects", type=_json_of(list, "--plant-defects"),
                    default=None, help="JSON list of synthetic_plant factors, one plant per env of the "
                    "pre-training stage, e.g. '[{\"drag_area_factor\": 1.3}]'")
    _add_env_args(tr)
    _add_variation_args(tr)
    tr.set_defaults(func=_cmd_train)
    ev = sub.add_parser("evaluate", help="fly an agent and report tracking errors")
    ev.add_argument("--agent", default="trim",
                    help="mpc (adaptive) | mpc-reference-only | trim | random | planned | PATH of a trained run")
    ev.add_argument("--episodes", type=_int_at_least(1), default=3,
                    help="episodes to fly (seeds seed, seed + 1, ...)")
    ev.add_argument("--json", metavar="PATH", help="also write the result to PATH")
    _add_env_args(ev)
    _add_variation_args(ev)
    ev.set_defaults(func=_cmd_evaluate)
    from rotorgym.reduced.model import REFERENCE_PRESETS
    from rotorgym.runs.sweep.grid import KINDS

    sw = sub.add_parser("sweep", help="many MMSA, tracking or evaluation jobs as Ray tasks (extra 'distributed')")
    sw.add_argument("--kinds", type=_comma_list(str, KINDS), default=("adaptive", "reference-only"),
                    help=f"job kinds, comma-separated: {', '.join(KINDS)} (default adaptive,reference-only)")
    sw.add_argument("--maneuvers", type=_comma_list(str, ("all", *LIBRARY)), default=("obstacle_avoidance",),
                    help="library maneuvers, comma-separated, or 'all' (default obstacle_avoidance)")
    sw.add_argument("--seeds", type=_comma_list(int), default=(0,), help="env seeds, e.g. 0,1,2 or 0-4 (default 0)")
    sw.add_argument("--mass-variations", type=_comma_list(float), default=(0.0,),
                    help="relative std of the gross mass drawn per seed, e.g. 0,0.03 (default 0)")
    sw.add_argument("--cg-variations-m", type=_comma_list(float), default=(0.0,),
                    help="std of the CG shift drawn per seed (m; default 0); every mass variation with every one")
    sw.add_argument("--reference-models", type=_comma_list(str, tuple(REFERENCE_PRESETS)), default=("paper",),
                    help="the MPC's reference-model presets, comma-separated (default paper)")
    sw.add_argument("--plant", default="comprehensive", choices=PLANTS,
                    help="comprehensive (default) | reduced | synthetic")
    sw.add_argument("--passes", type=_int_at_least(1), default=1, help="passes of the tracking kinds (default 1)")
    sw.add_argument("--workers", type=_int_at_least(1), default=None,
                    help="CPUs of the local Ray instance (default: all of this machine's)")
    sw.add_argument("--address", default=None,
                    help="join this Ray cluster instead (the address 'ray start --head' prints)")
    sw.add_argument("--out", default="runs/sweep", help="output folder (a record per job, sweep.json/.csv/.png)")
    sw.add_argument("--no-resume", action="store_true", help="run every job again instead of skipping the done ones")
    sw.add_argument("--no-warm", action="store_true", help="no warm-up of plans and compiled code in the driver")
    sw.set_defaults(func=_cmd_sweep)
    td = sub.add_parser("train-distributed",
                        help="train PPO or SAC with Ray RLlib's EnvRunners, locally or on a cluster "
                             "(extra 'distributed')")
    td.add_argument("--algo", choices=["ppo", "sac"], default="ppo")
    td.add_argument("--timesteps", type=_int_at_least(1), default=100_000, help="env steps to sample")
    td.add_argument("--env-runners", type=_int_at_least(1), default=2,
                    help="EnvRunner actors, one CPU each (default 2)")
    td.add_argument("--envs-per-runner", type=_int_at_least(1), default=1,
                    help="envs each EnvRunner steps (default 1)")
    td.add_argument("--address", default=None,
                    help="join this Ray cluster (the address 'ray start --head' prints); default: a local instance")
    td.add_argument("--out", default="runs/train-distributed", help="run folder (config, checkpoint, progress.csv)")
    _add_env_args(td)
    td.set_defaults(func=_cmd_train_distributed)
    for command in (fly, trim, tr, ev, sw, td):  # --debug after the command too; given before it, it stays
        command.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                             help="show the traceback of an error")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command; a user error is one line on stderr and exit status 2, an interrupt 130,
    an internal error one line and 1 (``--debug`` shows the traceback instead)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    prog = f"rotorgym {args.command}"
    try:
        return int(args.func(args))
    except (UserError, ValueError, TypeError, OSError) as exc:
        if args.debug:
            raise
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return EXIT_USER_ERROR
    except KeyboardInterrupt:
        if args.debug:
            raise
        print(f"{prog}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except Exception as exc:  # noqa: BLE001 - the command line shows one line, not a traceback
        if args.debug:
            raise
        where = traceback.extract_tb(exc.__traceback__)[-1]
        print(f"{prog}: internal error: {type(exc).__name__}: {exc} (at {Path(where.filename).name}:{where.lineno}; "
              f"run with --debug for the traceback)", file=sys.stderr)
        return EXIT_INTERNAL_ERROR


if __name__ == "__main__":
    sys.exit(main())
