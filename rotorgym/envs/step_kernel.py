"""The env step of the reduced and synthetic plants as one compiled call, for one env or N.

What :meth:`rotorgym.envs.rotor_maneuver.RotorManeuverEnv.step` does in NumPy after the
plant's window (the control profile, the reward, the limits, the observation filter and the
observation) costs about four times the compiled window when done call by call. The
:func:`step_kernel` writes the whole step, the window included, as one CasADi expression of
one env: action -> clipped controls -> first-order-hold profile -> RK4 window -> the
paper's tracking cost -> the limits' screen -> the Butterworth low-pass -> the observation.
Its common subexpressions are merged, and it is compiled once (cached on disk) and mapped
over N envs (:class:`CompiledStep`; OpenMP threads for N > 1), so a step of N envs is one
C call on bound buffers.

The kernel performs the NumPy step's arithmetic on the same operands; what differs is the
summation order of the two cost integrals and of the weighted squares (NumPy's pairwise sums
and BLAS dot products against the kernel's left-to-right sums): rewards agree to about 1e-15
relative, the states, the filter and the observations to rounding (float32 observations are
almost always the same bits). ``tests/unit/envs/test_step_kernel.py`` holds them to
``rtol=1e-12``. The names of the limits crossed are found in NumPy, on the rare window the
kernel's screen flags (:meth:`rotorgym.envs.task.TerminationLimits.first_crossed`).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from rotorgym import codegen
from rotorgym.envs.lanes import LanesFunction, compile_lanes
from rotorgym.envs.plants import FAST_FLAGS, ReducedPlant, flat_window_function, window_function
from rotorgym.envs.task import ACTION_HALF_RANGE, OBS_LIMIT, OBS_STATE_SCALES, TrackingTask, _profile_interpolation
from rotorgym.reduced.conventions import IOMEGA, ITHETA, IZ, N_U, N_Y

OPENMP_FLAGS = FAST_FLAGS + ("-fopenmp",)
# the lanes' library (rotorgym.envs.lanes): its inline helpers take and return vectors wider
# than SSE2's registers, which gcc notes as an ABI change of no concern for static functions
LANES_FLAGS = OPENMP_FLAGS + ("-Wno-psabi",)
N_COSTS, N_SCREEN = 2, 2  # (tracking, rate) and (window-mean load factor, limit crossed 0/1)
N_TASK = N_U + N_Y + 1  # the reference's constants: action centre (5), starting state (7), duration (s)


@dataclass(frozen=True)
class KernelLayout:
    """Sizes of one env's kernel arguments: n1 grid points, K action nodes, P1 observation
    reference rows, the filter state's size (7 channels x sections x 2; 0 without a filter),
    n_p defect parameters as an input (0: folded in) and the observation's length."""

    n1: int
    action_size: int
    p1: int
    zi_size: int
    n_p: int
    n_obs: int


def _clip(x: ca.SX, lo: Any, hi: Any) -> ca.SX:
    return ca.fmin(ca.fmax(x, lo), hi)  # the NumPy step's np.minimum(np.maximum(...)) order


def _profile(task: TrackingTask, u_prev: ca.SX, nodes: list[ca.SX], n_substeps: int) -> list[ca.SX]:
    """The first-order hold of :func:`rotorgym.envs.task.control_profile`, with the same
    interpolation constants (the task's cached grid) and the same operations."""
    grid = _profile_interpolation(len(nodes), n_substeps)
    fp = [u_prev, *nodes]
    out = []
    for j in range(n_substeps + 1):
        if grid._before[j]:
            out.append(fp[0])
        elif grid._after[j]:
            out.append(fp[-1])
        else:
            i = int(grid._i[j])
            slope = (fp[i + 1] - fp[i]) / float(grid._span[j, 0])
            out.append(slope * float(grid._offset[j, 0]) + fp[i])
    return out


