"""Wrappers of RotorManeuver-v0 for learning agents: residual actions and a capped training reward.

:class:`ResidualAction` makes a policy's action a *correction* of the reference's planned
controls: the env flies ``u*(t)`` at the window's action nodes (the feed-forward that
:class:`rotorgym.runs.agents.PlannedControlsAgent` flies open loop) plus the policy's action
times :data:`RESIDUAL_HALF_RANGE`. A zero action is the planned controls open loop exactly. The
registered env is unchanged: the wrapper uses only the task's public view
(:class:`rotorgym.interfaces.TaskView`: ``reference``, ``action_nodes``, ``window_s`` and
``encode_action``), so the MPC and the other agents fly the same env unwrapped.

Why a residual: the planned controls already fly the maneuver's large, fast control moves
(collective from -2 to +16 deg, longitudinal cyclic over 19 deg in obstacle avoidance); what
is missing is feedback. A policy that must produce the whole control from scratch spends its
training learning the maneuver and crashes the unstable vehicle while exploring; one that
corrects a feed-forward starts near a flyable trajectory and explores with small control
changes.

Why these half ranges: they are what a tracking correction needs, measured on the benchmark's
episode (comprehensive plant, obstacle avoidance, turbulence sigma_w = 0.5 m/s, seed 100):
the adaptive MPC's applied controls differed from ``u*(t)`` by (95th percentile) 4.2 deg
collective, 7.8 deg longitudinal cyclic, 0.65 deg lateral cyclic (a constant: the plant's own
trim) and 0.54 MW power; the comprehensive plant's trim alone needs about 2 deg more
collective than the reduced model's (the model defect). The half ranges round those up
(5, 8, 2 deg and 0.6 MW) so that a saturated correction still reaches what the MPC used.
Tail collective differed by up to 12.7 deg (mean -5.3 deg), but in the longitudinal model it
only loads the rotor's torque, which the power channel corrects as well, so it gets 6 deg
rather than the full 15 deg of the env's box, which would make exploration in it as wild as
in the unwrapped env. The sum is clipped to the env's action box (and the env clips to the
vehicle's control limits).

:class:`CappedWindowCost` is for training only: it caps each window's tracking and rate cost
at what a window of termination penalty costs (``termination_penalty_per_s x window_s``), so
that staying in the air is never worse than crashing. Without it, a vehicle drifting off the
plan costs more per window (quadratic errors: 15-60 per window before the limit, measured
with the planned controls open loop in turbulence) than the penalty of 10 per window left,
and PPO learned to end its episodes sooner (episode length fell from 24 to 16 windows in
the first 50 k steps while the return rose). Evaluation keeps the env's own reward.
"""

from __future__ import annotations

from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import ArrayLike, NDArray

from rotorgym.interfaces import TaskView

# Half range of the residual action (physical units: rad, rad, rad, rad, W) around u*(t):
# +-5 deg collective, +-6 deg tail collective, +-2 deg lateral, +-8 deg longitudinal cyclic,
# +-0.6 MW power (module docstring: why).
RESIDUAL_HALF_RANGE = np.array([np.radians(5.0), np.radians(6.0), np.radians(2.0), np.radians(8.0), 0.6e6])
N_CONTROLS = 5


def planned_controls(task: TaskView, t_s: float) -> NDArray[np.float64]:
    """``u*(t)`` (K, 5) at the action nodes of the window that starts at ``t_s`` (the window
    end in hold mode; K nodes per window in profile mode)."""
    k = task.action_nodes
    t_nodes = t_s + task.window_s * np.arange(1, k + 1) / k
    return np.asarray(task.reference.u_at(t_nodes), dtype=float).reshape(k, N_CONTROLS)


def residual_to_action(task: TaskView, t_s: float, residual: ArrayLike) -> NDArray[np.float32]:
    """The env's action for the residual action ``residual`` (``task.action_shape``, in [-1, 1])
    in the window that starts at ``t_s``: ``encode_action(u*(nodes) + residual x RESIDUAL_HALF_RANGE)``.

    Raises
    ------
    ValueError : ``residual`` of another shape than the task's actions, or not finite.
    """
    r = np.asarray(residual, dtype=float)
    if r.shape != tuple(task.action_shape):
        raise ValueError(f"residual must have shape {tuple(task.action_shape)}, got {r.shape}")
    if not np.isfinite(r).all():
        raise ValueError("residual contains NaN or infinite values")
    return _encode_residual(task, planned_controls(task, t_s), r)


