"""Environment speed: steps per second of RotorManeuver-v0 (one step = one 0.2 s window).

Figures (``--json PATH``):
  steps_per_s            one env, comprehensive plant (null while that plant is not installed)
  steps_per_s_reduced    one env, reduced plant, the fast path: ``fast_step=True`` (the whole step,
                         window, reward, limits, filter and observation, as one compiled call;
                         :mod:`rotorgym.envs.step_kernel`); median of ``--repeats`` interleaved runs
  steps_per_s_reduced_default    one env, reduced plant with the default options (its window on
                         CasADi's virtual machine, the step in NumPy: the bit-for-bit reference)
  steps_per_s_reduced_compiled   the default step with the window compiled (``plant_options={"compile": True}``)
  vector_steps_per_s_reduced_64, vector_steps_per_s_synthetic_64
                         the native batched env (:class:`rotorgym.envs.vector.RotorManeuverVectorEnv`,
                         64 envs in one compiled call a step, one thread: ``threads=2`` halves
                         the kernel's time on idle cores and multiplies it on busy ones), total
                         env steps per second; median of ``--repeats`` runs interleaved with the
                         single env's
  cpu_ms_per_step_reduced, cpu_ms_per_step_vector_reduced_64
                         process CPU time per env step of those (``time.process_time``: a loaded
                         machine inflates it less than wall time; the batch's OpenMP threads add up)
  load_1min_start, load_1min_end   the 1-minute load average around the measurement
  vector_steps_per_s     two workers (AsyncVectorEnv), reduced plant, total env steps per second
  vector_steps_per_s_comprehensive   the same with the comprehensive plant (compiled code
                         loaded from the cache in each worker)
  real_time_factor       simulated seconds per wall second, one env, comprehensive plant
                         (reduced plant when the comprehensive one is unavailable; see ``plant``)
  env_overhead_ms, env_overhead_ms_reduced
                         median per step of the step's wall time minus the plant's window
                         (the env's own timing, ``env.unwrapped.timing["plant_ms"]``): what the
                         env adds to the plant (task, turbulence, filter, info)
  plant_ms, plant_ms_reduced, plant_ms_reduced_compiled   median wall time of the plant's window
Each env flies its plant's own trim with small random inputs (+-0.05 of the action range),
after three untimed steps. A departing flight can be slower (fresh Jacobians when the state
leaves the trim's azimuth bank): with the same inputs about the reference model's trim (the
action centre; 0.3 deg less collective and 1.1 deg more forward cyclic than the plant's own
trim at 60 kt), the plant pitches down and reaches the ground in 4.6 s, at about 200 steps/s
on this machine (quiet; it was 95 steps/s while the reference model lacked the blade torsion
and the plant left trim 2 deg of collective short).
Target: comprehensive plant >= 100 steps/s (20x real time) on this machine.

``--dof 6`` measures the six-degree-of-freedom env (issue 21) on its default maneuver, the
coordinated turn (planned on the VM once, then from the plan cache): ``steps_per_s`` and
``plant_ms``/``env_overhead_ms`` are the comprehensive plant in ``configuration="full"``,
``steps_per_s_reduced`` and its companions the reduced 6-DOF plant (VM); the compiled reduced
6-DOF window is measured only with ``--compile`` (its first gcc compile takes minutes), else
null, and so are the vector figures (not measured in 6-DOF). ``dof`` says which was run.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import gymnasium as gym
import numpy as np

import rotorgym  # noqa: F401 - registers the environments
from rotorgym.envs import ENV_ID, WINDOW_S
from rotorgym.envs.vector import RotorManeuverVectorEnv
from rotorgym.io import write_json

VECTOR_ENVS = 64


def _trim_action(env: gym.Env, info: dict) -> np.ndarray:
    """The action that holds the plant's own trim controls (``info["u"]`` after reset): the
    action box is centred on the reference's trim, which a comprehensive plant does not
    fly steadily (the model defect)."""
    return env.unwrapped.task.encode_action(info["u"])


def steps_per_second(env: gym.Env, n_steps: int, seed: int = 0, warmup: int = 3) -> tuple[float, float, float]:
    """Steps per second flying the plant's trim with small random inputs (+-0.05 of the
    action range), after ``warmup`` untimed steps (one-time loading of compiled code); with
    the medians (ms) of the plant's window and of what the env adds to it per step."""
    rng = np.random.default_rng(seed)
    _, info = env.reset(seed=seed)
    a0 = _trim_action(env, info)
    for _ in range(warmup):
        env.step(a0)
    step_ms, plant_ms = [], []
    tic = time.perf_counter()
    done = 0
    while done < n_steps:
        a = np.clip(a0 + rng.uniform(-0.05, 0.05, env.action_space.shape), -1.0, 1.0).astype(np.float32)
        t0 = time.perf_counter()
        _, _, term, trunc, _ = env.step(a)
        step_ms.append(1e3 * (time.perf_counter() - t0))
        plant_ms.append(env.unwrapped.timing["plant_ms"])
        done += 1
        if term or trunc:
            _, info = env.reset()
            a0 = _trim_action(env, info)
    rate = done / (time.perf_counter() - tic)
    return rate, float(np.median(plant_ms)), float(np.median(np.subtract(step_ms, plant_ms)))