def _butterworth(sos: NDArray[np.float64], samples: list[ca.SX], zi: ca.SX) -> tuple[ca.SX, ca.SX]:
    """scipy's ``_sosfilt`` recursion (direct form II transposed, section after section) on
    the window's samples (7,) each; ``zi`` is (7 x sections x 2) in scipy's C order. Returns
    the last filtered sample and the new state."""
    n_sec = sos.shape[0]
    z = [[[zi[(c * n_sec + s) * 2 + k] for k in range(2)] for s in range(n_sec)] for c in range(N_Y)]
    last = []
    for c in range(N_Y):
        x_cur = None
        for sample in samples:
            x_cur = sample[c]
            for s in range(n_sec):
                b0, b1, b2, _, a1, a2 = (float(v) for v in sos[s])
                x_new = b0 * x_cur + z[c][s][0]
                z[c][s][0] = b1 * x_cur - a1 * x_new + z[c][s][1]
                z[c][s][1] = b2 * x_cur - a2 * x_new
                x_cur = x_new
        last.append(x_cur)
    zi_out = ca.vertcat(*[z[c][s][k] for c in range(N_Y) for s in range(n_sec) for k in range(2)])
    return ca.vertcat(*last), zi_out


_KERNELS: dict[str, tuple[ca.Function, KernelLayout]] = {}  # built kernels by content (a few seconds each)
_MAX_KERNELS = 16


def _kernel_key(task: TrackingTask, plant: ReducedPlant, sos: NDArray[np.float64] | None, per_env_p: bool) -> str:
    """What a kernel depends on: the plant's window (its serialized expression: model, grid,
    folded p), the task's encodings, weights and limits (not its reference: an input), the filter."""
    window = window_function(plant.model, plant.steering_dt_s, plant.substeps, None if per_env_p else plant.p)
    parts = [window.serialize(), repr((task.action_nodes, task.preview_nodes, task.weights, task.limits,
                                       task.omega_nominal_rad_s, task.window_s)),
             np.asarray(task.control_min).tobytes().hex(), np.asarray(task.control_max).tobytes().hex(),
             plant._grid.tobytes().hex(), "none" if sos is None else sos.tobytes().hex()]
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()


def step_kernel(task: TrackingTask, plant: ReducedPlant, sos: NDArray[np.float64] | None,
                per_env_p: bool = False) -> tuple[ca.Function, KernelLayout]:
    """:func:`build_step_kernel`, built once per process for the same content (envs of one
    configuration share it: building costs a few seconds of CasADi)."""
    key = _kernel_key(task, plant, sos, per_env_p)
    if key not in _KERNELS:
        if len(_KERNELS) >= _MAX_KERNELS:
            _KERNELS.pop(next(iter(_KERNELS)))
        _KERNELS[key] = build_step_kernel(task, plant, sos, per_env_p)
    return _KERNELS[key]


