"""The adaptive MPC agent: tracking MPC on the reduced model plus on-line adaptation.

Each steering window (paper, Figs. 4-5): :meth:`AdaptiveMPCAgent.controls` solves the tracking
problem from the plant outputs and returns the controls at the nodes inside the window (the
env's ``action_mode="profile"``); after the plant has flown the window,
:meth:`AdaptiveMPCAgent.observe_window` adapts the networks on the window's outputs. The
weights carry across windows, episodes and passes.

The agent takes plant outputs as arguments and never imports the environment or the plant.
As an :class:`rotorgym.interfaces.Agent` it reads the task (the reference and the action
encoding) and the physical state of each window start from the episode runner instead of
decoding observations.

:class:`MPCAgentConfig` holds the agent's defaults, and :func:`build_mpc_agent` is the one
place the agent is built from them. The defaults are those of closed-loop learning:

* the networks do not take the controls as inputs (:data:`CLOSED_LOOP_DEFECT`), so that
  learning in closed loop cannot bias the model's control derivatives through the feedback's
  correlation of controls and states; a fourth network learns the rotor-speed equation's
  defect (not in the paper), which on the comprehensive plant (engine lag, the windmilling
  rotor of a power-off descent) is as large as the other three;
* the recursive least squares keep a memory of about 500 adaptation nodes, 50 s
  (:data:`CLOSED_LOOP_ADAPTATION`), so that the learning does not chase gusts in turbulence.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rotorgym.checks import check_array
from rotorgym.interfaces import FlownWindow, Reference, StepState, TaskView
from rotorgym.mpc.horizon import reference_on_horizon
from rotorgym.mpc.tracker import Tracker, TrackerConfig, TrackingSolution
from rotorgym.mpc.transcription import Model
from rotorgym.reduced.adaptation import AdaptationConfig, AdaptationReport, OnlineAdapter
from rotorgym.reduced.conventions import N_U
from rotorgym.reduced.defect import DefectConfig
from rotorgym.reduced.model import ReducedModel

CLOSED_LOOP_DEFECT = DefectConfig(include_controls=False, rotor_speed=True)
CLOSED_LOOP_ADAPTATION = AdaptationConfig(forgetting_factor=0.998)
FEEDBACK_SOURCES = ("filtered", "raw")


@dataclass(frozen=True)
class MPCAgentConfig:
    """Settings of the built-in MPC agent, with the defaults every caller uses.

    Attributes
    ----------
    tracker : the tracking MPC (default: real-time iteration, compiled derivatives, one thread:
        two threads measured no faster in the closed loop, :class:`rotorgym.mpc.tracker.TrackerConfig`).
    adaptation : the on-line learning; None flies the reference model alone (reference-only MPC).
    defect : architecture of the neural defect.
    profile_nodes : controls returned per window (the env's ``profile_nodes``).
    feedback : which plant outputs start each MPC solve: ``"filtered"`` (the low-pass-filtered
        outputs the env's observation encodes, what an RL agent sees) or ``"raw"`` (the
        outputs at the window end, the paper's ``y(T0) = h(x(T0))``; the MMSA's choice).
    """

    tracker: TrackerConfig = field(default_factory=lambda: TrackerConfig(real_time_iteration=True, compiled=True))
    adaptation: AdaptationConfig | None = field(default_factory=lambda: CLOSED_LOOP_ADAPTATION)
    defect: DefectConfig = field(default_factory=lambda: CLOSED_LOOP_DEFECT)
    profile_nodes: int = 2
    feedback: str = "filtered"

    def __post_init__(self) -> None:
        if not isinstance(self.profile_nodes, int) or self.profile_nodes < 1:
            raise ValueError(f"profile_nodes must be a positive integer, got {self.profile_nodes!r}")
        if self.feedback not in FEEDBACK_SOURCES:
            raise ValueError(f"feedback must be one of {FEEDBACK_SOURCES}, got {self.feedback!r}")

    def env_kwargs(self) -> dict[str, Any]:
        """The env's action settings this agent needs (``gym.make(..., **config.env_kwargs())``)."""
        return {"action_mode": "profile", "profile_nodes": self.profile_nodes}


@dataclass
class AgentStep:
    """What one call of :meth:`AdaptiveMPCAgent.controls` decided."""

    t_s: float
    nodes_u: NDArray[np.float64]
    solution: TrackingSolution


class AdaptiveMPCAgent:
    """Adaptive (or, with ``adaptation=None``, reference-only) tracking MPC.

    Parameters
    ----------
    model : the reduced model, longitudinal (7 states) or six-degree-of-freedom
        (:class:`~rotorgym.reduced.model6.ReducedModel6`, 13 states); its networks are adapted.
    reference : the reference to track; its first row (a trim) centres the tracker's scaling.
    steering_dt_s : the plant's output grid (s), for the adaptation filter.
    window_s : steering window (s); profile_nodes : controls returned per window (K).
    tracker : tracker settings; adaptation : adaptation settings, or None (fixed weights).
    p : initial weights (default ``model.p0``: the reference model).
    feedback : see :class:`MPCAgentConfig`.
    """

    def __init__(self, model: Model, reference: Reference, steering_dt_s: float, window_s: float = 0.2,
                 profile_nodes: int = 2, tracker: TrackerConfig | None = None,
                 adaptation: AdaptationConfig | None = None, p: ArrayLike | None = None,
                 feedback: str = "filtered") -> None:
        if feedback not in FEEDBACK_SOURCES:
            raise ValueError(f"feedback must be one of {FEEDBACK_SOURCES}, got {feedback!r}")
        self.model, self.window_s, self.profile_nodes = model, float(window_s), int(profile_nodes)
        self.feedback = feedback
        self.tracker_config = tracker or TrackerConfig()
        intervals = self.window_s / self.tracker_config.dt_s
        if abs(intervals - round(intervals)) > 1e-9:
            raise ValueError("window_s must be an integer number of tracking intervals")
        self._shift = int(round(intervals))
        self.reference = reference
        self.tracker = Tracker(model, reference.y[0], reference.u[0], self.tracker_config)
        self.adaptive = adaptation is not None
        self.adapter = OnlineAdapter(model, steering_dt_s, window_s, adaptation or AdaptationConfig(), p)
        self.history: list[AgentStep] = []
        self.reports: list[AdaptationReport] = []  # the episode's adaptation reports (cleared by reset)
        self._task: TaskView | None = None

    @property
    def p(self) -> NDArray[np.float64]:
        """Current network weights p* (n_p,)."""
        return self.adapter.p

    def set_reference(self, reference: Reference) -> None:
        """Track a new reference (e.g. after re-planning); weights are kept."""
        self.reference = reference
        self.tracker.reset()

    def reset(self, y0: ArrayLike, u0: ArrayLike, t0_s: float = 0.0) -> None:
        """Start an episode at outputs ``y0`` with applied controls ``u0``; weights are kept."""
        self.tracker.reset()
        self.adapter.reset(check_array(y0, "y0", (self.model.n_y,)), check_array(u0, "u0", (N_U,)), t0_s)
        self.history = []
        self.reports = []

    def controls(self, t_s: float, y: ArrayLike, u_prev: ArrayLike) -> NDArray[np.float64]:
        """Controls (K, 5) at ``t_s + (k + 1) window / K`` from the MPC solution started at
        outputs ``y`` (n_y,) with the last applied control ``u_prev`` (5,)."""
        y = check_array(y, "y", (self.model.n_y,))
        u_prev = check_array(u_prev, "u_prev", (N_U,))
        y_ref = reference_on_horizon(self.reference, t_s + self.tracker.times_s)
        sol = self.tracker.solve(y, u_prev, y_ref, self.adapter.p, shift_intervals=self._shift)
        t_nodes = self.window_s * np.arange(1, self.profile_nodes + 1) / self.profile_nodes
        nodes = sol.controls_at(t_nodes)
        self.history.append(AgentStep(float(t_s), nodes, sol))
        return nodes

    def observe_window(self, t_s: ArrayLike, y: ArrayLike, u: ArrayLike) -> AdaptationReport | None:
        """Adapt on the window just flown (plant outputs and applied controls on its grid)."""
        if not self.adaptive:
            return None
        report = self.adapter.update(t_s, y, u)
        self.reports.append(report)
        return report

    # ------------------------------------------------------------------ the runner's Agent interface
    def begin_episode(self, task: TaskView, start: StepState) -> None:
        """Track the task's reference from the plant's first outputs; the weights are kept."""
        if task.action_nodes != self.profile_nodes:
            raise ValueError(f"task: the MPC agent returns controls at {self.profile_nodes} nodes per window; "
                             f"the task's actions hold {task.action_nodes} (use the env's "
                             f"action_mode='profile', profile_nodes={self.profile_nodes})")
        if task.reference is not self.reference:
            self.set_reference(task.reference)
        self._task = task
        self.reset(start.y, start.u, start.t_s)

    def act(self, observation: NDArray[np.float32], state: StepState) -> NDArray[np.float32]:
        """The normalized action of the MPC's controls for the window starting at ``state``."""
        if self._task is None:
            raise RuntimeError("call begin_episode() before act()")
        y = state.y if self.feedback == "raw" or state.y_filtered is None else state.y_filtered
        return self._task.encode_action(self.controls(state.t_s, y, state.u))

    def end_window(self, window: FlownWindow) -> None:
        """Adapt on the flown window."""
        self.observe_window(window.t_s, window.y, window.u)


def build_mpc_agent(reference: Reference, steering_dt_s: float, config: MPCAgentConfig | None = None,
                    model: Model | None = None, window_s: float = 0.2) -> AdaptiveMPCAgent:
    """The built-in MPC agent with ``config``'s settings (default :class:`MPCAgentConfig`).

    Parameters
    ----------
    reference : the first reference to track (its trim centres the tracker's scaling).
    steering_dt_s : the plant's steering grid (s).
    config : the agent's settings.
    model : the reduced model to fly (default ``ReducedModel(defect=config.defect)``, the paper's
        reference model; for 3-D maneuvers ``ReducedModel6(defect=config.defect)``); its defect
        architecture must be ``config.defect``'s.
    window_s : steering window (s).
    """
    cfg = config or MPCAgentConfig()
    model = model if model is not None else ReducedModel(defect=cfg.defect)
    return AdaptiveMPCAgent(model, reference, steering_dt_s, window_s=window_s, profile_nodes=cfg.profile_nodes,
                            tracker=cfg.tracker, adaptation=cfg.adaptation, feedback=cfg.feedback)
