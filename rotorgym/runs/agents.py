"""Agents the episode runner flies, and the one place they are built by name.

Simple agents: :class:`TrimAgent` (the episode's trim controls), :class:`RandomAgent`,
:class:`PlannedControlsAgent` (the reference's planned controls open loop); :class:`PolicyAgent`
adapts anything with Stable-Baselines3's ``predict(obs, state, episode_start, deterministic)``
(a trained policy), and :class:`ResidualPolicyAgent` one trained on residual actions
(:class:`rotorgym.envs.wrappers.ResidualAction`: its actions correct the planned controls).
The adaptive MPC is :class:`rotorgym.mpc.agent.AdaptiveMPCAgent`.
:func:`make_agent` builds any of them by the names ``rotorgym evaluate`` and the benchmarks use,
and :func:`env_kwargs_for` gives the env settings a named agent needs.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from rotorgym.envs.wrappers import planned_controls, residual_to_action
from rotorgym.interfaces import Agent, FlownWindow, StepState, TaskView
from rotorgym.mpc.agent import MPCAgentConfig, build_mpc_agent

AGENT_NAMES = ("mpc", "mpc-reference-only", "trim", "random", "planned")


class _OpenLoopAgent:
    """Base of agents that need only the task: they keep it and learn nothing."""

    task: TaskView | None = None

    def begin_episode(self, task: TaskView, start: StepState) -> None:
        self.task = task

    def end_window(self, window: FlownWindow) -> None:
        return None

    def _task(self) -> TaskView:
        if self.task is None:
            raise RuntimeError("call begin_episode() before act()")
        return self.task


class TrimAgent(_OpenLoopAgent):
    """Holds the episode's trim controls (action zero)."""

    def act(self, observation: NDArray[np.float32], state: StepState) -> NDArray[np.float32]:
        return np.zeros(self._task().action_shape, dtype=np.float32)


class RandomAgent(_OpenLoopAgent):
    """Uniform random actions in [-scale, scale] from a generator seeded once."""

    def __init__(self, seed: int = 0, scale: float = 1.0) -> None:
        if not 0.0 <= scale <= 1.0:
            raise ValueError(f"scale must be within [0, 1], got {scale!r}")
        self.rng, self.scale = np.random.default_rng(seed), float(scale)

    def act(self, observation: NDArray[np.float32], state: StepState) -> NDArray[np.float32]:
        return self.rng.uniform(-self.scale, self.scale, self._task().action_shape).astype(np.float32)


class PlannedControlsAgent(_OpenLoopAgent):
    """Flies the reference's planned controls open loop: ``u*(t)`` at the window's action nodes
    (the window end in hold mode, K nodes per window in profile mode)."""

    def act(self, observation: NDArray[np.float32], state: StepState) -> NDArray[np.float32]:
        task = self._task()
        return task.encode_action(planned_controls(task, state.t_s))


class PolicyAgent:
    """A policy with SB3's ``predict`` interface (e.g. a trained PPO) as a runner agent.

    Parameters
    ----------
    policy : object with ``predict(observation, state=None, episode_start=None, deterministic=True)``.
    deterministic : act with the policy's mode instead of sampling.
    """

    def __init__(self, policy: Any, deterministic: bool = True) -> None:
        if not callable(getattr(policy, "predict", None)):
            raise TypeError("policy must have a predict(observation, ...) method")
        self.policy, self.deterministic = policy, bool(deterministic)
        self._state: Any = None
        self._start = True

    def begin_episode(self, task: TaskView, start: StepState) -> None:
        self._state, self._start = None, True

    def act(self, observation: NDArray[np.float32], state: StepState) -> NDArray[np.float32]:
        action, self._state = self.policy.predict(observation, state=self._state,
                                                  episode_start=np.array([self._start]),
                                                  deterministic=self.deterministic)
        self._start = False
        return np.asarray(action, dtype=np.float32)

    def end_window(self, window: FlownWindow) -> None:
        return None


class ResidualPolicyAgent(PolicyAgent):
    """A policy trained on residual actions (:class:`rotorgym.envs.wrappers.ResidualAction`)
    flying the unwrapped env: its action at the window starting at ``state.t_s`` is added to
    the planned controls there, by the wrapper's own arithmetic
    (:func:`rotorgym.envs.wrappers.residual_to_action`), so it acts exactly as in training."""

    _residual_task: TaskView | None = None

    def begin_episode(self, task: TaskView, start: StepState) -> None:
        super().begin_episode(task, start)
        self._residual_task = task

    def act(self, observation: NDArray[np.float32], state: StepState) -> NDArray[np.float32]:
        if self._residual_task is None:
            raise RuntimeError("call begin_episode() before act()")
        return residual_to_action(self._residual_task, state.t_s, super().act(observation, state))


def env_kwargs_for(agent: str) -> dict[str, Any]:
    """The env settings the named agent needs (the MPC flies ``action_mode="profile"``)."""
    return MPCAgentConfig().env_kwargs() if agent in ("mpc", "mpc-reference-only") else {}


def make_agent(name: str, env: gym.Env, seed: int = 0, compiled: bool = True) -> Agent:
    """The agent called ``name`` for ``env``.

    Parameters
    ----------
    name : "mpc" (the adaptive MPC, the paper's), "mpc-reference-only", "trim", "random" or
        "planned" (a policy trained by ``rotorgym train``: :func:`rotorgym.baselines.train.load_agent`).
    env : the env it will fly (the MPC reads its reference and plant's steering grid).
    seed : seed of the random agent.
    compiled : compile the MPC's derivative code (disk-cached).

    Raises
    ------
    ValueError : an unknown name.
    """
    if name in ("mpc", "mpc-reference-only"):
        unwrapped: Any = env.unwrapped
        base = MPCAgentConfig()
        # the env's weights: the MPC minimizes the cost the env rewards (RL and MPC optimize the same thing)
        config = replace(base, tracker=replace(base.tracker, compiled=compiled, weights=unwrapped.task.weights),
                         adaptation=base.adaptation if name == "mpc" else None)
        if unwrapped.task.action_nodes != config.profile_nodes:
            raise ValueError(f"env: the MPC agent needs {config.env_kwargs()}, the env's actions hold "
                             f"{unwrapped.task.action_nodes} control nodes")
        return build_mpc_agent(unwrapped.task.reference, unwrapped.plant.steering_dt_s, config)
    if name == "trim":
        return TrimAgent()
    if name == "random":
        return RandomAgent(seed=seed)
    if name == "planned":
        return PlannedControlsAgent()
    raise ValueError(f"agent must be one of {AGENT_NAMES}, got {name!r} (a trained policy: "
                     f"rotorgym.baselines.train.load_agent)")