def _encode_residual(task: TaskView, planned: NDArray[np.float64], r: NDArray[np.float64]) -> NDArray[np.float32]:
    """``encode_action(planned + r x RESIDUAL_HALF_RANGE)`` for planned controls (K, 5)."""
    # the residual box is [-1, 1] like the env's; a zero residual adds exactly 0.0, so the
    # action is the planned controls' encoding bit for bit
    return task.encode_action(planned + np.clip(r.reshape(-1, N_CONTROLS), -1.0, 1.0) * RESIDUAL_HALF_RANGE)


def capped_reward(reward: Any, window_cost: Any, cap: float) -> Any:
    """The reward with its window cost capped at ``cap`` and any termination penalty kept:
    ``reward = -window_cost - penalty`` becomes ``-min(window_cost, cap) - penalty``
    (scalars or arrays of the same shape)."""
    return reward + window_cost - np.minimum(window_cost, cap)


def _window_cost_cap(env: Any) -> float:
    """One window of termination penalty (the cap), from ``env``'s task (a RotorManeuver-v0)."""
    task = getattr(env.unwrapped, "task", None)
    if task is None or not hasattr(task, "termination_penalty_per_s"):
        raise TypeError(f"env: the capped window cost needs a RotorManeuver-v0, got {type(env.unwrapped).__name__}")
    return float(task.termination_penalty_per_s) * float(task.window_s)


