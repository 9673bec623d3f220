"""What a sweep's worker runs: one :class:`~rotorgym.runs.sweep.grid.Job`, with no Ray in sight.

:func:`run_job` flies a job and returns its result (JSON-able); :func:`execute` is what a
worker calls: it runs a job through a runner (default :func:`run_job`) and turns any
exception into a failed result with its message and traceback, so that a failing job is
recorded and the sweep goes on. :func:`prepare` builds what a job's first moments would
build (its plan, its env's plant and first trim, its MPC), which fills the disk cache (plans,
compiled libraries, plant trims) once before the workers start. The comprehensive plant
compiles its windows in the background (:mod:`rotorgym.codegen`): that compile starts in
:func:`prepare` and holds its lock, so the workers do not start it again; until it is
published they fly on CasADi's virtual machine.

The tracking kinds run :func:`rotorgym.runs.mmsa.run_mmsa` in a temporary folder: the
sweep keeps their metrics (every pass's), not their pass data.
"""

from __future__ import annotations

import os
import socket
import tempfile
import time
import traceback
from collections.abc import Callable
from dataclasses import replace
from typing import Any

import gymnasium as gym

from rotorgym.envs import ENV_ID
from rotorgym.interfaces import Agent
from rotorgym.mpc.agent import MPCAgentConfig, build_mpc_agent
from rotorgym.mpc.planning import planned_reference
from rotorgym.reduced import ReducedModel
from rotorgym.reduced.model import preset_options
from rotorgym.runs.agents import make_agent
from rotorgym.runs.evaluation import evaluate
from rotorgym.runs.mmsa import MMSAConfig, run_mmsa
from rotorgym.runs.sweep.grid import EVAL_KINDS, MPC_KINDS, TRACKING_KINDS, Job

# the flat metrics of every job, the columns of the sweep's table after the job's parameters
SUMMARY_COLUMNS = ("airspeed_rms_m_s", "altitude_rms_m", "pitch_rms_rad", "pitch_rate_rms_rad_s",
                   "first_airspeed_rms_m_s", "succeeded", "termination", "mean_return", "solve_ms_median", "replans")
Runner = Callable[[Job], dict[str, Any]]


def mmsa_config(job: Job) -> MMSAConfig:
    """The MMSA settings of a tracking job (``mmsa``: re-planning; ``adaptive``: the first plan
    with learning; ``reference-only``: the first plan without)."""
    if job.kind not in TRACKING_KINDS or job.reference_model is None:
        raise ValueError(f"job: {job.kind!r} is not a tracking kind with a reference model")
    return MMSAConfig(maneuver=job.maneuver, plant=job.plant, passes=job.passes, adaptive=job.kind != "reference-only",
                      replan=job.kind == "mmsa", seed=job.seed, mass_variation=job.mass_variation,
                      cg_variation_m=job.cg_variation_m, **preset_options(job.reference_model))


def _eval_env(job: Job) -> gym.Env:
    extra = MPCAgentConfig().env_kwargs() if job.kind in MPC_KINDS else {}
    return gym.make(ENV_ID, plant=job.plant, maneuver=job.maneuver, mass_variation=job.mass_variation,
                    cg_variation_m=job.cg_variation_m, **extra)


def _eval_agent(job: Job, env: gym.Env) -> Agent:
    """The agent of an ``eval-*`` job; the MPC ones fly the job's reference model."""
    name = job.kind.removeprefix("eval-")
    if job.kind not in MPC_KINDS:
        return make_agent(name, env, seed=job.seed)
    assert job.reference_model is not None  # the grid gives every MPC kind a reference model
    base = MPCAgentConfig()
    unwrapped: Any = env.unwrapped
    # the env's weights: the MPC minimizes the cost the env rewards
    config = replace(base, adaptation=base.adaptation if name == "mpc" else None,
                     tracker=replace(base.tracker, weights=unwrapped.task.weights))
    model = ReducedModel(defect=config.defect, **preset_options(job.reference_model))
    return build_mpc_agent(unwrapped.task.reference, unwrapped.plant.steering_dt_s, config, model=model)


