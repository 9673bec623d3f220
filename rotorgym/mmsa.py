"""The Multi-Model Steering Algorithm: repeated tracking with learning, re-planning on stall.

The loop above environment and agent (paper, introduction and Figs. 4-5): plan the maneuver
on the reduced model, fly it with the adaptive MPC window by window (act, steer, adapt), and
repeat the whole maneuver (passes) with the learned weights; when a pass no longer improves
the tracking, re-plan with the adapted reduced model and continue, up to a pass limit. Plans
keep a control margin for the tracker (:data:`PLAN_MARGIN`); a re-plan that the plant then
tracks worse than the plan before it is undone (the learned weights are kept).

What a re-plan buys depends on the first plan (``benchmarks/tracking.py``, comprehensive
plant). Planned to the vehicle's limits (``plan_margin=0``, the paper's procedure), the
minimum-time plan is partly infeasible for the plant: the airspeed error levels off at 0.49
m/s RMS and the re-plan with the adapted model brings it to 0.13 (tracking cost 0.67 ->
0.13). With the default margin the first plan is nearly feasible (0.053 m/s from pass 2 on);
the re-plan is 0.2 s faster and gets there by flying where no pass has been (2 s at the
rotor-speed limit, 24 deg of nose-up flare against 21, collective down to 0.3 deg), where the
learned defect extrapolates, and tracks worse (0.125 m/s on pass 4), so it is undone. With
the plant-matched reference model (``REFERENCE_PRESETS["plant_matched"]``: the plant's
airframe, delta-3 tail rotor and 1/rev blade torsion) even the plan to the limits is feasible
(0.095 m/s by pass 3) and its re-plan is undone too (0.170 m/s): re-planning pays where the
reference model's plan is not one the plant can fly.

Each pass is saved to ``out_dir`` as ``pass_NN.npz`` (time histories) and ``pass_NN.json``
(metrics), with the weights and RLS state in ``params_NN.npz``; ``mmsa.json`` lists the
completed passes. All files are written atomically; a run started again on the same folder
with the same configuration resumes after the last completed pass.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import rotorgym  # noqa: F401 - registers the environments
from rotorgym.cache import content_hash
from rotorgym.envs import ENV_ID
from rotorgym.envs.references import planned_reference
from rotorgym.evaluation import OUTPUTS, output_errors
from rotorgym.io import write_json, write_npz
from rotorgym.mpc.agent import AdaptiveMPCAgent
from rotorgym.mpc.horizon import reference_on_horizon
from rotorgym.mpc.tracker import TrackerConfig
from rotorgym.reduced import ReducedModel
from rotorgym.reduced.adaptation import AdaptationConfig
from rotorgym.reduced.conventions import IOMEGA, IQ
from rotorgym.reduced.defect import DefectConfig
from rotorgym.reduced.model import REFERENCE_PRESETS
from rotorgym.reduced.reference_model import check_reference_options
from rotorgym.reduced.simulate import WindowSimulator
from rotorgym.spaces import ACTION_HALF_RANGE

# The defect learned while the MPC flies: without the controls among its inputs, so that
# learning cannot bias the model's control derivatives through the feedback's correlation
# of controls and states (closed-loop identification). Measured on the comprehensive plant
# (benchmarks/tracking.py, passes 1-3, with the paper's three networks): the adapted
# pitch-rate prediction error after 2 s is 40 / 27 / 25 % of the reference model's, against
# 46 / 30 / 26 % with the controls. With the fourth network, on the rotor-speed equation (not
# in the paper), whose defect on that plant is as large as the others' (engine lag,
# windmilling descent), same plan: tracking cost 0.34 / 0.11 / 0.07 on passes 1 / 2 / 4
# instead of 0.30 / 0.25 / 0.23, airspeed RMS 0.054 m/s on pass 4 instead of 0.077; a plan to
# the limits re-planned with it tracks to 0.125 m/s on its third pass instead of 0.32.
CLOSED_LOOP_DEFECT = DefectConfig(include_controls=False, rotor_speed=True)
# RLS memory of about 500 nodes (50 s) instead of 100: in Dryden turbulence (sigma_w 0.5 m/s,
# benchmarks/compare_agents.py) the shorter memory chases the gusts and 2 of 5 episodes end
# at the load-factor limit, against 1 of 5; without turbulence the two track alike.
CLOSED_LOOP_ADAPTATION = AdaptationConfig(forgetting_factor=0.998)
# Plans keep 10 % of each control's range (and of the power limit) free for the tracker: the
# control margin handling-qualities practice asks of a maneuver (MIL-H-8501A, ADS-33E-PRF),
# and what a minimum-time plan on the reduced model otherwise uses up (on the comprehensive
# plant the plan at the limits rides the power limit and the -12 deg cyclic stop for 4 s,
# and the same-plan airspeed error plateaus at 0.49 m/s RMS against 0.053 m/s with the
# margin; the planned maneuver takes 12.4 s instead of 11.8 s). benchmarks/tracking.py.
PLAN_MARGIN = 0.1
# the one-window predictions of a pass: weights before each window, reference model alone,
# weights at the pass's end (_prediction_rms)
PREDICTIONS = ("adapted", "reference", "hindsight")
# reference-model options added after the first run folders were written
_LATER_OPTIONS = ("tail_rotor", "blade_torsion")


@dataclass(frozen=True)
class MMSAConfig:
    """Settings of a run.

    maneuver : library maneuver name; plant : env plant ("comprehensive", "synthetic", ...);
    passes : maximum number of trackings of the maneuver; adaptive : learn on line (False:
    reference-only MPC, the comparison baseline); replan : re-plan with the adapted model when
    a pass improves the airspeed RMS error by less than ``stall_tolerance`` (fraction);
    max_replans : re-planning limit; plan_margin : ``Limits.control_margin_fraction`` of
        every plan the run makes (default :data:`PLAN_MARGIN`; 0: plans to the vehicle's
        limits); seed : env seed;
    compiled : compile the MPC's derivative code (disk-cached); tracker, adaptation, defect:
    the MPC's, the learning's and the neural defect's settings; airframe, tail_rotor,
    blade_torsion: the reference model's options (``ReducedModel(...)``; presets:
    :data:`rotorgym.reduced.model.REFERENCE_PRESETS`). They are the MPC's model only: the
    env's ``"reduced"`` and ``"synthetic"`` plants stay built on the paper's reference model
    (the env does not depend on the agent), so with other options the synthetic plant's
    defect includes the differences between the two reference models.
    """

    maneuver: str = "obstacle_avoidance"
    plant: str = "comprehensive"
    passes: int = 4
    adaptive: bool = True
    replan: bool = True
    stall_tolerance: float = 0.10
    max_replans: int = 1
    plan_margin: float = PLAN_MARGIN
    seed: int = 0
    compiled: bool = True
    tracker: TrackerConfig = field(default_factory=lambda: TrackerConfig(real_time_iteration=True))
    adaptation: AdaptationConfig = field(default_factory=lambda: CLOSED_LOOP_ADAPTATION)
    defect: DefectConfig = field(default_factory=lambda: CLOSED_LOOP_DEFECT)
    airframe: str = "uniform_downwash"
    tail_rotor: str = "in_plane"
    blade_torsion: str = "collective"

    def __post_init__(self) -> None:
        if not isinstance(self.passes, int) or self.passes < 1:
            raise ValueError(f"passes must be a positive integer, got {self.passes!r}")
        if not 0 <= self.stall_tolerance < 1:
            raise ValueError(f"stall_tolerance must be in [0, 1), got {self.stall_tolerance}")
        check_reference_options(airframe=self.airframe, tail_rotor=self.tail_rotor, blade_torsion=self.blade_torsion)

    def key(self) -> str:
        """Hash of the settings; a run folder resumes only under the same key. Options added
        after the first runs leave the key unchanged at their defaults, so those runs resume."""
        settings = asdict(self)
        for name in _LATER_OPTIONS:
            if settings[name] == REFERENCE_PRESETS["paper"][name]:
                del settings[name]
        return content_hash(settings)


@dataclass
class PassResult:
    """Metrics of one pass: per-output RMS and max |error|, MPC solve times, events.

    ``tracking_cost`` is the time mean of the tracker's state cost ``||y - y*||^2_S`` (the
    paper's problem (4) without the control-rate term, weights of the run's tracker) over the
    flown part of the pass: one number that weighs all seven outputs as the MPC does.
    ``prediction_rms`` holds the one-window prediction errors (``_prediction_rms``: adapted,
    reference-only and hindsight, pitch rate and rotor speed, whole pass and after 2 s), and
    ``prediction_by_window`` the pitch-rate ones window by window (``_prediction_by_window``:
    the time history of the paper's Fig. 1).
    """

    index: int
    rms: dict[str, float]
    max_abs: dict[str, float]
    solve_ms: dict[str, float]
    fallbacks: int
    terminated: str | None
    replanned_before: bool
    prediction_rms: dict[str, float]
    tracking_cost: float = float("nan")
    reverted_before: bool = False
    prediction_by_window: dict[str, list[float]] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def prediction_fraction(self, name: str = "adapted") -> float:
        """Pitch-rate prediction RMS after 2 s of ``name`` ("adapted" or "hindsight") as a
        fraction of the reference model's (the paper's Fig. 1 figure); NaN for a pass without it."""
        return self.prediction_rms[f"{name}_after_2s"] / self.prediction_rms["reference_after_2s"]


def _pass(env: gym.Env, agent: AdaptiveMPCAgent, seed: int, predictor: WindowSimulator,
          p0: np.ndarray) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    obs, info = env.reset(seed=seed, options={"reference": agent.reference})
    unwrapped = env.unwrapped
    agent.reset(info["y"], info["u"], 0.0)
    rec: dict[str, list] = {k: [] for k in ("t", "y", "u", "q_pred_adapted", "q_pred_reference",
                                            "omega_pred_adapted", "omega_pred_reference")}
    windows: list[tuple[np.ndarray, np.ndarray]] = []  # (start state, control profile) flown
    solve_ms, fallbacks, term_reason = [], 0, None
    stride = 1  # plant samples per predictor step; set by the first window flown
    y, u, t = info["y"], info["u"], 0.0
    while True:
        nodes = agent.act(t, y, u)
        sol = agent.history[-1].solution
        solve_ms.append(sol.solve_ms)
        fallbacks += int(sol.fallback)
        action = np.clip((nodes - unwrapped.u_trim) / ACTION_HALF_RANGE, -1.0, 1.0).astype(np.float32)
        p_before = agent.p.copy()
        obs, _, term, trunc, info = env.step(action)
        if "y_window" not in info:  # plant diverged: nothing flown
            term_reason = info.get("termination")
            break
        stride = max((info["y_window"].shape[0] - 1) // predictor.n_substeps, 1)
        prof = info["u_window"][::stride]
        for name, p in (("adapted", p_before), ("reference", p0)):
            states = predictor(y, prof, p)[1:]
            rec[f"q_pred_{name}"].append(states[:, IQ])
            rec[f"omega_pred_{name}"].append(states[:, IOMEGA])
        windows.append((y, prof))
        rec["t"].append(info["t_window_s"][1:])
        rec["y"].append(info["y_window"][1:])
        rec["u"].append(info["u_window"][1:])
        agent.observe_window(info["t_window_s"], info["y_window"], info["u_window"])
        y, u, t = info["y"], info["u"], info["t_s"]
        if term or trunc:
            term_reason = info.get("termination") if term else None
            break
    # hindsight: the weights the pass ended with, on every window it flew
    hindsight = [predictor(y0, prof, agent.p)[1:] for y0, prof in windows]
    rec["q_pred_hindsight"] = [s[:, IQ] for s in hindsight]
    rec["omega_pred_hindsight"] = [s[:, IOMEGA] for s in hindsight]
    data = {k: np.concatenate(v) if v else np.zeros(0) for k, v in rec.items()}
    return data, {"solve_ms": solve_ms, "fallbacks": fallbacks, "terminated": term_reason, "stride": stride}


def _prediction_rms(data: dict[str, np.ndarray], stride: int) -> dict[str, float]:
    """RMS one-window prediction errors of the pass: pitch rate (keys :data:`PREDICTIONS`
    ``adapted``, ``reference``, ``hindsight``, and ``*_after_2s`` for the paper's figure, once the model has
    had 2 s to learn) and rotor speed (the same keys prefixed ``omega_``).

    ``adapted`` predicts each window with the weights learned before it (what the MPC had),
    ``reference`` with the reference model alone, ``hindsight`` with the weights the pass
    ended with. ``hindsight`` separates the two reasons the adapted error is not zero: what it
    has over ``adapted`` is the cost of learning on line (each window predicted before its own
    data is seen); what remains of it is the part of the defect along this flight that the
    networks, fitted by the adaptation's rule and memory, do not represent."""
    t = data["t"]
    if not t.size:
        return {f"{s}{n}{a}": float("nan") for s in ("", "omega_") for n in PREDICTIONS for a in ("", "_after_2s")}
    sub = slice(stride - 1, None, stride)  # the predictor's grid within the plant's
    late = t[sub] > 2.0
    out = {}
    for prefix, key, col in (("", "q", IQ), ("omega_", "omega", IOMEGA)):
        true = data["y"][sub, col]
        for name in PREDICTIONS:
            err = data[f"{key}_pred_{name}"] - true
            out[f"{prefix}{name}"] = float(np.sqrt(np.mean(err**2)))
            out[f"{prefix}{name}_after_2s"] = float(np.sqrt(np.mean(err[late] ** 2))) if late.any() else float("nan")
    return out


