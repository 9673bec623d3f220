"""Stable-Baselines3 on the native batched env: an SB3 ``VecEnv`` over :class:`RotorManeuverVectorEnv`.

SB3 algorithms take a :class:`stable_baselines3.common.vec_env.VecEnv`, whose contract differs
from Gymnasium's ``VectorEnv`` in three ways this adapter bridges:

* an env that ends is reset in the same step: the returned observation starts its next
  episode and ``infos[i]["terminal_observation"]`` holds the last one, so the adapter runs
  the vector env with ``autoreset_mode=SAME_STEP`` (Gymnasium's ``info["final_obs"]``);
* ``dones = terminated | truncated``, with ``infos[i]["TimeLimit.truncated"]`` set when
  the episode was cut at the maneuver's end (SB3 bootstraps the value there);
* infos are a list of one dict per env; rewards are float32.

The adapter takes one batch or several (e.g. one per synthetic plant, for domain
randomization over plants), each possibly wrapped (:class:`rotorgym.envs.wrappers.ResidualVectorAction`,
:class:`rotorgym.envs.wrappers.CappedVectorWindowCost`); their envs are numbered batch after
batch. Seeds given with ``seed()`` apply at the next ``reset()`` (env i gets ``seed + i``), as in SB3's
own vector envs. Wrap it in :class:`stable_baselines3.common.vec_env.VecMonitor` for
episode statistics::

    from rotorgym.baselines.vec_adapter import RotorSB3VecEnv
    venv = VecMonitor(RotorSB3VecEnv.make(64, plant="reduced", turbulence={"sigma_w_m_s": 0.5}))
    PPO("MlpPolicy", venv).learn(1_000_000)
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvObs, VecEnvStepReturn

from rotorgym.envs.vector import RotorManeuverVectorEnv


def _batch(venv: Any) -> RotorManeuverVectorEnv:
    """The native batch under ``venv`` (a RotorManeuverVectorEnv, possibly wrapped), checked."""
    base = getattr(venv, "unwrapped", venv)
    if not isinstance(base, RotorManeuverVectorEnv):
        raise TypeError(f"venvs must be RotorManeuverVectorEnvs (possibly wrapped), got {type(base).__name__}")
    if base.metadata["autoreset_mode"] != AutoresetMode.SAME_STEP:
        raise ValueError("venvs must reset in the same step (autoreset_mode=SAME_STEP), as SB3 expects")
    return base


class RotorSB3VecEnv(VecEnv):
    """SB3 ``VecEnv`` over one or more native batches (module docstring), end to end.

    Parameters
    ----------
    venvs : a :class:`rotorgym.envs.vector.RotorManeuverVectorEnv` with
        ``autoreset_mode=SAME_STEP``, possibly wrapped (e.g. in
        :class:`rotorgym.envs.wrappers.ResidualVectorAction`), or a sequence of them with the
        same single spaces: e.g. one batch per plant, for domain randomization over plants
        (:meth:`make` builds one). Their envs are numbered batch after batch.
    """

    def __init__(self, venvs: Any) -> None:
        self.venvs: list[Any] = list(venvs) if isinstance(venvs, (list, tuple)) else [venvs]
        if not self.venvs:
            raise ValueError("venvs must hold at least one vector env")
        batches = [_batch(v) for v in self.venvs]
        first = self.venvs[0]
        for v in self.venvs[1:]:
            if v.single_observation_space != first.single_observation_space or \
                    v.single_action_space != first.single_action_space:
                raise ValueError("venvs must share their single observation and action spaces")
        self._sizes = [b.num_envs for b in batches]
        self._starts = np.cumsum([0, *self._sizes])
        super().__init__(int(self._starts[-1]), first.single_observation_space, first.single_action_space)
        self._actions: np.ndarray | None = None

    @property
    def venv(self) -> Any:
        """The one vector env (a single-batch adapter)."""
        if len(self.venvs) != 1:
            raise AttributeError("this adapter holds several batches: read .venvs")
        return self.venvs[0]

    @classmethod
    def make(cls, num_envs: int, **kwargs: Any) -> RotorSB3VecEnv:
        """The adapter over a new vector env of ``num_envs`` envs (``kwargs``: its arguments)."""
        return cls(RotorManeuverVectorEnv(num_envs, autoreset_mode=AutoresetMode.SAME_STEP, **kwargs))

    def reset(self) -> VecEnvObs:
        seeds = list(self._seeds)
        obs, self.reset_infos = [], []
        for venv, a, b in zip(self.venvs, self._starts[:-1], self._starts[1:]):
            o, info = venv.reset(seed=seeds[a:b])
            obs.append(o)
            self.reset_infos += [{key: info[key][i] for key in ("mass_kg", "cg_x_offset_m")} for i in range(b - a)]
        self._reset_seeds()
        self._reset_options()
        return np.concatenate(obs)

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self) -> VecEnvStepReturn:
        if self._actions is None:
            raise RuntimeError("step_async() must come before step_wait()")
        actions, self._actions = self._actions, None
        obs, rewards, dones, infos = [], [], [], []
        for venv, a, b in zip(self.venvs, self._starts[:-1], self._starts[1:]):
            o, r, d, i = self._step_one(venv, actions[a:b])
            obs.append(o)
            rewards.append(r)
            dones.append(d)
            infos += i
        return np.concatenate(obs), np.concatenate(rewards), np.concatenate(dones), infos

    @staticmethod
    def _step_one(venv: Any, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        obs, rewards, terminated, truncated, info = venv.step(actions)
        dones = terminated | truncated
        infos: list[dict[str, Any]] = []
        for i in range(len(dones)):
            item = {key: info[key][i] for key in ("t_s", "tracking_cost", "rate_cost", "action_clipped")
                    if info[f"_{key}"][i]}
            item["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            if dones[i]:
                item["terminal_observation"] = info["final_obs"][i]
                if info.get("_termination") is not None and info["_termination"][i]:
                    item["termination"] = info["termination"][i]
            infos.append(item)
        return obs, np.asarray(rewards).astype(np.float32), dones, infos

    def close(self) -> None:
        for venv in self.venvs:
            venv.close()

    def _venv_of(self, index: int) -> Any:
        return self.venvs[int(np.searchsorted(self._starts, index, side="right")) - 1]

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """Each env's batch's attribute (the envs of a batch share their task and plant)."""
        return [getattr(self._venv_of(i), attr_name) for i in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        raise AttributeError("the envs of a RotorManeuverVectorEnv share one object: set attributes on adapter.venvs")

    def env_method(self, method_name: str, *method_args: Any, indices: VecEnvIndices = None,
                   **method_kwargs: Any) -> list[Any]:
        raise AttributeError("the envs of a RotorManeuverVectorEnv are not separate objects: call adapter.venvs")

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [None for _ in range(self.num_envs)]