class CappedWindowCost(gym.Wrapper[NDArray[np.float32], NDArray[np.float32], NDArray[np.float32],
                                   NDArray[np.float32]]):
    """RotorManeuver-v0 whose window cost (``info["tracking_cost"] + info["rate_cost"]``) is
    capped at ``termination_penalty_per_s x window_s`` (module docstring); the termination
    penalty is kept as it is. ``info["uncapped_reward"]`` has the env's reward.

    Parameters
    ----------
    env : a RotorManeuver-v0 (possibly wrapped) whose unwrapped env has a ``task`` with
        ``termination_penalty_per_s`` and ``window_s``.
    """

    def __init__(self, env: gym.Env[NDArray[np.float32], NDArray[np.float32]]) -> None:
        super().__init__(env)
        self.cap = _window_cost_cap(env)

    def step(self, action: NDArray[np.float32]
             ) -> tuple[NDArray[np.float32], SupportsFloat, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        if "tracking_cost" not in info:  # a diverged plant: the reward is the penalty alone
            return obs, reward, terminated, truncated, info
        cost = float(info["tracking_cost"]) + float(info["rate_cost"])
        info["uncapped_reward"] = float(reward)
        return obs, float(capped_reward(float(reward), cost, self.cap)), terminated, truncated, info


class ResidualAction(gym.ActionWrapper[NDArray[np.float32], NDArray[np.float32], NDArray[np.float32]]):
    """RotorManeuver-v0 with residual actions (module docstring).

    The action space is the env's box ([-1, 1], ``(5 K,)``), now meaning a correction of the
    planned controls in units of :data:`RESIDUAL_HALF_RANGE`. The window's start time is the
    env's ``info["t_s"]`` (0 after ``reset``), kept from the last ``reset`` or ``step``.

    Parameters
    ----------
    env : a RotorManeuver-v0 (possibly wrapped) whose unwrapped env has a ``task``
        (:class:`rotorgym.interfaces.TaskView`).
    """

    def __init__(self, env: gym.Env[NDArray[np.float32], NDArray[np.float32]]) -> None:
        super().__init__(env)
        if not hasattr(env.unwrapped, "task"):
            raise TypeError(f"env: ResidualAction needs a RotorManeuver-v0 (an env with a task), "
                            f"got {type(env.unwrapped).__name__}")
        space = env.action_space
        if not isinstance(space, spaces.Box):
            raise TypeError(f"env: its action space must be a Box, got {type(space).__name__}")
        self.action_space = spaces.Box(-1.0, 1.0, shape=space.shape, dtype=np.float32)
        self._t_s = 0.0

    @property
    def task(self) -> TaskView:
        """The unwrapped env's task (its reference changes with ``reset(options=...)``)."""
        task: TaskView = self.env.unwrapped.task  # type: ignore[attr-defined]
        return task

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        obs, info = self.env.reset(seed=seed, options=options)
        self._t_s = float(info.get("t_s", 0.0))
        return obs, info

    def step(self, action: NDArray[np.float32]
             ) -> tuple[NDArray[np.float32], SupportsFloat, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(self.action(action))
        self._t_s = float(info.get("t_s", self._t_s))
        return obs, reward, terminated, truncated, info

    def action(self, action: NDArray[np.float32]) -> NDArray[np.float32]:
        """The env's action for the residual ``action`` in the current window."""
        return residual_to_action(self.task, self._t_s, action)


class ResidualVectorAction(gym.vector.VectorActionWrapper):
    """The native batch (:class:`rotorgym.envs.vector.RotorManeuverVectorEnv`) with residual
    actions: env ``i``'s action ``(5 K,)`` corrects the planned controls at its own window
    start (``state["t_s"][i]``), exactly as :class:`ResidualAction` does for one env, so env ``i``
    flies the bits of the single wrapped env (the same reference lookup and encoding per env).

    Parameters
    ----------
    env : a RotorManeuverVectorEnv (possibly wrapped): its unwrapped env has ``task`` and ``state``.
    """

    def __init__(self, env: gym.vector.VectorEnv) -> None:
        super().__init__(env)
        base = env.unwrapped
        if not hasattr(base, "task") or not hasattr(base, "state"):
            raise TypeError(f"env: ResidualVectorAction needs the native RotorManeuver-v0 batch, "
                            f"got {type(base).__name__}")
        self.single_action_space = spaces.Box(-1.0, 1.0, shape=env.single_action_space.shape, dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, shape=env.action_space.shape, dtype=np.float32)
        # u*(nodes) by window start: every env flies the same window grid, so a few dozen
        # starts recur in every episode (the same numbers as planned_controls each time)
        self._planned: dict[float, NDArray[np.float64]] = {}

    def actions(self, actions: Any) -> Any:
        """The batch's actions (N, 5 K) float32 for the residuals ``actions`` (N, 5 K) in [-1, 1].
        Annotated ``Any``: gymnasium 1.2 and 1.4 type ``VectorActionWrapper.actions`` differently."""
        r = np.asarray(actions, dtype=float)
        if r.shape != tuple(self.action_space.shape or ()):
            raise ValueError(f"actions must have shape {self.action_space.shape}, got {r.shape}")
        if not np.isfinite(r).all():
            raise ValueError("actions contain NaN or infinite values")
        base: Any = self.env.unwrapped
        task: TaskView = base.task
        out = np.empty(r.shape, np.float32)
        for i, t in enumerate(base.state["t_s"]):
            t = float(t)
            if t not in self._planned:
                self._planned[t] = planned_controls(task, t)
            out[i] = _encode_residual(task, self._planned[t], r[i])
        return out


class CappedVectorWindowCost(gym.vector.VectorWrapper):
    """The native batch (:class:`rotorgym.envs.vector.RotorManeuverVectorEnv`, possibly wrapped)
    with :class:`CappedWindowCost`'s reward per env: env ``i`` gets the reward the single capped
    env would. An env that did not fly this step (a diverged plant, or a ``NEXT_STEP`` reset)
    keeps its reward. ``info["uncapped_reward"]`` has the env's rewards.
    """

    def __init__(self, env: gym.vector.VectorEnv) -> None:
        super().__init__(env)
        self.cap = _window_cost_cap(env)

    def step(self, actions: Any) -> tuple[Any, Any, Any, Any, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(actions)
        flew = np.asarray(info["_tracking_cost"], dtype=bool)
        cost = np.where(flew, info["tracking_cost"] + info["rate_cost"], 0.0)
        info["uncapped_reward"], info["_uncapped_reward"] = np.asarray(reward).copy(), np.ones_like(flew)
        return obs, np.where(flew, capped_reward(reward, cost, self.cap), reward), terminated, truncated, info
