"""A native batched RotorManeuver-v0: N reduced-plant envs advanced by one compiled call.

:class:`RotorManeuverVectorEnv` is a :class:`gymnasium.vector.VectorEnv` whose N envs share
one plant model and one task and differ in their state, seed, vehicle variation (mass, CG),
turbulence and, with ``per_env_p=True``, defect parameters. A step is one call of the
compiled step kernel mapped over the N envs (:class:`rotorgym.envs.step_kernel.CompiledStep`:
window, reward, limits' screen, low-pass and observation); what stays in NumPy is vectorized
over N (action checks, reference rows gathered by step index, autoreset bookkeeping), and
only turbulence sampling and the naming of a crossed limit are per env (the envs that need it).
Turbulence is the single env's Dryden generator run for the N envs at once
(:mod:`rotorgym.envs.batch_turbulence`: each env's own noise stream, the wind to about 1e-15
relative, not bit for bit; per env the single generator costs several compiled steps a window).
With OpenBLAS's default threads on busy cores a small ``expm`` takes milliseconds instead of
tens of microseconds: ``OPENBLAS_NUM_THREADS=1`` avoids that (for the single env too).

Env ``i`` of a batch reset with ``seed=s`` flies the episode of
``gym.make("RotorManeuver-v0", plant=..., fast_step=True)`` reset with seed ``s + i`` and
given the same actions: the same kernel code on the same numbers, so the same bits without
turbulence, and to about 1e-12 relative with it (``tests/unit/envs/test_vector_env.py``);
against the default (NumPy) step the rewards agree
to about 1e-15 relative (:mod:`rotorgym.envs.step_kernel`).

Autoreset follows Gymnasium 1.x (``metadata["autoreset_mode"]``): ``NEXT_STEP`` (default:
the step after an episode's end resets that env, ignores its action and returns reward 0)
or ``SAME_STEP`` (the env is reset at once; ``info["final_obs"]`` and ``info["final_info"]``
hold the episode's end, what Stable-Baselines3 expects: :mod:`rotorgym.baselines.vec_adapter`).
``info`` is Gymnasium's dict of arrays with ``_key`` masks: ``t_s``, ``tracking_cost``,
``rate_cost``, ``action_clipped`` and ``termination`` (the limit's name, ``"plant_diverged"``
for a non-finite window, whose env keeps its last observation: never NaN) after a step,
``mass_kg`` and ``cg_x_offset_m`` after a reset. The single env's per-window arrays
(``y_window``, ``diagnostics``, ...) are not gathered: read :attr:`state` for the outputs.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from numpy.typing import ArrayLike, NDArray

from rotorgym import codegen
from rotorgym.envs.batch_turbulence import BatchedDryden
from rotorgym.envs.observation_filter import WindowButterworth
from rotorgym.envs.plants import ReducedPlant
from rotorgym.envs.registration import ENV_ID
from rotorgym.envs.rotor_maneuver import RotorManeuverEnv
from rotorgym.envs.step_kernel import CompiledStep, task_constants
from rotorgym.reduced.conventions import IVX, IVZ, IZ, N_Y

VECTOR_PLANTS = ("reduced", "synthetic")
_REJECTED = {"render_mode": None, "dof": 3, "fast_step": None, "timing_in_info": None}


def _num_envs(value: object) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or int(value) < 1:
        raise ValueError(f"num_envs must be a positive integer, got {value!r}")
    return int(value)


class RotorManeuverVectorEnv(VectorEnv):
    """N envs of RotorManeuver-v0 on the reduced or synthetic plant, one compiled call a step.

    Parameters
    ----------
    num_envs : N >= 1.
    plant : "reduced" (default), "synthetic", or a 2-D :class:`rotorgym.envs.plants.ReducedPlant`
        (e.g. :func:`rotorgym.envs.plants.synthetic_plant` with other defects; its numbers are
        folded into the kernel, so each such plant compiles its own, once per machine).
    autoreset_mode : :class:`gymnasium.vector.AutoresetMode` ``NEXT_STEP`` (default) or
        ``SAME_STEP`` (or their values, "NextStep", "SameStep").
    per_env_p : give each env its own defect parameters (:meth:`set_defect_parameters`;
        the general window, about 3.7 times the work per env); default: the plant's ``p``
        folded in.
    turbulence_sigma_w_m_s : (N,) each env's own Dryden intensity (m/s), for domain
        randomization (:class:`rotorgym.envs.batch_turbulence.BatchedDryden`); default: the
        ``turbulence`` argument's for every env. Env ``i`` flies the turbulence of the single
        env with ``turbulence=TurbulenceConfig(sigma[i])``.
    threads : OpenMP threads the batch is split over (default 1: on cores that other
        processes keep busy, threads that wait for each other make a batch several times
        slower; give 2 or more on idle cores).
    **env_kwargs : the single env's arguments (:class:`rotorgym.envs.rotor_maneuver.RotorManeuverEnv`:
        ``maneuver``, ``action_mode``, ``turbulence``, ``mass_variation``, ...), checked
        by it; ``plant_options={"compile": False}`` runs the kernel on CasADi's virtual
        machine (slow; tests), by default it is compiled (cached; the first time takes about
        five minutes of gcc, once per configuration for every N: :mod:`rotorgym.envs.lanes`).
        ``dof=6``, ``render_mode``, ``fast_step`` and ``timing_in_info`` do not apply.

    Spaces: ``single_action_space`` and ``single_observation_space`` are the single env's;
    ``action_space`` (N, 5 K) and ``observation_space`` (N, n_obs), float32.
    """

    def __init__(self, num_envs: int, plant: str | ReducedPlant = "reduced",
                 autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP, per_env_p: bool = False,
                 threads: int = 1, turbulence_sigma_w_m_s: ArrayLike | None = None, **env_kwargs: Any) -> None:
        self.num_envs = _num_envs(num_envs)
        if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1:
            raise ValueError(f"threads must be a positive integer, got {threads!r}")
        if not isinstance(plant, ReducedPlant) and plant not in VECTOR_PLANTS:
            raise ValueError(f"plant must be one of {VECTOR_PLANTS} or a ReducedPlant for the native vector env, "
                             f"got {plant!r} (other plants: gymnasium.vector.SyncVectorEnv or AsyncVectorEnv)")
        for key, default in _REJECTED.items():
            if key in env_kwargs and env_kwargs[key] != default:
                raise ValueError(f"{key}={env_kwargs[key]!r} does not apply to the vector env")
        mode = AutoresetMode(autoreset_mode) if isinstance(autoreset_mode, str) else autoreset_mode
        if mode not in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
            raise ValueError(f"autoreset_mode must be NEXT_STEP or SAME_STEP, got {autoreset_mode!r}")
        if not isinstance(per_env_p, bool):
            raise ValueError(f"per_env_p must be True or False, got {per_env_p!r}")
        options = dict(env_kwargs.pop("plant_options", None) or {})
        compile_kernel = options.pop("compile", True)
        if compile_kernel not in (True, False):
            raise ValueError(f"plant_options['compile'] must be True or False here, got {compile_kernel!r}")
        # the single env checks every argument and builds the task, the plant and the spaces
        self._template = RotorManeuverEnv(plant=plant, plant_options=options, **env_kwargs)
        env = self._template
        if not isinstance(env.plant, ReducedPlant):  # pragma: no cover - the names above make one
            raise TypeError("the vector env needs a reduced plant")
        self.plant: ReducedPlant = env.plant
        self.task = env.task
        self.metadata = {"autoreset_mode": mode, "render_modes": []}
        self.render_mode = None
        self.single_action_space = env.action_space
        self.single_observation_space = env.observation_space
        n = self.num_envs
        self.action_space = spaces.Box(-1.0, 1.0, (n, *env.task.action_shape), np.float32)
        self.observation_space = spaces.Box(-100.0, 100.0, (n, int(env.task.observation_space().shape[0])),
                                            np.float32)
        design = None if env.filter_cutoff_hz is None else \
            WindowButterworth(env.filter_cutoff_hz, self.plant.steering_dt_s, N_Y)
        sos = None if design is None else design.sos
        self._zi_unit = None if design is None else design._zi_unit
        self.kernel = CompiledStep(self.task, self.plant, sos, n, compile=bool(compile_kernel) and
                                   codegen.compiler_available() is not None, per_env_p=per_env_p,
                                   threads=int(threads))
        self.per_env_p = per_env_p
        if per_env_p:
            self.kernel.args["p"][:] = self.plant.p
        self._tables()
        self._rngs: list[np.random.Generator | None] = [None] * n
        sigmas = self._sigmas(turbulence_sigma_w_m_s, env.turbulence_config.sigma_w_m_s)
        self._turbulence = BatchedDryden(env.turbulence_config, self.plant.steering_dt_s, n, sigmas) \
            if (sigmas > 0).any() else None
        self._mass, self._cg = np.zeros(n), np.zeros(n)
        self._t, self._steps = np.zeros(n), np.zeros(n, dtype=np.int64)
        self._obs = np.zeros(self.observation_space.shape, np.float32)
        self._y_obs = np.zeros((n, N_Y))
        self._autoreset = np.zeros(n, dtype=bool)
        self._reset_once = False

    # ------------------------------------------------------------------ set-up
    def _sigmas(self, per_env: ArrayLike | None, default: float) -> NDArray[np.float64]:
        """Each env's turbulence intensity (N,) (m/s), checked."""
        n = self.num_envs
        if per_env is None:
            return np.full(n, default)
        try:
            sigmas = np.asarray(per_env, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"turbulence_sigma_w_m_s must be {n} numbers, got {per_env!r}") from exc
        if sigmas.shape != (n,) or not np.isfinite(sigmas).all() or (sigmas < 0).any():
            raise ValueError(f"turbulence_sigma_w_m_s must be {n} finite non-negative numbers (one per env), "
                             f"got {per_env!r}")
        return sigmas

    def _tables(self) -> None:
        """Every episode flies the same window grids: the reference rows of step k are
        gathered from tables built once (the single env's rows, :meth:`TrackingTask.step_references`)."""
        task, grid = self.task, self.plant._grid
        n_steps = task.n_steps
        t = 0.0
        y_ref, y_next = [], []
        for _ in range(n_steps):
            rows, nxt = task.step_references(t + grid)
            y_ref.append(rows)
            y_next.append(nxt)
            t = float((t + grid)[-1])  # the single env's clock: the window grid's last time
        self._y_ref, self._y_next = np.asarray(y_ref), np.asarray(y_next)
        self._obs_ref0 = task.reference_at(0.0 + task._observation_times_s)
        self.kernel.args["task"][:] = task_constants(task)

    @property
    def state(self) -> dict[str, NDArray[np.float64]]:
        """Copies of the envs' physical state: ``y`` (N, 7), ``u`` (N, 5), ``y_filtered`` (N, 7),
        ``t_s`` (N,), ``step`` (N,)."""
        a = self.kernel.args
        return {"y": a["y0"].copy(), "u": a["u_prev"].copy(), "y_filtered": self._y_obs.copy(),
                "t_s": self._t.copy(), "step": self._steps.copy()}

    def set_defect_parameters(self, p: ArrayLike) -> None:
        """Defect parameters of every env, (n_p,) or (N, n_p) (``per_env_p=True`` only); they
        apply from the next step (e.g. set them before a reset to randomize the next episodes)."""
        if not self.per_env_p:
            raise ValueError("set_defect_parameters needs per_env_p=True (the plant's p is folded in)")
        n_p = self.plant.model.n_p
        arr = np.asarray(p, dtype=float)
        if arr.shape not in ((n_p,), (self.num_envs, n_p)) or not np.isfinite(arr).all():
            raise ValueError(f"p must be finite, ({n_p},) or ({self.num_envs}, {n_p}), got shape {arr.shape}")
        self.kernel.args["p"][:] = arr

    # ------------------------------------------------------------------ reset
    def _reset_env(self, i: int, seed: int | None) -> NDArray[np.float32]:
        """Reset env ``i`` as the single env's ``reset(seed=seed)`` does; its observation."""
        env, task = self._template, self.task
        if seed is not None or self._rngs[i] is None:
            self._rngs[i], _ = seeding.np_random(seed)
        rng = self._rngs[i]
        assert rng is not None
        lim, nominal = env.variation_limits, env._nominal_mass_kg
        mass = nominal * (1.0 + float(np.clip(env.mass_variation * rng.standard_normal(), -lim.mass_fraction,
                                              lim.mass_fraction))) if env.mass_variation > 0 else nominal
        cg = float(np.clip(env.cg_variation_m * rng.standard_normal(), -lim.cg_x_offset_m, lim.cg_x_offset_m)) \
            if env.cg_variation_m > 0 else 0.0
        if self._turbulence is not None:
            self._turbulence.reset(i)
        a = self.kernel.args
        y0, u0 = task.y_trim, np.array(task.reference.u[0], float)
        a["y0"][i], a["u_prev"][i] = y0, u0
        a["var"][i] = (mass, cg + self.plant.default_variation.cg_x_offset_m)
        a["wind"][i] = 0.0
        if self._zi_unit is not None:
            a["zi"][i] = (self._zi_unit[None, :, :] * y0[:, None, None]).ravel()
        self._y_obs[i] = y0
        self._mass[i], self._cg[i] = mass, cg
        self._t[i], self._steps[i] = 0.0, 0
        self._autoreset[i] = False
        obs = task.observation_from(0.0, y0, u0, self._obs_ref0)
        self._obs[i] = obs
        return obs

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None
              ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Reset the envs (all, or ``options={"reset_mask": mask}`` (N,) bool); ``seed`` an int
        (env i gets ``seed + i``), a list of N seeds (None: keep its generator) or None."""
        n = self.num_envs
        mask = np.ones(n, dtype=bool)
        if options:
            unknown = set(options) - {"reset_mask"}
            if unknown:
                raise ValueError(f"options: unknown keys {sorted(unknown)} (known: reset_mask)")
            mask = np.asarray(options["reset_mask"])
            if mask.shape != (n,) or mask.dtype != np.bool_ or not mask.any():
                raise ValueError(f"options['reset_mask'] must be a bool array of shape ({n},) with a True")
        if seed is None:
            seeds: list[int | None] = [None] * n
        elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            seeds = [int(seed) + i for i in range(n)]
        else:
            seeds = list(seed)  # type: ignore[arg-type]
            if len(seeds) != n:
                raise ValueError(f"seed must be an int, None or a list of {n} seeds, got {len(seeds)}")
        for i in np.flatnonzero(mask):
            self._reset_env(int(i), seeds[i])
        self._reset_once = True
        info = {"mass_kg": self._mass.copy(), "_mass_kg": mask.copy(), "cg_x_offset_m": self._cg.copy(),
                "_cg_x_offset_m": mask.copy()}
        return self._obs.copy(), info

    # ------------------------------------------------------------------ step
    def _actions(self, actions: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        raw = np.asarray(actions)
        if raw.dtype.kind not in "fiu":
            raise ValueError(f"actions must hold real numbers, got dtype {raw.dtype}")
        if raw.shape != self.action_space.shape:
            raise ValueError(f"actions must have shape {self.action_space.shape} (num_envs, action size), "
                             f"got {raw.shape}")
        a = raw.astype(float)
        if not np.isfinite(a).all():
            raise ValueError("actions contain NaN or infinite values")
        return a, (np.abs(a) > 1.0).any(axis=1)

    def step(self, actions: ArrayLike) -> tuple[NDArray[np.float32], NDArray[np.float64], NDArray[np.bool_],
                                                 NDArray[np.bool_], dict[str, Any]]:
        """Advance every env one 0.2 s window (:class:`gymnasium.vector.VectorEnv` semantics)."""
        if not self._reset_once:
            raise gym.error.ResetNeeded("call reset() before step()")
        a_all, clipped = self._actions(actions)
        n, task, args = self.num_envs, self.task, self.kernel.args
        resetting = self._autoreset.copy()
        active = ~resetting
        args["action"][:] = a_all
        k = np.minimum(self._steps, task.n_steps - 1)
        args["t0"][:] = self._t
        np.take(self._y_ref, k, axis=0, out=args["y_ref"])
        np.take(self._y_next, k, axis=0, out=args["y_obs_ref"])
        if self._turbulence is not None:  # at each window start's ground speed and height (the single env's)
            y, envs = args["y0"], np.flatnonzero(active)
            speed = np.hypot(y[envs, IVX], y[envs, IVZ])
            rngs = [rng for rng in (self._rngs[i] for i in envs) if rng is not None]
            args["wind"][envs] = self._turbulence.sample(envs, self.plant.substeps + 1, speed, y[envs, IZ], rngs)
        res = self.kernel()
        finite = np.isfinite(res["y"].reshape(n, -1)).all(axis=1) & np.isfinite(res["extra"].reshape(n, -1)).all(axis=1)
        ok, diverged = active & finite, active & ~finite
        terminated, truncated = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
        reasons = np.full(n, None, dtype=object)
        # the envs that flew: take the window's end as their state (all of them, most steps:
        # whole-array copies then, masked ones cost several times as much)
        every = slice(None) if ok.all() else ok
        rewards = -(res["costs"][:, 0] + res["costs"][:, 1])
        rewards[~ok] = 0.0
        self._t[every] += self.plant._grid[-1]
        self._steps[every] += 1
        args["y0"][every], args["u_prev"][every] = res["y"][every, -1], res["u"][every, -1]
        self._y_obs[every] = res["y_obs"][every]
        args["zi"][every] = res["zi"][every]
        self._obs[every] = res["obs"][every]
        for i in np.flatnonzero(ok & (res["screen"][:, 1] > 0.0)):  # name the limit (rare)
            reasons[i] = task.termination(res["y"][i], self._y_ref[k[i]], float(res["screen"][i, 0]))
        terminated[ok] = reasons[ok] != None  # noqa: E711 - element-wise on an object array
        for i in np.flatnonzero(terminated):
            rewards[i] -= task.termination_penalty(float(self._t[i]))
        truncated[ok] = ~terminated[ok] & (self._steps[ok] >= task.n_steps)
        for i in np.flatnonzero(diverged):  # the state stays at the window's start; obs the last one
            reasons[i], terminated[i] = "plant_diverged", True
            rewards[i] = -task.termination_penalty(float(self._t[i]))
        info: dict[str, Any] = {"t_s": self._t.copy(), "_t_s": active.copy(),
                                "tracking_cost": np.where(ok, res["costs"][:, 0], 0.0), "_tracking_cost": ok.copy(),
                                "rate_cost": np.where(ok, res["costs"][:, 1], 0.0), "_rate_cost": ok.copy(),
                                "action_clipped": clipped & active, "_action_clipped": active.copy()}
        ended = terminated | truncated
        if ended.any():
            info["termination"], info["_termination"] = reasons, terminated.copy()
        obs = self._obs.copy()
        if self.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP and ended.any():
            final_obs = np.full(n, None, dtype=object)
            final_info = np.full(n, None, dtype=object)
            for i in np.flatnonzero(ended):
                final_obs[i] = obs[i].copy()
                final_info[i] = {key: info[key][i] for key in ("t_s", "tracking_cost", "rate_cost", "termination")
                                 if key in info and info[f"_{key}"][i]}
                obs[i] = self._reset_env(int(i), None)
            info.update(final_obs=final_obs, _final_obs=ended.copy(), final_info=final_info, _final_info=ended.copy())
            ended = np.zeros(n, dtype=bool)
        for i in np.flatnonzero(resetting):  # NEXT_STEP: the envs that ended last step start again
            obs[i] = self._reset_env(int(i), None)
        if resetting.any():
            info.update(mass_kg=self._mass.copy(), _mass_kg=resetting.copy(), cg_x_offset_m=self._cg.copy(),
                        _cg_x_offset_m=resetting.copy())
        self._autoreset = ended
        return obs, rewards, terminated, truncated, info

    def close_extras(self, **kwargs: Any) -> None:
        # a constructor that refused its arguments leaves no template (VectorEnv.__del__ closes)
        template = getattr(self, "_template", None)
        if template is not None:
            template.close()


def make_vector(num_envs: int = 1, plant: str = "reduced", **kwargs: Any) -> VectorEnv:
    """``RotorManeuver-v0``'s vector entry point (``gym.make_vec(ENV_ID, num_envs, ...)``):
    the native :class:`RotorManeuverVectorEnv` for the reduced and synthetic plants, else a
    :class:`gymnasium.vector.SyncVectorEnv` of single envs (what ``make_vec`` builds for an
    env without a vector entry point; the comprehensive plant is the single env's default)."""
    if plant in VECTOR_PLANTS and kwargs.get("dof", 3) == 3 and kwargs.get("render_mode") is None:
        return RotorManeuverVectorEnv(num_envs, plant=plant, **kwargs)
    n = _num_envs(num_envs)
    return gym.vector.SyncVectorEnv([lambda: gym.make(ENV_ID, plant=plant, **kwargs) for _ in range(n)])