def build_step_kernel(task: TrackingTask, plant: ReducedPlant, sos: NDArray[np.float64] | None,
                      per_env_p: bool = False) -> tuple[ca.Function, KernelLayout]:
    """One env's step as a CasADi function (module docstring).

    Parameters
    ----------
    task : the 2-D tracking task (its encodings, weights, limits and reference length).
    plant : the reduced or synthetic plant (its model, grid, variation offsets and ``p``).
    sos : (sections, 6) the observation filter's second-order sections, or None (raw outputs).
    per_env_p : take the defect parameters as an input (the general window, about 3.7 times
        the work) instead of folding the plant's ``p`` in.

    Returns
    -------
    (function, layout). Inputs: y0 (7,), u_prev (5,), action (5 K,) float64, wind (2, n1) m/s,
    var (2,) (mass kg, CG shift m), t0 (1,) s, y_ref (7, n1), y_obs_ref (7, P1) (now, then
    the preview), zi (layout.zi_size,), task (13,) (:func:`task_constants`), and p (n_p,) if
    ``per_env_p``. Outputs: y (7, n1),
    extra (3, n1) (load factor, power W, airspeed m/s), u (5, n1), obs (n_obs,) (clipped,
    float64), costs (2,) (tracking, rate), screen (2,) (window-mean load factor, 1 if a limit
    is crossed), zi (layout.zi_size,), y_obs (7,) (the filtered outputs at the window's end).
    """
    if task.dof != 3:
        raise ValueError("the compiled step is for dof=3 (the longitudinal task)")
    n = plant.substeps
    n1, k = n + 1, task.action_nodes
    p1 = task.preview_nodes + 1
    n_sec = 0 if sos is None else int(sos.shape[0])
    layout = KernelLayout(n1, k * N_U, p1, N_Y * n_sec * 2, plant.model.n_p if per_env_p else 0,
                          int(task.observation_space().shape[0]))
    y0, u_prev = ca.SX.sym("y0", N_Y), ca.SX.sym("u_prev", N_U)
    action, wind = ca.SX.sym("action", layout.action_size), ca.SX.sym("wind", 2, n1)
    var, t0 = ca.SX.sym("var", 2), ca.SX.sym("t0")
    y_ref, y_obs_ref = ca.SX.sym("y_ref", N_Y, n1), ca.SX.sym("y_obs_ref", N_Y, p1)
    zi, p = ca.SX.sym("zi", layout.zi_size), ca.SX.sym("p", layout.n_p)
    # the reference's constants are inputs, so a new reference (a re-plan) needs no new kernel
    consts = ca.SX.sym("task", N_TASK)
    centre, y_start, duration = consts[:N_U], consts[N_U:N_U + N_Y], consts[N_U + N_Y]
    # action -> controls (TrackingTask.controls) -> profile (control_profile)
    a = _clip(action, -1.0, 1.0)
    half = ca.DM(ACTION_HALF_RANGE)
    nodes = [_clip(centre + a[N_U * j:N_U * (j + 1)] * half, ca.DM(task.control_min), ca.DM(task.control_max))
             for j in range(k)]
    u_cols = _profile(task, u_prev, nodes, n)
    u_grid = ca.horzcat(*u_cols)
    # the flat SX window: called on SX it is inlined, so the whole step is one merged graph
    window = flat_window_function(plant.model, plant.steering_dt_s, n, None if per_env_p else plant.p)
    ys, extra = window(y0, u_grid, wind, *([p] if per_env_p else []), var)
    # the window's cost (rotorgym.mpc.tracking_cost.window_cost)
    t = [t0 + float(g) for g in plant._grid]
    dt = [t[j + 1] - t[j] for j in range(n)]
    s_w, r_w = task.weights.S_of(N_Y), task.weights.R
    err = ys - y_ref
    m = [sum(float(s_w[i]) * err[i, j] ** 2 for i in range(N_Y)) for j in range(n1)]
    track = sum(0.5 * (m[j + 1] + m[j]) * dt[j] for j in range(n))
    rate = sum(sum(float(r_w[i]) * ((u_cols[j + 1][i] - u_cols[j][i]) / dt[j]) ** 2 for i in range(N_U)) * dt[j]
               for j in range(n))
    # the limits' screen (TerminationLimits.first_crossed)
    lim = task.limits
    lf_mean = sum(extra[0, j] for j in range(1, n1)) / n if n1 > 1 else extra[0, 0]
    frac = ys[IOMEGA, :] / task.omega_nominal_rad_s
    rows = [ys[IZ, :] < lim.ground_clearance_m, frac < lim.rotor_speed_fraction[0], frac > lim.rotor_speed_fraction[1],
            ca.fabs(ys[ITHETA, :]) > lim.max_abs_pitch_rad,
            ca.fabs(ys[0, :] - y_ref[0, :]) > lim.max_position_error_m[0],
            ca.fabs(ys[IZ, :] - y_ref[IZ, :]) > lim.max_position_error_m[1]]
    crossed = ca.mmax(ca.vertcat(*rows))
    crossed = ca.fmax(crossed, ca.fmax(lf_mean < lim.load_factor[0], lf_mean > lim.load_factor[1]))
    # the observation (TrackingTask.observation_from) of the filtered outputs
    if sos is None:
        y_obs, zi_out = ys[:, -1], zi
    else:
        y_obs, zi_out = _butterworth(sos, [ys[:, j] for j in range(1, n1)], zi)
    scales = ca.DM(task._error_scales)
    y_now = y_obs_ref[:, 0]
    parts = [(y_obs - y_now) / scales, (y_obs[1:] - y_start[1:]) / ca.DM(OBS_STATE_SCALES),
             (u_cols[-1] - centre) / half]
    parts += [(y_obs_ref[:, j] - y_now) / scales for j in range(1, p1)]
    parts.append(ca.fmin(t[-1] / duration, 1.0))
    obs = _clip(ca.vertcat(*parts), -OBS_LIMIT, OBS_LIMIT)
    inputs = [y0, u_prev, action, wind, var, t0, y_ref, y_obs_ref, zi, consts] + ([p] if per_env_p else [])
    outputs = [ys, extra, u_grid, obs, ca.vertcat(track, rate), ca.vertcat(lf_mean, crossed), zi_out, y_obs]
    name = "reduced_env_step" + ("_p" if per_env_p else "")
    return ca.Function(name, inputs, ca.cse(outputs)), layout


