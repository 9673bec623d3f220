"""Stable-Baselines3 on the native batched env: an SB3 ``VecEnv`` over :class:`RotorManeuverVectorEnv`.

SB3 algorithms take a :class:`stable_baselines3.common.vec_env.VecEnv`, whose contract differs
from Gymnasium's ``VectorEnv`` in three ways this adapter bridges:

* an env that ends is reset in the same step: the returned observation starts its next
  episode and ``infos[i]["terminal_observation"]`` holds the last one, so the adapter runs
  the vector env with ``autoreset_mode=SAME_STEP`` (Gymnasium's ``info["final_obs"]``);
* ``dones = terminated | truncated``, with ``infos[i]["TimeLimit.truncated"]`` set when
  the episode was cut at the maneuver's end (SB3 bootstraps the value there);
* infos are a list of one dict per env; rewards are float32.

Seeds given with ``seed()`` apply at the next ``reset()`` (env i gets ``seed + i``), as in SB3's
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


class RotorSB3VecEnv(VecEnv):
    """SB3 ``VecEnv`` over a :class:`rotorgym.envs.vector.RotorManeuverVectorEnv` (module docstring).

    Parameters
    ----------
    venv : the vector env, with ``autoreset_mode=SAME_STEP`` (:meth:`make` builds one).
    """

    def __init__(self, venv: RotorManeuverVectorEnv) -> None:
        if not isinstance(venv, RotorManeuverVectorEnv):
            raise TypeError(f"venv must be a RotorManeuverVectorEnv, got {type(venv).__name__}")
        if venv.metadata["autoreset_mode"] != AutoresetMode.SAME_STEP:
            raise ValueError("venv must reset in the same step (autoreset_mode=SAME_STEP), as SB3 expects")
        self.venv = venv
        super().__init__(venv.num_envs, venv.single_observation_space, venv.single_action_space)
        self._actions: np.ndarray | None = None

    @classmethod
    def make(cls, num_envs: int, **kwargs: Any) -> RotorSB3VecEnv:
        """The adapter over a new vector env of ``num_envs`` envs (``kwargs``: its arguments)."""
        return cls(RotorManeuverVectorEnv(num_envs, autoreset_mode=AutoresetMode.SAME_STEP, **kwargs))

    def reset(self) -> VecEnvObs:
        obs, info = self.venv.reset(seed=list(self._seeds))
        self.reset_infos = [{key: info[key][i] for key in ("mass_kg", "cg_x_offset_m")} for i in range(self.num_envs)]
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self) -> VecEnvStepReturn:
        if self._actions is None:
            raise RuntimeError("step_async() must come before step_wait()")
        obs, rewards, terminated, truncated, info = self.venv.step(self._actions)
        self._actions = None
        dones = terminated | truncated
        infos: list[dict[str, Any]] = []
        for i in range(self.num_envs):
            item = {key: info[key][i] for key in ("t_s", "tracking_cost", "rate_cost", "action_clipped")
                    if info[f"_{key}"][i]}
            item["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            if dones[i]:
                item["terminal_observation"] = info["final_obs"][i]
                if info.get("_termination") is not None and info["_termination"][i]:
                    item["termination"] = info["termination"][i]
            infos.append(item)
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """The vector env's attribute, once per env index (the envs share their task and plant)."""
        return [getattr(self.venv, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        raise AttributeError("the envs of a RotorManeuverVectorEnv share one object: set attributes on adapter.venv")

    def env_method(self, method_name: str, *method_args: Any, indices: VecEnvIndices = None,
                   **method_kwargs: Any) -> list[Any]:
        raise AttributeError("the envs of a RotorManeuverVectorEnv are not separate objects: call adapter.venv")

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [None for _ in range(self.num_envs)]
