"""On-line adaptation against a synthetic plant with a known defect (issue: reduced model).

The plant is the reference model with fuselage drag area +30 %, lift slope -8 % and an added
5 kN m nose-up pitching moment, with a 4/rev vibratory signal on its measured outputs. It is
flown for 20 s from the nominal 60 kt trim by an LQR designed on the nominal model, with
multi-sine excitation on collective, longitudinal cyclic and power, in 0.2 s steering windows
(100 plant substeps each). Before each window, the reduced model predicts that window from
the true plant state with the applied control profile, once with the current (adapted)
parameters and once with the reference model alone; after the window, the adapter runs on
the measured (vibrating) outputs.

The reference model is ``--reference-model`` (default ``paper``, the package's default; also
``--airframe``, ``--tail-rotor``, ``--blade-torsion``), with the airframe of the paper's kind
because this benchmark measures learning of a defect of known, smooth shape. With the plant's
airframe in its rotor-wake geometry (``--airframe wake``) the stabilator sits on the wake
boundary in the 60 kt trim (immersion 0.24): the lift-slope change moves the boundary, and the
synthetic defect gains a step in the inflow that the small networks learn only partly
(pitch-rate reduction 0.46 at 60 kt against 0.93 at 40 kt, fully immersed, and 100 kt, out of
the wake; ``--airspeed-kt``). The comprehensive plant, which has that
wake, is measured by ``benchmarks/tracking.py``.

Figures (``--json PATH``):
  error_reduction      dict per output (pitch_rate, vertical_velocity): 1 - RMS(adapted) /
                       RMS(reference-only) of the one-window prediction error over windows
                       starting at or after 5 s
  time_to_80pct_s      first time after which the 1 s moving RMS ratio stays <= 0.2 for both
  adapt_ms_per_window  median wall time of one window's adaptation (filter + 2 node updates)
Target: error_reduction >= 0.8 for both within 5 s; adapt_ms_per_window <= 2 ms.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np
from scipy import linalg

from rotorgym.cli import add_reference_model_arguments, reference_model_options
from rotorgym.io import write_json
from rotorgym.reduced import ReducedModel
from rotorgym.reduced.adaptation import AdaptationConfig, OnlineAdapter
from rotorgym.reduced.simulate import WindowSimulator
from rotorgym.reduced.synthetic import SyntheticPlant
from rotorgym.reduced.trim import KT_TO_M_S, trim_level_flight

WINDOW_S, PLANT_SUBSTEPS, PRED_SUBSTEPS = 0.2, 100, 20
OUTPUTS = {"pitch_rate": 5, "vertical_velocity": 3}


def lqr_gain(model: ReducedModel, y_trim: np.ndarray, u_trim: np.ndarray) -> np.ndarray:
    """LQR on (z, vx, vz, theta, q, Omega) with (theta0, theta0_tr, theta1s, power)."""
    a, b = model.jacobians(y_trim, u_trim)
    si, ci = [1, 2, 3, 4, 5, 6], [0, 1, 3, 4]
    a, b = a[np.ix_(si, si)], b[np.ix_(si, ci)]
    q = np.diag([1 / 5**2, 1 / 2**2, 1 / 1**2, 1 / 0.05**2, 1 / 0.1**2, 1 / 0.5**2])
    r = np.diag([1 / 0.02**2, 1 / 0.05**2, 1 / 0.02**2, 1 / 2e5**2])
    pmat = linalg.solve_continuous_are(a, b, q, r)
    k = np.zeros((5, 7))
    k[np.ix_(ci, si)] = np.linalg.solve(r, b.T @ pmat)
    return k


def excitation(t: np.ndarray) -> np.ndarray:
    """Multi-sine excitation (n, 5) on collective, long. cyclic and power."""
    out = np.zeros((t.size, 5))
    out[:, 0] = np.radians(1.0) * (np.sin(2 * np.pi * 0.35 * t) + 0.6 * np.sin(2 * np.pi * 1.1 * t + 1.0))
    out[:, 3] = np.radians(0.8) * (np.sin(2 * np.pi * 0.5 * t + 0.3) + 0.5 * np.sin(2 * np.pi * 1.4 * t))
    out[:, 4] = 6e4 * np.sin(2 * np.pi * 0.25 * t + 2.0)
    return out


def run(duration_s: float = 20.0, rule: str = "rls", learning_rate: float | None = None,
        seed: int = 0, airspeed_kt: float = 60.0, **reference_options: str) -> dict:
    """One flight; ``reference_options`` (``airframe``, ``tail_rotor``, ``blade_torsion``) go to
    the reference model, which the synthetic plant changes (default: the paper's)."""
    model = ReducedModel(**reference_options)
    tr = trim_level_flight(model, airspeed_kt * KT_TO_M_S, 100.0)
    k_gain = lqr_gain(model, tr.y, tr.u)
    plant = SyntheticPlant(model, window_s=WINDOW_S, n_substeps=PLANT_SUBSTEPS)
    predictor = WindowSimulator(model, WINDOW_S, PRED_SUBSTEPS)
    cfg = AdaptationConfig(rule=rule, learning_rate=learning_rate)
    adapter = OnlineAdapter(model, WINDOW_S / PLANT_SUBSTEPS, WINDOW_S, cfg)
    rng = np.random.default_rng(seed)
    y = tr.y.copy()
    u_prev = tr.u.copy()
    adapter.reset(y, u_prev)
    n_windows = int(round(duration_s / WINDOW_S))
    stride = PLANT_SUBSTEPS // PRED_SUBSTEPS
    err = {name: {"adapted": [], "reference": []} for name in OUTPUTS}
    starts, adapt_ms = [], []
    for w in range(n_windows):
        t0 = w * WINDOW_S
        ref = tr.y.copy()
        ref[0] = y[0]
        u_cmd = tr.u - k_gain @ (y - ref)
        t_grid = t0 + np.linspace(0.0, WINDOW_S, PLANT_SUBSTEPS + 1)
        blend = np.linspace(0.0, 1.0, PLANT_SUBSTEPS + 1)[:, None]
        profile = u_prev + blend * (u_cmd - u_prev) + excitation(t_grid)
        pred_a = predictor(y, profile[::stride], adapter.p)
        pred_r = predictor(y, profile[::stride], model.p0)
        t_s, y_true, y_meas = plant.fly_window(t0, y, profile)
        y_meas = y_meas + rng.normal(0.0, 1e-4, y_meas.shape)  # sensor noise
        for name, idx in OUTPUTS.items():
            truth = y_true[::stride, idx]
            err[name]["adapted"].append(float(np.sqrt(np.mean((pred_a[:, idx] - truth) ** 2))))
            err[name]["reference"].append(float(np.sqrt(np.mean((pred_r[:, idx] - truth) ** 2))))
        tic = time.perf_counter()
        adapter.update(t_s, y_meas, profile)
        adapt_ms.append(1e3 * (time.perf_counter() - tic))
        starts.append(t0)
        y, u_prev = y_true[-1], profile[-1] - excitation(t_grid[-1:])[0]
    starts_a = np.asarray(starts)
    late = starts_a >= 5.0 - 1e-9
    reduction = {}
    ratios = []
    win = int(round(1.0 / WINDOW_S))
    for name in OUTPUTS:
        a, r = np.asarray(err[name]["adapted"]), np.asarray(err[name]["reference"])
        reduction[name] = float(1.0 - np.sqrt(np.mean(a[late] ** 2)) / np.sqrt(np.mean(r[late] ** 2)))
        kernel = np.ones(win)
        ratios.append(np.sqrt(np.convolve(a**2, kernel, "valid") / np.convolve(r**2, kernel, "valid")))
    worst = np.maximum(*ratios)  # moving window i covers windows i .. i+win-1
    above = np.nonzero(worst > 0.2)[0]
    if above.size == 0:
        t80 = float(starts_a[win - 1] + WINDOW_S)
    elif above[-1] + 1 < worst.size:
        t80 = float(starts_a[above[-1] + 1 + win - 1] + WINDOW_S)
    else:
        t80 = float("nan")
    return {
        "error_reduction": reduction,
        "time_to_80pct_s": t80,
        "adapt_ms_per_window": float(np.median(adapt_ms)),
        "rule": rule,
        "learning_rate": cfg.learning_rate,
        "duration_s": duration_s,
        "reference_model": model.reference_options,
        "airspeed_kt": airspeed_kt,
        "prediction_error_rms": {n: {"times_s": starts, **err[n]} for n in OUTPUTS},
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--json", metavar="PATH", help="write the figures to PATH")
    parser.add_argument("--duration", type=float, default=20.0, help="simulated flight (s)")
    parser.add_argument("--rule", choices=["rls", "normalized", "steepest", "all"], default="all")
    add_reference_model_arguments(parser)
    parser.add_argument("--airspeed-kt", type=float, default=60.0, help="trim airspeed flown (kt)")
    args = parser.parse_args(argv)
    rules = ["rls", "normalized", "steepest"] if args.rule == "all" else [args.rule]
    options = reference_model_options(args)
    results = {r: run(args.duration, r, airspeed_kt=args.airspeed_kt, **options) for r in rules}
    print("reference model: " + ", ".join(f"{k} {v}" for k, v in options.items()) + f"; {args.airspeed_kt:g} kt")
    print(f"{'rule':<11} {'eta':>6} {'q reduction':>12} {'vz reduction':>13} {'t80 (s)':>8} {'adapt ms':>9}")
    for r, res in results.items():
        red = res["error_reduction"]
        print(f"{r:<11} {res['learning_rate']:6.3g} {red['pitch_rate']:12.3f} {red['vertical_velocity']:13.3f} "
              f"{res['time_to_80pct_s']:8.2f} {res['adapt_ms_per_window']:9.3f}")
    main_result = dict(results[rules[0]])
    main_result["by_rule"] = {r: {k: v for k, v in res.items() if k != "prediction_error_rms"}
                              for r, res in results.items()}
    if args.json:
        write_json(args.json, main_result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