def task_constants(task: TrackingTask) -> NDArray[np.float64]:
    """(13,) the kernel's ``task`` input: the action centre, the starting state, the duration (s)."""
    return np.concatenate([task._u_centre, task._y_start, [task.duration_s]])


class CompiledStep:
    """:func:`step_kernel` mapped over ``n_envs`` envs, compiled and bound to NumPy arrays.

    :attr:`args` and :attr:`res` are views of the bound buffers shaped per env (fill the
    arguments in place, read the results before the next call): ``y0`` (N, 7), ``u_prev``
    (N, 5), ``action`` (N, 5 K), ``wind`` (N, n1, 2), ``var`` (N, 2), ``t0`` (N,), ``y_ref``
    (N, n1, 7), ``y_obs_ref`` (N, P1, 7), ``zi`` (N, zi_size), ``task`` (N, 13), ``p`` (N, n_p); results ``y``
    (N, n1, 7), ``extra`` (N, n1, 3), ``u`` (N, n1, 5), ``obs`` (N, n_obs), ``costs`` (N, 2),
    ``screen`` (N, 2), ``zi`` (N, zi_size), ``y_obs`` (N, 7).

    Parameters
    ----------
    compile : True (C, cached on disk; N > 1: the envs in lock step, :mod:`rotorgym.envs.lanes`,
        whose first compile takes minutes of gcc, once per configuration for every N) or False
        (CasADi's virtual machine: slow, for tests and machines without a compiler).
    threads : OpenMP threads of a batch (default 1; more only on idle cores).
    """

    ARG_NAMES = ("y0", "u_prev", "action", "wind", "var", "t0", "y_ref", "y_obs_ref", "zi", "task", "p")
    RES_NAMES = ("y", "extra", "u", "obs", "costs", "screen", "zi", "y_obs")

    def __init__(self, task: TrackingTask, plant: ReducedPlant, sos: NDArray[np.float64] | None,
                 n_envs: int, compile: bool = True, per_env_p: bool = False, threads: int = 1) -> None:
        kernel, self.layout = step_kernel(task, plant, sos, per_env_p)
        lay, n = self.layout, int(n_envs)
        flags: tuple[str, ...] = FAST_FLAGS
        lanes_lib = compile_lanes(kernel, LANES_FLAGS) if compile and n > 1 else None
        call: codegen.BufferedFunction | LanesFunction
        if lanes_lib is not None:  # the envs in lock step (rotorgym.envs.lanes): about twice as fast
            self.function = kernel
            call = LanesFunction(kernel, lanes_lib, n, threads)
            self._run = call._eval_all
            rows = call.n_padded
        else:
            if n == 1:
                fn = kernel
            else:  # one loop over the envs in C, split over the cores (OpenMP; the VM runs it serially)
                mapped = kernel.map(n, "openmp" if compile and threads > 1 else "serial")
                sym = mapped.mx_in()
                fn, flags = ca.Function(f"{kernel.name()}_x{n}", sym, mapped.call(sym)), OPENMP_FLAGS
            self.function = codegen.compile_function(fn, flags=flags) if compile else fn
            call = codegen.BufferedFunction(self.function)
            self._run, rows = call._eval, n
        self._call = call
        arg_shapes = [(N_Y,), (N_U,), (lay.action_size,), (lay.n1, 2), (2,), (), (lay.n1, N_Y), (lay.p1, N_Y),
                      (lay.zi_size,), (N_TASK,), (lay.n_p,)][:len(call.args)]
        res_shapes = [(lay.n1, N_Y), (lay.n1, 3), (lay.n1, N_U), (lay.n_obs,), (N_COSTS,), (N_SCREEN,), (lay.zi_size,),
                      (N_Y,)]
        # views of the first n rows (the lanes pad the batch to a multiple of their width)
        self.args = {name: buf.reshape((rows, *shape))[:n] for name, buf, shape in
                     zip(self.ARG_NAMES, call.args, arg_shapes)}
        self.res = {name: buf.reshape((rows, *shape))[:n] for name, buf, shape in
                    zip(self.RES_NAMES, call.res, res_shapes)}

    def __call__(self) -> dict[str, NDArray[np.float64]]:
        """Evaluate on the bound arguments; the results (:attr:`res`)."""
        self._run()
        return self.res
