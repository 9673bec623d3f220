"""RotorManeuver-v0: track a planned maneuver with a helicopter plant, one 0.2 s window per step.

The env composes a **plant** (:class:`rotorgym.interfaces.Plant`: the comprehensive multibody
helicopter by default) with a **task** (:class:`rotorgym.envs.task.TrackingTask`: the reference,
the action and observation encodings, the reward and termination; its docstring gives them).
A step is one steering window (paper, Fig. 4): the task turns the action into a control
profile, the plant integrates the window on its steering grid in the sampled turbulence, and
the task scores the window and checks its limits. The env adds only what belongs to an
episode: seeded vehicle variation and turbulence, the observation's low-pass filter, the
flown history and rendering.

A comprehensive plant trims with other controls than the reduced model the reference was
planned on (the model defect: about 2 deg more collective); the plant starts in its own trim,
``info["u"]`` after ``reset``, so zero action is not steady flight there. Actions outside the
box are clipped and ``info["action_clipped"]`` is True; NaN, inf or a wrong shape raise
``ValueError``. A diverged plant ends the episode with ``info["termination"] ==
"plant_diverged"`` and the termination penalty.

``dof=6`` flies the three-dimensional maneuvers (:mod:`rotorgym.mpc.maneuvers3d`) with 13
states, :class:`rotorgym.envs.task6.TrackingTask6` (its docstring: the observation layout,
the lateral reward and limits), the 6-DOF plants of :mod:`rotorgym.envs.plants6` and
three-component Dryden turbulence. ``dof=3`` (the default) is the longitudinal env as before.
"""

from __future__ import annotations

import time
from typing import Any, cast

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.error import ResetNeeded
from numpy.typing import NDArray

from rotorgym import codegen
from rotorgym.envs.arguments import EnvArguments
from rotorgym.envs.builders import TRIM_HOLD_AIRSPEED_M_S, TRIM_HOLD_ALTITUDE_M, make_plant, make_plant6, make_reference
from rotorgym.envs.disturbances import DrydenTurbulence, TurbulenceConfig
from rotorgym.envs.observation_filter import WindowButterworth
from rotorgym.envs.plants import ReducedPlant
from rotorgym.envs.references6 import check_maneuver_name6, make_reference6
from rotorgym.envs.registration import WINDOW_S
from rotorgym.envs.step_kernel import CompiledStep, task_constants
from rotorgym.envs.task import TerminationLimits, TrackingTask, control_profile, vehicle_control_limits
from rotorgym.envs.task6 import LateralLimits, TrackingTask6
from rotorgym.errors import SimulationDiverged, TrimNotConverged
from rotorgym.interfaces import Plant, Reference, Variation, VariationLimits
from rotorgym.mpc.tracking_cost import TrackingWeights
from rotorgym.reduced.conventions import IPSI, IVX, IVY, IVZ, IZ, N_Y, N_Y6
from rotorgym.reduced.trim import TrimError

MAX_VARIATION_DRAWS = 3  # vehicle variations a reset tries before it gives up (reset(): trim)
RESET_OPTIONS = ("reference",)  # reset(options={"reference": ...}) flies another reference
DEFAULT_MANEUVER = {3: "obstacle_avoidance", 6: "coordinated_turn"}
_NO_LOAD_FACTOR = np.ones(1)  # a plant without the diagnostic: 1 g (read only)
HOVER_TRACK_SPEED_M_S = 0.5  # below this ground speed the turbulence's track is the heading


