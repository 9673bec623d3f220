"""Residual actions on the native batch: env i flies the single env's residual episode bit for bit.

The single env is ``gym.make(..., fast_step=True)`` wrapped in :class:`ResidualAction`, reset
with seed ``s + i``; the batch is reset with seed ``s`` (``rotorgym.envs.vector``'s contract),
with no turbulence, so the same residuals must give the same observations and rewards. The
kernels run on CasADi's virtual machine (``ROTORGYM_COMPILE=0``, as ``test_vector_env.py``):
the same expression as the compiled one, without minutes of gcc for this configuration.
"""

import gymnasium as gym
import numpy as np
import pytest

import rotorgym  # noqa: F401 - registers the env
from rotorgym.envs import ENV_ID
from rotorgym.envs.wrappers import ResidualAction, ResidualVectorAction

KWARGS = {"plant": "reduced", "maneuver": "obstacle_avoidance", "action_mode": "profile", "profile_nodes": 2}


def test_env_i_of_the_residual_batch_is_the_single_residual_env(monkeypatch):
    monkeypatch.setenv("ROTORGYM_COMPILE", "0")
    venv = ResidualVectorAction(gym.make_vec(ENV_ID, num_envs=3, **KWARGS))
    single = ResidualAction(gym.make(ENV_ID, fast_step=True, **KWARGS))
    rng = np.random.default_rng(2)
    residuals = rng.uniform(-0.3, 0.3, (6, *venv.action_space.shape)).astype(np.float32)
    obs_v, _ = venv.reset(seed=10)
    i = 1
    obs_s, _ = single.reset(seed=10 + i)
    assert obs_v[i].tobytes() == obs_s.tobytes()
    for r in residuals:
        obs_v, rew_v, term_v, trunc_v, _ = venv.step(r)
        obs_s, rew_s, term_s, trunc_s, _ = single.step(r[i])
        assert obs_v[i].tobytes() == obs_s.tobytes() and rew_v[i] == rew_s and term_v[i] == term_s
        if term_s or trunc_s:
            break
    # a zero residual is the planned controls: the batch's actions are their encoding
    zero = venv.actions(np.zeros(venv.action_space.shape, np.float32))
    t = venv.env.unwrapped.state["t_s"]
    k = venv.env.unwrapped.task.action_nodes
    nodes = t[0] + venv.env.unwrapped.task.window_s * np.arange(1, k + 1) / k
    planned = venv.env.unwrapped.task.encode_action(venv.env.unwrapped.task.reference.u_at(nodes))
    assert zero[0].tobytes() == planned.tobytes()
    with pytest.raises(ValueError, match="actions"):
        venv.actions(np.zeros((2, 10), np.float32))
    with pytest.raises(TypeError, match="env"):
        ResidualVectorAction(gym.vector.SyncVectorEnv([lambda: gym.make("CartPole-v1")]))
    venv.close()
    single.close()
