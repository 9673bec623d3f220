"""3-D adaptive MPC tracking over passes against reference-only MPC, on a reduced-model truth.

Issue 21's tracking figures before the 3-D env exists: the 3-D maneuver ``--maneuver``
(default the coordinated turn of :mod:`rotorgym.mpc.maneuvers3d`) is planned on the 6-DOF
reduced model (CasADi's virtual machine: the compiled 6-DOF planner costs minutes of gcc) with
the tracking plans' 10 % control margin, then flown ``--passes`` times by the adaptive MPC
(2.0 s tracking window, 0.2 s steering window, real-time iteration; weights carried across
passes) and once by the reference-only MPC (no learning: every pass is the same). The plant is
:func:`rotorgym.mpc.reduced_loop.stand_in_truth`: the 6-DOF reduced model of the same vehicle
5 % heavier, with the airframe in the rotor wake and the delta-3 tail rotor, integrated on a
0.01 s steering grid (:class:`rotorgym.mpc.reduced_loop.ReducedLoop`); each pass starts in the
truth's own trim at the plan's initial condition and flies the plan plus 2 s.

The tracker's blocks are compiled to C by default, disk-cached; a new plan start (the scaling
centre) costs one compile, minutes of gcc for the 6-DOF blocks (``--no-compile``: CasADi's
virtual machine, about 10 times slower solves).

Figures (``--json PATH``), the 2-D benchmark's keys (benchmarks/tracking.py):
  passes            per pass: rms and max_abs (airspeed_m_s, altitude_m, pitch_rad,
                    pitch_rate_rad_s, lateral_m, cross_track_m, heading_rad, roll_rad),
                    tracking_cost (time mean of ||e||^2_S as the MPC weighs it), fallbacks,
                    solve_ms (median, p95, max)
  reference_only    the same for the reference-only MPC
  prediction_error  per pass and defect equation (horizontal, vertical, pitch, lateral, roll,
                    yaw, rotor_speed): RMS over the adaptation nodes of the adapted model's
                    a-priori error and of the reference model's (m/s^2 or rad/s^2)
  solve_ms          median, p95 and max over every solve above; deadline_misses: solves over
                    200 ms (the steering window)
  plan              final time, planning wall time, constraint violation; wall_s; truth
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from dataclasses import replace

import numpy as np

from rotorgym.io import write_json
from rotorgym.mpc.agent import CLOSED_LOOP_ADAPTATION, CLOSED_LOOP_DEFECT, AdaptiveMPCAgent
from rotorgym.mpc.maneuvers3d import LIBRARY_3D, maneuver3d
from rotorgym.mpc.planner import Planner
from rotorgym.mpc.planning import DEFAULT_PLAN_MARGIN
from rotorgym.mpc.reduced_loop import DEADLINE_MS, LoopPass, ReducedLoop, stand_in_truth
from rotorgym.mpc.tracker import TrackerConfig
from rotorgym.reduced.model6 import ReducedModel6
from rotorgym.reduced.trim6 import trim_straight

STEERING_DT_S, WINDOW_S = 0.01, 0.2


def _pass_dict(p: LoopPass) -> dict:
    t = p.solve_ms
    return {"rms": p.rms, "max_abs": p.max_abs, "tracking_cost": p.tracking_cost, "fallbacks": p.fallbacks,
            "solve_ms": {"median": float(np.median(t)), "p95": float(np.percentile(t, 95)), "max": float(t.max())},
            "deadline_misses": p.deadline_misses}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--maneuver", default="coordinated_turn", choices=sorted(LIBRARY_3D))
    parser.add_argument("--passes", type=int, default=4)
    parser.add_argument("--no-compile", action="store_true", help="CasADi's virtual machine for the tracker")
    parser.add_argument("--json", metavar="PATH")
    args = parser.parse_args(argv)
    if args.passes < 1:
        parser.error("--passes must be >= 1")
    t_start = time.perf_counter()
    model = ReducedModel6(defect=CLOSED_LOOP_DEFECT)
    spec = maneuver3d(args.maneuver)
    spec = replace(spec, limits=replace(spec.limits, control_margin_fraction=DEFAULT_PLAN_MARGIN))
    tic = time.perf_counter()
    plan = Planner(model).plan(spec)
    plan_s = time.perf_counter() - tic
    truth = stand_in_truth(defect=CLOSED_LOOP_DEFECT)
    v0, h0 = spec.initial.airspeed_m_s, spec.initial.altitude_m
    start = trim_straight(truth, v0, h0)
    loop = ReducedLoop(truth, window_s=WINDOW_S, substeps=int(round(WINDOW_S / STEERING_DT_S)))
    cfg = TrackerConfig(real_time_iteration=True, compiled=not args.no_compile)
    tic = time.perf_counter()
    adaptive = AdaptiveMPCAgent(model, plan, STEERING_DT_S, WINDOW_S, tracker=cfg, adaptation=CLOSED_LOOP_ADAPTATION,
                                feedback="raw")
    reference_only = AdaptiveMPCAgent(model, plan, STEERING_DT_S, WINDOW_S, tracker=cfg, adaptation=None,
                                      feedback="raw")
    build_s = time.perf_counter() - tic
    span = plan.duration_s + 2.0
    ronly = loop.fly(reference_only, plan, start.y, start.u, span)
    passes = [loop.fly(adaptive, plan, start.y, start.u, span) for _ in range(args.passes)]
    solves = np.concatenate([ronly.solve_ms] + [p.solve_ms for p in passes])
    result = {
        "maneuver": args.maneuver, "dof": 6, "compiled": cfg.compiled,
        "truth": "stand_in_truth(): the vehicle 5 % heavier, airframe 'wake', tail rotor 'delta3'",
        "plan": {"final_time_s": plan.duration_s, "plan_wall_s": plan_s,
                 "max_constraint_violation": plan.stats.get("max_constraint_violation")},
        "tracker_build_s": build_s,
        "passes": [_pass_dict(p) for p in passes],
        "reference_only": _pass_dict(ronly),
        "prediction_error": [{"pass": k + 1, "adapted_rms": p.prediction_rms["adapted"],
                              "reference_only_rms": p.prediction_rms["reference"]} for k, p in enumerate(passes)],
        "solve_ms": {"median": float(np.median(solves)), "p95": float(np.percentile(solves, 95)),
                     "max": float(solves.max()), "n": int(solves.size)},
        "deadline_misses": int(np.sum(solves > DEADLINE_MS)),
        "load_average_1min": os.getloadavg()[0],
        "wall_s": time.perf_counter() - t_start,
    }
    keys = ("airspeed_m_s", "altitude_m", "lateral_m", "cross_track_m", "heading_rad", "roll_rad")
    print(f"{args.maneuver}: plan T = {plan.duration_s:.2f} s ({plan_s:.1f} s to plan); truth 5 % heavier, "
          "wake airframe, delta-3 tail rotor")
    print(f"{'run':>9} " + " ".join(f"{k:>14}" for k in keys) + f" {'cost':>8}")
    for name, p in [("ref-only", ronly)] + [(f"pass {k + 1}", p) for k, p in enumerate(passes)]:
        print(f"{name:>9} " + " ".join(f"{p.rms[k]:14.4f}" for k in keys) + f" {p.tracking_cost:8.4f}")
    names = list(passes[-1].prediction_rms["adapted"])
    print("prediction RMS, last pass (adapted / reference model): " + ", ".join(
        f"{n} {passes[-1].prediction_rms['adapted'][n]:.3f}/{passes[-1].prediction_rms['reference'][n]:.3f}"
        for n in names))
    s = result["solve_ms"]
    print(f"MPC solve: median {s['median']:.1f} ms, p95 {s['p95']:.1f} ms, max {s['max']:.1f} ms over "
          f"{s['n']} solves; deadline misses {result['deadline_misses']} (load {result['load_average_1min']:.1f})")
    if args.json:
        write_json(args.json, result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