def _prediction_by_window(data: dict[str, np.ndarray], stride: int, n_sub: int) -> dict[str, list[float]]:
    """Pitch-rate prediction RMS of each window of the pass (rad/s): ``t_s`` the windows' start
    times (s) and ``adapted``, ``reference``, ``hindsight`` as in :func:`_prediction_rms`."""
    n_windows = data["q_pred_adapted"].size // n_sub
    if not n_windows:
        return {"t_s": [], **{name: [] for name in PREDICTIONS}}
    n_plant = stride * n_sub  # plant samples per window (the window's start sample is not stored)
    t = data["t"]
    out = {"t_s": (t[::n_plant][:n_windows] - (t[1] - t[0] if t.size > 1 else 0.0)).tolist()}
    true = data["y"][stride - 1::stride, IQ][:n_windows * n_sub].reshape(n_windows, n_sub)
    for name in PREDICTIONS:
        err = data[f"q_pred_{name}"].reshape(n_windows, n_sub) - true
        out[name] = np.sqrt(np.mean(err**2, axis=1)).tolist()
    return out


def _pass_result_from_json(saved: dict[str, Any]) -> PassResult:
    """A :class:`PassResult` from its JSON: metrics written as null (NaN) are NaN again, and
    prediction keys added after the pass was saved are NaN, so every pass has the same keys."""
    def number(v: Any) -> float:
        return float("nan") if v is None else v

    fields = dict(saved)
    for name in ("rms", "max_abs", "solve_ms"):
        fields[name] = {k: number(v) for k, v in saved[name].items()}
    fields["prediction_rms"] = {**_prediction_rms({"t": np.zeros(0)}, 1),
                                **{k: number(v) for k, v in saved["prediction_rms"].items()}}
    fields["tracking_cost"] = number(saved.get("tracking_cost"))
    return PassResult(**fields)