def _tracking(job: Job) -> dict[str, Any]:
    with tempfile.TemporaryDirectory(prefix="rotorgym-sweep-") as tmp:
        passes = run_mmsa(mmsa_config(job), tmp, resume=False)
    first, last = passes[0], passes[-1]
    summary = {"airspeed_rms_m_s": last.rms["airspeed_m_s"], "altitude_rms_m": last.rms["altitude_m"],
               "pitch_rms_rad": last.rms["pitch_rad"], "pitch_rate_rms_rad_s": last.rms["pitch_rate_rad_s"],
               "first_airspeed_rms_m_s": first.rms["airspeed_m_s"],
               "succeeded": all(p.terminated is None for p in passes),
               "termination": next((p.terminated for p in passes if p.terminated), None), "mean_return": None,
               "solve_ms_median": last.solve_ms["median"], "replans": sum(int(p.replanned_before) for p in passes)}
    return {"summary": summary, "passes": [p.to_dict() for p in passes]}


def _evaluation(job: Job) -> dict[str, Any]:
    env = _eval_env(job)
    try:
        result = evaluate(_eval_agent(job, env), env=env, seeds=(job.seed,))
    finally:
        env.close()
    summary = {"airspeed_rms_m_s": result.rms["airspeed_m_s"], "altitude_rms_m": result.rms["altitude_m"],
               "pitch_rms_rad": result.rms["pitch_rad"], "pitch_rate_rms_rad_s": result.rms["pitch_rate_rad_s"],
               "first_airspeed_rms_m_s": result.rms["airspeed_m_s"], "succeeded": result.success_rate == 1.0,
               "termination": result.terminations[0] if result.terminations else None,
               "mean_return": result.mean_return, "solve_ms_median": None, "replans": None}
    return {"summary": summary, "evaluation": result.to_dict()}


def run_job(job: Job) -> dict[str, Any]:
    """Fly ``job``; returns ``{"summary": {SUMMARY_COLUMNS...}, ...}`` with the kind's details
    (``passes``: every pass's metrics; ``evaluation``: the evaluation's)."""
    if job.kind in TRACKING_KINDS:
        return _tracking(job)
    if job.kind in EVAL_KINDS:
        return _evaluation(job)
    raise ValueError(f"job: unknown kind {job.kind!r}")


def execute(params: dict[str, Any], runner: Runner = run_job) -> dict[str, Any]:
    """Run the job of ``params`` (:meth:`Job.params`) with ``runner``: a result record with
    ``status`` "done" (and ``result``) or "failed" (``error``: the exception in one line,
    ``traceback``), its wall and CPU time and where it ran. Never raises, but for
    ``KeyboardInterrupt`` and ``SystemExit``."""
    wall, cpu = time.perf_counter(), time.process_time()
    record: dict[str, Any] = {"job": params, "host": socket.gethostname(), "pid": os.getpid()}
    try:
        record.update(status="done", result=runner(Job.from_params(params)))
    except Exception as exc:  # noqa: BLE001 - a failed job is a result to record, not the end of the sweep
        record.update(status="failed", error=f"{type(exc).__name__}: {exc}", traceback=traceback.format_exc())
    record.update(wall_s=time.perf_counter() - wall, cpu_s=time.process_time() - cpu)
    return record


def prepare(job: Job) -> None:
    """Build the plan, the env (its plant) and the MPC of ``job`` without flying: what the job
    would compile or plan first is then in the disk cache."""
    if job.kind in TRACKING_KINDS:
        config = mmsa_config(job)
        model = ReducedModel(defect=config.defect, airframe=config.airframe, tail_rotor=config.tail_rotor,
                             blade_torsion=config.blade_torsion)
        # run_mmsa's first plan: the same model and margin, so the same cache entry
        margin = {"control_margin_fraction": config.plan_margin} if config.plan_margin else None
        plan = planned_reference(config.maneuver, model, limits=margin)
        env = gym.make(ENV_ID, plant=config.plant, maneuver=plan, **config.agent_config().env_kwargs())
        try:
            env.reset(seed=job.seed)  # the plant builds its window: a background compile starts now
            build_mpc_agent(plan, env.unwrapped.plant.steering_dt_s,  # type: ignore[attr-defined]
                            config.agent_config(), model=model)
        finally:
            env.close()
        return
    env = _eval_env(job)
    try:
        env.reset(seed=job.seed)
        _eval_agent(job, env)
    finally:
        env.close()


def preparation_jobs(jobs: list[Job]) -> list[Job]:
    """One job per distinct plan, plant and MPC among ``jobs`` (seeds and variations share them)."""
    seen: dict[tuple[Any, ...], Job] = {}
    for job in jobs:
        family = "tracking" if job.kind in TRACKING_KINDS else ("mpc" if job.kind in MPC_KINDS else "open")
        seen.setdefault((family, job.plant, job.maneuver, job.reference_model), job)
    return list(seen.values())