def fast_steps_per_second(env: gym.Env, n_steps: int, seed: int = 0) -> tuple[float, float]:
    """:func:`steps_per_second` of a ``fast_step`` env, with the CPU time per step (ms)."""
    cpu = time.process_time()
    rate, _, _ = steps_per_second(env, n_steps, seed)
    return rate, 1e3 * (time.process_time() - cpu) / (n_steps + 3)


def native_vector_steps_per_second(venv: RotorManeuverVectorEnv, n_steps: int, seed: int = 0) -> tuple[float, float]:
    """Total env steps per second of the native batched env flying each env's trim with small
    random inputs (as :func:`steps_per_second`; envs that end reset automatically), after three
    untimed steps; with the CPU time per env step (ms)."""
    rng = np.random.default_rng(seed)
    venv.reset(seed=seed)
    a0 = np.tile(venv.task.encode_action(venv.task.reference.u[0]), (venv.num_envs, 1))
    for _ in range(3):
        venv.step(a0)
    cpu, tic = time.process_time(), time.perf_counter()
    for _ in range(n_steps):
        venv.step(np.clip(a0 + rng.uniform(-0.05, 0.05, a0.shape), -1.0, 1.0).astype(np.float32))
    wall, cpu = time.perf_counter() - tic, time.process_time() - cpu
    return venv.num_envs * n_steps / wall, 1e3 * cpu / (venv.num_envs * n_steps)


def vector_steps_per_second(n_workers: int, n_steps: int, plant: str = "reduced") -> float:
    envs = gym.vector.AsyncVectorEnv([lambda: gym.make(ENV_ID, plant=plant) for _ in range(n_workers)])
    envs.reset(seed=list(range(n_workers)))
    action = np.zeros((n_workers,) + envs.single_action_space.shape, dtype=np.float32)
    envs.step(action)  # workers warm
    tic = time.perf_counter()
    for _ in range(n_steps):
        envs.step(action)
    rate = n_workers * n_steps / (time.perf_counter() - tic)
    envs.close()
    return rate


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--json", metavar="PATH")
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--dof", type=int, choices=(3, 6), default=3, help="3: longitudinal (default), 6: 3-D")
    parser.add_argument("--compile", action="store_true", help="--dof 6: also the compiled reduced window")
    parser.add_argument("--repeats", type=int, default=3, help="interleaved runs of the fast figures (median)")
    args = parser.parse_args(argv)
    result = six_dof(args.steps, args.compile) if args.dof == 6 else longitudinal(args.steps, args.repeats)
    print(f"{'figure':<34} {'value':>10}")
    for k, v in result.items():
        if isinstance(v, (dict, list)):
            continue  # the runs behind the medians: in the JSON
        print(f"{k:<34} {v if isinstance(v, str) or v is None else f'{v:10.2f}'!s:>10}")
    if args.json:
        write_json(args.json, result)
    return 0