def _next_plan_action(results: list[PassResult], replans: int, config: MMSAConfig) -> tuple[bool, bool]:
    """(re-plan, revert) before the next pass. Re-plan when the last pass improved the airspeed
    RMS by less than ``stall_tolerance``; revert to the previous plan when the last pass was
    the first on a new plan and tracked worse than the pass before it (a re-plan the adapted
    model got wrong; the weights learned meanwhile are kept)."""
    if len(results) < 2:
        return False, False
    before, now = results[-2].rms["airspeed_m_s"], results[-1].rms["airspeed_m_s"]
    if results[-1].replanned_before and now > before:
        return False, True
    stalled = before > 0 and (before - now) / before < config.stall_tolerance
    return bool(config.replan and config.adaptive and replans < config.max_replans and stalled), False


def run_mmsa(config: MMSAConfig, out_dir: str | Path, resume: bool = True,
             progress: Callable[[str], None] | None = None) -> list[PassResult]:
    """Run (or resume) the MMSA; returns the metrics of all passes (see module docstring)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    say = progress or (lambda msg: None)
    model = ReducedModel(defect=config.defect, airframe=config.airframe, tail_rotor=config.tail_rotor,
                         blade_torsion=config.blade_torsion)
    margin = {"control_margin_fraction": config.plan_margin} if config.plan_margin else None
    # the run makes its own first plan, on its own reduced model, and hands it to the env
    # (which would otherwise plan the maneuver to the limits on its default model)
    first_plan = planned_reference(config.maneuver, model, limits=margin)
    env = gym.make(ENV_ID, plant=config.plant, maneuver=first_plan, action_mode="profile", profile_nodes=2)
    unwrapped = env.unwrapped
    reference = unwrapped.reference  # the initial plan (resets with another plan replace the env's)

    def plan_for(p: np.ndarray | None):  # noqa: ANN202 - p None: the initial plan
        return reference if p is None else planned_reference(config.maneuver, model, p, limits=margin)

    tracker = TrackerConfig(**{**asdict(config.tracker), "compiled": config.compiled,
                               "weights": config.tracker.weights})
    agent = AdaptiveMPCAgent(model, reference, unwrapped.plant.steering_dt_s, profile_nodes=2,
                             tracker=tracker, adaptation=config.adaptation if config.adaptive else None)
    # the one-window predictor runs on a divisor of the plant's substeps (<= 25: RK4 on the
    # reduced model needs no finer grid), so that its grid is a subset of the plant's
    n_plant = unwrapped.n_substeps
    predictor = WindowSimulator(model, 0.2, max(d for d in range(1, 26) if n_plant % d == 0))
    results: list[PassResult] = []
    summary_path = out / "mmsa.json"
    replans = 0
    current_p: np.ndarray | None = None  # weights the plan in use was made with (None: initial)
    previous_p: np.ndarray | None = None  # and the plan before the last re-plan
    if resume and summary_path.is_file():
        summary = json.loads(summary_path.read_text())
        if summary.get("config_key") == config.key():
            results = [_pass_result_from_json(r) for r in summary["passes"]]
            replans = int(summary.get("replans", 0))
            if results:
                last = len(results)
                with np.load(out / f"params_{last:02d}.npz") as d:
                    agent.adapter.p = np.array(d["p"])
                    agent.adapter.rls_covariance = np.array(d["rls_covariance"])
                if summary.get("previous_reference_p"):
                    with np.load(out / "previous_reference_p.npz") as d:
                        previous_p = np.array(d["p"])
                if summary.get("reference_p"):
                    with np.load(out / "reference_p.npz") as d:
                        current_p = np.array(d["p"])
                    agent.set_reference(plan_for(current_p))
                say(f"resuming after pass {last}")
    replan_next, revert_next = _next_plan_action(results, replans, config)
    for k in range(len(results) + 1, config.passes + 1):
        if replan_next:
            say(f"re-planning with the adapted model before pass {k}")
            previous_p, current_p = current_p, agent.p.copy()
            agent.set_reference(plan_for(current_p))
            replans += 1
        elif revert_next:
            say(f"the new plan tracked worse than the one before it: back to that plan before pass {k}")
            current_p, previous_p = previous_p, None
            agent.set_reference(plan_for(current_p))
        for name, value in (("reference_p", current_p), ("previous_reference_p", previous_p)):
            if value is not None:
                write_npz(out / f"{name}.npz", p=value)
        data, stats = _pass(env, agent, config.seed, predictor, model.p0)
        y_ref = reference_on_horizon(agent.reference, data["t"]) if data["t"].size else np.zeros((0, 7))
        # a pass that flew no window (the plant diverged at once) has no errors: NaN, not 0
        errs = output_errors(data["y"], y_ref) if data["t"].size else {o: np.full(1, np.nan) for o in OUTPUTS}
        pred_t = data["t"]
        ms = np.asarray(stats["solve_ms"])
        result = PassResult(
            index=k, rms={o: float(np.sqrt(np.mean(e**2))) for o, e in errs.items()},
            max_abs={o: float(np.max(np.abs(e))) for o, e in errs.items()},
            solve_ms={"median": float(np.median(ms)), "p95": float(np.percentile(ms, 95)), "max": float(ms.max())},
            fallbacks=int(stats["fallbacks"]), terminated=stats["terminated"], replanned_before=replan_next,
            reverted_before=revert_next,
            prediction_rms=_prediction_rms(data, stats["stride"]),
            prediction_by_window=_prediction_by_window(data, stats["stride"], predictor.n_substeps),
            tracking_cost=float(np.mean(np.square(data["y"] - y_ref) @ tracker.weights.S)) if pred_t.size
            else float("nan"),
        )
        results.append(result)
        write_npz(out / f"pass_{k:02d}.npz", y_reference=y_ref, **data)
        write_json(out / f"pass_{k:02d}.json", result.to_dict())
        write_npz(out / f"params_{k:02d}.npz", p=agent.p, rls_covariance=agent.adapter.rls_covariance)
        write_json(summary_path, {"config_key": config.key(), "config": asdict(config), "replans": replans,
                                  "reference_p": current_p is not None or None,
                                  "previous_reference_p": previous_p is not None or None,
                                  "passes": [r.to_dict() for r in results]})
        say(f"pass {k}: airspeed rms {result.rms['airspeed_m_s']:.3f} m/s, altitude rms "
            f"{result.rms['altitude_m']:.3f} m, pitch-rate rms {result.rms['pitch_rate_rad_s']:.4f} rad/s, "
            f"MPC {result.solve_ms['median']:.1f} ms median" + (f", terminated: {result.terminated}"
                                                                 if result.terminated else ""))
        replan_next, revert_next = _next_plan_action(results, replans, config)
    env.close()
    return results