class RotorManeuverEnv(gym.Env[NDArray[np.float32], NDArray[np.float32]]):
    """Helicopter maneuver tracking (module docstring; spaces and reward: :mod:`rotorgym.envs.task`).

    Parameters
    ----------
    plant : "comprehensive" (default: the multibody plant), "reduced" (the nominal reduced
        model: fast, for pre-training and tests), "synthetic" or a :class:`rotorgym.interfaces.Plant`.
    maneuver : maneuver name (default ``"obstacle_avoidance"``; with ``dof=6``
        ``"coordinated_turn"``; planned once and cached on disk) or a reference
        (:func:`rotorgym.envs.builders.make_reference`); ``reset(options=
        {"reference": ...})`` switches the reference for the next episode (MMSA re-planning).
    action_mode : "hold" (default) or "profile"; profile_nodes : K for "profile".
    preview_s, preview_nodes : reference preview in the observation (default 2.0 s, 10 nodes).
    weights : tracking weights shared with the MPC.
    turbulence : seeded Dryden turbulence (default none).
    mass_variation : relative std of the gross mass per episode (seeded); cg_variation_m : std
        of the CG shift (m).
    filter_cutoff_hz : cut-off of the observation's low-pass filter (None: raw outputs).
    limits : termination limits; termination_penalty_per_s : see :mod:`rotorgym.envs.task`.
    render_mode : None, "rgb_array" or "human".
    timing_in_info : add wall-clock timing to ``info["timing"]`` (off by default because it
        makes ``info`` differ between identical runs; ``env.timing`` always has it).
    plant_options : options of the named plant (JSON-able): the comprehensive plant's, e.g.
        ``{"configuration": "full"}`` (:data:`rotorgym.envs.arguments.PLANT_OPTION_NAMES`); the
        reduced and synthetic plants' ``{"compile": True}`` (their window as compiled C,
        :class:`rotorgym.envs.plants.ReducedPlant`).
    dof : 3 (default: longitudinal, 7 states) or 6 (13 states, the 3-D maneuvers, module
        docstring); with 6, ``plant`` is "reduced" or "comprehensive" (``configuration="full"``).
    lateral_limits : :class:`rotorgym.envs.task6.LateralLimits` (``dof=6`` only). In 6-DOF the
        reward weighs the thirteen states with ``weights`` (its ``lateral_scales`` for the six
        lateral-directional ones), in the MPC tracker's heading frame.
    fast_step : run the whole step (window, reward, limits, filter, observation) as one
        compiled call (:mod:`rotorgym.envs.step_kernel`; reduced and synthetic plants, ``dof=3``;
        compiled once, about 20 s of gcc, then cached). Off by default: its rewards and states
        agree with the default step's to rounding (``rtol`` 1e-12), not bit for bit, and
        ``timing["plant_ms"]`` is then the whole compiled step's. About 5 times faster: for RL.

    Every argument is checked here (:mod:`rotorgym.envs.arguments`). ``step`` before ``reset``,
    or after the episode has ended, raises ``gymnasium.error.ResetNeeded``; ``reset`` takes only
    the option ``"reference"``. The env pickles and deep-copies (the comprehensive plant rebuilds
    its compiled functions from the disk cache), so ``env.spec`` and vector envs with ``spawn``
    work with plant objects too.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 5}

    def __init__(self, plant: str | Plant = "comprehensive", maneuver: str | Reference | None = None,
                 action_mode: str = "hold", profile_nodes: int = 2, preview_s: float = 2.0,
                 preview_nodes: int = 10, weights: TrackingWeights | None = None,
                 turbulence: TurbulenceConfig | None = None, mass_variation: float = 0.0,
                 cg_variation_m: float = 0.0, filter_cutoff_hz: float | None = 6.0,
                 limits: TerminationLimits | None = None, termination_penalty_per_s: float = 50.0,
                 render_mode: str | None = None, timing_in_info: bool = False,
                 plant_options: dict[str, Any] | None = None, dof: int = 3,
                 lateral_limits: LateralLimits | None = None, fast_step: bool = False) -> None:
        args = EnvArguments(action_mode, profile_nodes, preview_s, preview_nodes, weights, turbulence,
                            mass_variation, cg_variation_m, filter_cutoff_hz, limits, termination_penalty_per_s,
                            render_mode, timing_in_info, {} if plant_options is None else plant_options, dof,
                            lateral_limits, fast_step)
        self.dof = args.dof
        maneuver = DEFAULT_MANEUVER[self.dof] if maneuver is None else maneuver
        if self.dof == 6:
            check_maneuver_name6(maneuver)  # before a plant is built
        self.plant = (make_plant6 if self.dof == 6 else make_plant)(plant, WINDOW_S, args.plant_options)
        n_sub = self.plant.window_s / self.plant.steering_dt_s
        if abs(self.plant.window_s - WINDOW_S) > 1e-12 or abs(n_sub - round(n_sub)) > 1e-9:
            raise ValueError("plant: its window must be 0.2 s and an integer number of substeps")
        self.n_substeps = int(round(n_sub))
        args.check_against(self.plant, self.n_substeps)
        vehicle = self.plant.vehicle
        control_min, control_max = vehicle_control_limits(vehicle)
        common = dict(control_min=control_min, control_max=control_max,
                      omega_nominal_rad_s=vehicle.main_rotor.omega_nominal_rad_s, action_mode=args.action_mode,
                      profile_nodes=args.profile_nodes if args.action_mode == "profile" else 1,
                      preview_s=args.preview_s, preview_nodes=args.preview_nodes, weights=args.weights,
                      limits=args.limits, termination_penalty_per_s=args.termination_penalty_per_s, window_s=WINDOW_S)
        self.task: TrackingTask
        if self.dof == 6:
            reference = self._reference6(maneuver)
            self.task = TrackingTask6(reference=reference, action_centre=self._action_centre(reference),
                                      lateral_limits=args.lateral_limits,
                                      **common)
        else:
            self.task = TrackingTask(reference=make_reference(maneuver, self.plant), **common)
        self.n_y = N_Y6 if self.dof == 6 else N_Y
        self.turbulence_config = args.turbulence
        self.mass_variation, self.cg_variation_m = args.mass_variation, args.cg_variation_m
        self.variation_limits: VariationLimits = getattr(self.plant, "variation_limits", VariationLimits())
        self.filter_cutoff_hz = args.filter_cutoff_hz
        self.render_mode = args.render_mode
        self.timing_in_info = args.timing_in_info
        self.timing: dict[str, float] = {}
        self._episode_over: bool | None = None  # None: never reset; True: terminated or truncated
        # Box is generic in its dtype in a way the checker cannot narrow to float32
        self.action_space = cast("spaces.Space[NDArray[np.float32]]", self.task.action_space())
        self.observation_space = cast("spaces.Space[NDArray[np.float32]]", self.task.observation_space())
        self._nominal_mass_kg = float(vehicle.airframe.mass_kg)
        self._turbulence = DrydenTurbulence(self.turbulence_config, self.plant.steering_dt_s,
                                            components=3 if self.dof == 6 else 2)
        self._history: list[NDArray[np.float64]] = []
        self._renderer: Any = None
        self._filter: WindowButterworth | None = None
        self.fast_step = args.fast_step
        self._kernel: CompiledStep | None = self._compiled_step() if self.fast_step else None

    def _compiled_step(self) -> CompiledStep:
        """The compiled step of ``fast_step=True`` (from the disk cache after the first compile)."""
        sos = None if self.filter_cutoff_hz is None else \
            WindowButterworth(self.filter_cutoff_hz, self.plant.steering_dt_s, self.n_y).sos
        return CompiledStep(self.task, cast(ReducedPlant, self.plant), sos, 1,
                            compile=codegen.compiler_available() is not None)

    def _reference6(self, maneuver: str | Reference) -> Reference:
        # the trim hold at the 2-D one's condition (60 kt, 100 m)
        return make_reference6(maneuver, self.plant, TRIM_HOLD_AIRSPEED_M_S, TRIM_HOLD_ALTITUDE_M)

    def _action_centre(self, reference: Reference) -> NDArray[np.float64]:
        """The plant's own straight level trim at the reference's start (the 6-DOF action centre)."""
        y0 = np.asarray(reference.y[0], float)
        return np.asarray(self.plant.trim(float(np.linalg.norm(y0[[IVX, IVY, IVZ]])), float(y0[IZ])).u, float)

    # ------------------------------------------------------------------ the task's view
    @property
    def reference(self) -> Reference:
        """The reference tracked this episode."""
        return self.task.reference

    @property
    def u_trim(self) -> NDArray[np.float64]:
        """(5,) the action centre: the reference's starting trim controls (dof=6: the plant's
        straight trim at the reference's start)."""
        return self.task.u_trim

    @property
    def y_trim(self) -> NDArray[np.float64]:
        """(7,) the reference's starting state ((13,) with dof=6)."""
        return self.task.y_trim

    @property
    def n_steps(self) -> int:
        """Steps (windows) until the maneuver's end, where the episode truncates."""
        return self.task.n_steps

    @property
    def action_mode(self) -> str:
        return self.task.action_mode

    @property
    def profile_nodes(self) -> int:
        return self.task.profile_nodes

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Start an episode in trim at the reference's start, on a vehicle drawn from the
        mass and CG variation (``info["mass_kg"]``, ``info["cg_x_offset_m"]``).

        A drawn vehicle that the plant cannot trim there (the comprehensive plant's Newton
        iteration does not converge, e.g. a heavy vehicle with its CG far aft) is not flown:
        another is drawn, up to :data:`MAX_VARIATION_DRAWS` in all, and
        ``info["variation_redraws"]`` says how many were dropped. ``options={"reference": r}``
        flies another reference from this episode on.

        Raises
        ------
        RuntimeError : no drawn vehicle trimmed (the message names the last one and the trim's
            error), or the nominal vehicle does not trim.
        """
        if options is not None:
            if not isinstance(options, dict):
                raise TypeError(f"options must be a dict or None, got {type(options).__name__}")
            unknown = set(options) - set(RESET_OPTIONS)
            if unknown:
                raise ValueError(f"options: unknown keys {sorted(unknown)} (known: {', '.join(RESET_OPTIONS)})")
        super().reset(seed=seed)
        if options and "reference" in options:
            if isinstance(self.task, TrackingTask6):
                ref = self._reference6(options["reference"])
                self.task = self.task.with_reference(ref, self._action_centre(ref))
            else:
                self.task = self.task.with_reference(make_reference(options["reference"], self.plant))
            self._renderer = None
        # the reference's starting controls (in 2-D the action centre; in 6-DOF the centre is the
        # plant's straight trim, which a reference that starts in a turn does not fly)
        u_start = np.array(self.task.reference.u[0], float)
        varied = self.mass_variation > 0 or self.cg_variation_m > 0
        for draw in range(MAX_VARIATION_DRAWS):
            mass, cg = self._draw_variation()
            try:
                y0, u0 = self.plant.reset(self.task.y_trim, u_start, Variation(mass, cg))
                break
            except (TrimNotConverged, TrimError) as exc:
                # a vehicle that does not trim at the maneuver's start is not flown, as a sample
                # beyond the envelope is not; the nominal vehicle has nothing to redraw
                if not varied or draw == MAX_VARIATION_DRAWS - 1:
                    raise RuntimeError(f"reset: the plant did not trim at the maneuver's start for "
                                       f"{draw + 1} vehicle variation(s), the last mass {mass:.1f} kg and CG "
                                       f"offset {cg:+.4f} m: {exc}") from exc
        self._turbulence.reset(self.np_random)
        self._t, self._step = 0.0, 0
        self._y, self._u = y0.copy(), np.asarray(u0, dtype=float).copy()
        if self.filter_cutoff_hz is not None:
            if self._filter is None:  # designed once (a Butterworth design costs milliseconds)
                self._filter = WindowButterworth(self.filter_cutoff_hz, self.plant.steering_dt_s, self.n_y)
            self._filter.reset(y0)
        self._y_obs = y0.copy()
        self._zi = None
        if self._kernel is not None:  # the compiled step's filter state, in the kernel's layout
            self._task_constants = task_constants(self.task)
            if self._filter is not None:
                self._zi = (self._filter._zi_unit[None, :, :] * y0[:, None, None]).ravel()
        self._history = [y0.copy()]
        self._episode_over = False
        info = {"t_s": 0.0, "y": y0.copy(), "y_filtered": y0.copy(), "u": self._u.copy(), "mass_kg": float(mass),
                "cg_x_offset_m": float(cg), "variation_redraws": draw}
        return self.task.observation(self._t, self._y_obs, self._u), info

    def _draw_variation(self) -> tuple[float, float]:
        """An episode's vehicle: mass (kg) and CG offset (m), Gaussian, truncated at the
        plant's envelope (a sample beyond it is not a vehicle)."""
        lim = self.variation_limits
        mass = self._nominal_mass_kg * (1.0 + float(np.clip(self.mass_variation * self.np_random.standard_normal(),
                                                            -lim.mass_fraction, lim.mass_fraction))) \
            if self.mass_variation > 0 else self._nominal_mass_kg
        cg = float(np.clip(self.cg_variation_m * self.np_random.standard_normal(), -lim.cg_x_offset_m,
                           lim.cg_x_offset_m)) if self.cg_variation_m > 0 else 0.0
        return float(mass), cg

    def step(self, action: NDArray[np.float32]) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        if self._episode_over is None:
            raise ResetNeeded("call reset() before step()")
        if self._episode_over:
            raise ResetNeeded("the episode has ended (terminated or truncated): call reset() before step()")
        if self._kernel is not None:
            return self._fused_step(action)
        task = self.task
        nodes_u, clipped = task.controls(action)
        profile = control_profile(self._u, nodes_u, self.n_substeps)
        wind = self._wind()
        tic = time.perf_counter()
        info: dict[str, Any] = {"action_clipped": clipped}
        try:
            result = self.plant.advance(self._t, profile, wind)
        except SimulationDiverged as exc:
            info.update(termination="plant_diverged", message=str(exc), t_s=self._t)
            self._episode_over = True
            obs = task.observation(self._t, self._y_obs, self._u)
            return obs, -task.termination_penalty(self._t), True, False, info
        plant_ms = 1e3 * (time.perf_counter() - tic)
        y_ref, y_ref_next = task.step_references(result.t_s)  # the window's and the next observation's
        reward, track, rate = task.window_reward(result.t_s, result.y, profile, y_ref)
        self._t, self._step = float(result.t_s[-1]), self._step + 1
        self._y, self._u = result.y[-1].copy(), profile[-1].copy()
        self._y_obs = self._filter(result.y[1:])[-1] if self._filter is not None else self._y.copy()
        self._history.append(self._y.copy())
        # maneuver load factor: the mean over the window's substeps (its start is the
        # previous window's end)
        diagnostics = result.diagnostics
        lf = np.atleast_1d(diagnostics["load_factor"]) if "load_factor" in diagnostics else _NO_LOAD_FACTOR
        reason = task.termination(result.y, y_ref, float((lf[1:] if lf.size > 1 else lf).mean()))
        terminated = reason is not None
        if terminated:
            reward -= task.termination_penalty(self._t)
        truncated = (not terminated) and self._step >= task.n_steps
        self._episode_over = terminated or truncated
        info.update({
            "t_s": self._t, "y": self._y.copy(), "y_filtered": self._y_obs.copy(), "u": self._u.copy(),
            "y_reference": y_ref[-1].copy(), "t_window_s": result.t_s, "y_window": result.y,
            "y_reference_window": y_ref, "u_window": profile, "wind_window_m_s": wind, "tracking_cost": track,
            "rate_cost": rate, "diagnostics": result.diagnostics,
        })
        self.timing = {"plant_ms": plant_ms}
        if self.timing_in_info:
            info["timing"] = dict(self.timing)
        if terminated:
            info["termination"] = reason
        obs = task.observation_from(self._t, self._y_obs, self._u, y_ref_next)
        return obs, float(reward), terminated, truncated, info

    def _fused_step(self, action: NDArray[np.float32]) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        """:meth:`step` as one compiled call (``fast_step=True``; the same checks, episode logic and info)."""
        task, kernel = self.task, self._kernel
        assert kernel is not None
        raw = np.asarray(action)
        if raw.dtype == np.float32 and raw.shape == task.action_shape and np.isfinite(raw).all():
            clipped = bool((np.abs(raw) > 1.0).any())  # what task.controls says of such an action
        else:
            _, clipped = task.controls(action)  # its checks and errors (the kernel clips the controls)
        args, plant = kernel.args, cast(ReducedPlant, self.plant)
        wind = self._wind()
        t_window = self._t + plant._grid
        y_ref, y_ref_next = task.step_references(t_window)
        args["y0"][0], args["u_prev"][0], args["action"][0] = self._y, self._u, raw
        args["wind"][0], args["var"][0], args["t0"][0] = wind, plant._var, self._t
        args["y_ref"][0], args["y_obs_ref"][0], args["task"][0] = y_ref, y_ref_next, self._task_constants
        if self._zi is not None:
            args["zi"][0] = self._zi
        tic = time.perf_counter()
        res = kernel()
        plant_ms = 1e3 * (time.perf_counter() - tic)
        info: dict[str, Any] = {"action_clipped": clipped}
        ys, extra = res["y"][0].copy(), res["extra"][0].copy()
        if not (np.isfinite(ys).all() and np.isfinite(extra).all()):
            info.update(termination="plant_diverged", message=f"reduced plant diverged after t = {self._t:.2f} s",
                        t_s=self._t)
            self._episode_over = True
            obs = task.observation(self._t, self._y_obs, self._u)
            return obs, -task.termination_penalty(self._t), True, False, info
        profile = res["u"][0].copy()
        track, rate = float(res["costs"][0, 0]), float(res["costs"][0, 1])
        reward = -(track + rate)
        self._t, self._step = float(t_window[-1]), self._step + 1
        self._y, self._u = ys[-1].copy(), profile[-1].copy()
        plant._y = self._y.copy()
        self._y_obs = res["y_obs"][0].copy()
        if self._zi is not None:
            self._zi = res["zi"][0].copy()
        self._history.append(self._y.copy())
        lf_mean = float(res["screen"][0, 0])
        reason = task.termination(ys, y_ref, lf_mean) if res["screen"][0, 1] > 0.0 else None
        terminated = reason is not None
        if terminated:
            reward -= task.termination_penalty(self._t)
        truncated = (not terminated) and self._step >= task.n_steps
        self._episode_over = terminated or truncated
        diagnostics = {"load_factor": extra[:, 0], "power_required_W": extra[:, 1], "airspeed_m_s": extra[:, 2]}
        info.update({
            "t_s": self._t, "y": self._y.copy(), "y_filtered": self._y_obs.copy(), "u": self._u.copy(),
            "y_reference": y_ref[-1].copy(), "t_window_s": t_window, "y_window": ys, "y_reference_window": y_ref,
            "u_window": profile, "wind_window_m_s": wind, "tracking_cost": track, "rate_cost": rate,
            "diagnostics": diagnostics,
        })
        self.timing = {"plant_ms": plant_ms}
        if self.timing_in_info:
            info["timing"] = dict(self.timing)
        if terminated:
            info["termination"] = reason
        return res["obs"][0].astype(np.float32), float(reward), terminated, truncated, info

    def _wind(self) -> NDArray[np.float64]:
        """The window's turbulence on the steering grid: (n + 1, 2) in 2-D, (n + 1, 3) in 6-DOF,
        at the window start's ground speed and height (and, in 6-DOF, its horizontal track;
        the heading when hovering)."""
        y, n1 = self._y, self.n_substeps + 1
        if self.dof != 6:
            return self._turbulence.sample(n1, float(np.hypot(y[IVX], y[IVZ])), float(y[IZ]))
        ground = float(np.hypot(y[IVX], y[IVY]))
        track = float(np.arctan2(y[IVY], y[IVX])) if ground > HOVER_TRACK_SPEED_M_S else float(y[IPSI])
        return self._turbulence.sample(n1, float(np.linalg.norm(y[[IVX, IVY, IVZ]])), float(y[IZ]), track)

    def render(self) -> Any:
        """The frame (H, W, 3) uint8 in ``"rgb_array"`` mode, else None. Annotated ``Any``: the
        gymnasium releases we support type ``Env.render`` differently (a ``RenderFrame`` type
        variable in 1.2, a looser alias in 1.4)."""
        if self.render_mode is None:
            return None
        from rotorgym.envs.render import SideViewRenderer, obstacle_wall

        if self._renderer is None:
            if self.dof == 6:
                from rotorgym.envs.render6 import SideAndTopRenderer

                self._renderer = SideAndTopRenderer(self.task.reference)
            else:
                self._renderer = SideViewRenderer(self.task.reference, obstacle_wall(self.task.reference))
        frame = self._renderer.draw(np.asarray(self._history), self._t)
        if self.render_mode == "human":
            self._renderer.show(frame)
            return None
        return frame

    def __getstate__(self) -> dict[str, Any]:
        """Pickling and deep copies: everything but the open render window (redrawn on demand)."""
        state = self.__dict__.copy()
        state["_renderer"] = None
        state["_kernel"] = None  # a loaded library on bound buffers: built again on unpickling
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        if self.fast_step:
            self._kernel = self._compiled_step()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