def six_dof(n_steps: int, compiled: bool) -> dict:
    """The ``--dof 6`` figures (module docstring)."""
    reduced, plant_ms_r, overhead_ms_r = steps_per_second(gym.make(ENV_ID, dof=6, plant="reduced"), n_steps)
    reduced_c: float | None = None
    plant_ms_rc: float | None = None
    if compiled:
        reduced_c, plant_ms_rc, _ = steps_per_second(
            gym.make(ENV_ID, dof=6, plant="reduced", plant_options={"compile": True}), n_steps)
    comprehensive, plant_ms, overhead_ms = steps_per_second(gym.make(ENV_ID, dof=6, plant="comprehensive"), n_steps)
    return {"dof": 6, "maneuver": "coordinated_turn", "steps_per_s": comprehensive, "steps_per_s_reduced": reduced,
            "vector_steps_per_s": None, "vector_steps_per_s_comprehensive": None,
            "real_time_factor": comprehensive * WINDOW_S, "plant": "comprehensive (configuration='full')",
            "plant_ms": plant_ms, "env_overhead_ms": overhead_ms, "plant_ms_reduced": plant_ms_r,
            "env_overhead_ms_reduced": overhead_ms_r, "steps_per_s_reduced_compiled": reduced_c,
            "plant_ms_reduced_compiled": plant_ms_rc}


def fast_figures(n_steps: int, repeats: int) -> dict:
    """The fast path's figures (module docstring): medians of ``repeats`` interleaved runs."""
    single = gym.make(ENV_ID, plant="reduced", fast_step=True)
    batches = {plant: RotorManeuverVectorEnv(VECTOR_ENVS, plant=plant) for plant in ("reduced", "synthetic")}
    runs: dict[str, list[float]] = {}
    for _ in range(max(repeats, 1)):
        for key, value in zip(("steps_per_s_reduced", "cpu_ms_per_step_reduced"),
                              fast_steps_per_second(single, 10 * n_steps)):
            runs.setdefault(key, []).append(value)
        for plant, venv in batches.items():
            rate, cpu_ms = native_vector_steps_per_second(venv, max(n_steps // 3, 10))
            runs.setdefault(f"vector_steps_per_s_{plant}_{VECTOR_ENVS}", []).append(rate)
            runs.setdefault(f"cpu_ms_per_step_vector_{plant}_{VECTOR_ENVS}", []).append(cpu_ms)
    result: dict = {key: float(np.median(values)) for key, values in runs.items()}
    result["fast_runs"] = runs
    return result


def longitudinal(n_steps: int, repeats: int = 3) -> dict:
    """The default (``--dof 3``) figures (module docstring)."""
    load_start = os.getloadavg()[0]
    fast = fast_figures(n_steps, repeats)
    reduced, plant_ms_r, overhead_ms_r = steps_per_second(gym.make(ENV_ID, plant="reduced"), n_steps)
    reduced_c, plant_ms_rc, _ = steps_per_second(gym.make(ENV_ID, plant="reduced", plant_options={"compile": True}),
                                                 n_steps)
    comprehensive: float | None
    plant_ms: float | None
    overhead_ms: float | None
    try:
        comprehensive, plant_ms, overhead_ms = steps_per_second(gym.make(ENV_ID, plant="comprehensive"), n_steps)
        plant = "comprehensive"
    except (ImportError, AttributeError) as exc:
        print(f"comprehensive plant unavailable: {exc}")
        comprehensive, plant_ms, overhead_ms, plant = None, None, None, "reduced"
    vector = vector_steps_per_second(2, max(n_steps // 2, 10))
    vector_c = vector_steps_per_second(2, max(n_steps // 2, 10), "comprehensive") if comprehensive else None
    rtf = (comprehensive if comprehensive is not None else reduced) * WINDOW_S
    result = {"steps_per_s": comprehensive, "steps_per_s_reduced": fast.pop("steps_per_s_reduced"),
              "steps_per_s_reduced_default": reduced, "vector_steps_per_s": vector,
              "vector_steps_per_s_comprehensive": vector_c, "real_time_factor": rtf, "plant": plant,
              "plant_ms": plant_ms, "env_overhead_ms": overhead_ms, "plant_ms_reduced": plant_ms_r,
              "env_overhead_ms_reduced": overhead_ms_r, "steps_per_s_reduced_compiled": reduced_c,
              "plant_ms_reduced_compiled": plant_ms_rc, **fast, "load_1min_start": load_start,
              "load_1min_end": os.getloadavg()[0]}
    return result


if __name__ == "__main__":
    sys.exit(main())
