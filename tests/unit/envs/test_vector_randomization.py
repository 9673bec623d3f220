"""Domain randomization on the native batch: each env its own turbulence intensity, a batch
of any reduced plant, and the capped training reward per env.

Expected values are the single env's: env ``i`` of a batch reset with seed ``s`` must fly the
episode of the single fast env reset with ``s + i`` (``rotorgym.envs.vector``'s contract), here
with that env's own ``TurbulenceConfig(sigma[i])`` or plant, and the capped batch reward must be
:class:`CappedWindowCost`'s. Kernels on CasADi's virtual machine (``ROTORGYM_COMPILE=0``, as
``test_vector_env.py``).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import rotorgym  # noqa: F401 - registers the environments
from rotorgym.envs import ENV_ID
from rotorgym.envs.disturbances import TurbulenceConfig
from rotorgym.envs.plants import synthetic_plant
from rotorgym.envs.vector import RotorManeuverVectorEnv
from rotorgym.envs.wrappers import CappedVectorWindowCost, CappedWindowCost

SIGMAS = (0.0, 0.5, 0.8)
DEFECT = {"drag_area_factor": 1.15, "lift_slope_factor": 0.96, "cg_x_offset_m": -0.05}


@pytest.fixture(autouse=True)
def _virtual_machine(monkeypatch):
    monkeypatch.setenv("ROTORGYM_COMPILE", "0")


def _fly(venv, singles, actions, seed):
    """Step the batch and the singles (env i reset with seed + i) side by side; the largest
    observation and reward differences."""
    obs_v, _ = venv.reset(seed=seed)
    for i, env in enumerate(singles):
        env.reset(seed=seed + i)
    d_obs = d_rew = 0.0
    for a in actions:
        obs_v, rew_v, *_ = venv.step(a)
        for i, env in enumerate(singles):
            obs_s, rew_s, *_ = env.step(a[i])
            d_obs = max(d_obs, float(np.abs(obs_s - obs_v[i]).max()))
            d_rew = max(d_rew, abs(float(rew_s) - float(rew_v[i])) / max(abs(float(rew_s)), 1.0))
    return d_obs, d_rew


def test_each_env_flies_its_own_turbulence_on_its_own_plant():
    """A synthetic plant of other defects in the batch, and a turbulence intensity per env,
    against three single envs of that plant with TurbulenceConfig(sigma_i); the calm env's
    wind is exactly zero, as the single env's without turbulence (so its bits are the same)."""
    venv = RotorManeuverVectorEnv(3, plant=synthetic_plant(0.2, **DEFECT), turbulence_sigma_w_m_s=SIGMAS)
    singles = [gym.make(ENV_ID, plant=synthetic_plant(0.2, **DEFECT), fast_step=True,
                        turbulence=TurbulenceConfig(s)) for s in SIGMAS]
    actions = np.random.default_rng(0).uniform(-0.1, 0.1, (6, *venv.action_space.shape)).astype(np.float32)
    d_obs, d_rew = _fly(venv, singles, actions, seed=4)
    assert d_obs < 1e-6 and d_rew < 1e-10  # float32 observations; turbulence to ~1e-15 relative
    assert np.all(venv.kernel.args["wind"][0] == 0.0) and np.any(venv.kernel.args["wind"][2] != 0.0)


def test_bad_turbulence_intensities_name_the_argument():
    for bad in ([0.5], [0.5, -0.1], [0.5, np.nan], "windy", [[0.5, 0.5]]):
        with pytest.raises(ValueError, match="turbulence_sigma_w_m_s"):
            RotorManeuverVectorEnv(2, plant="reduced", turbulence_sigma_w_m_s=bad)
    with pytest.raises(ValueError, match="plant"):
        RotorManeuverVectorEnv(2, plant=object())


def test_the_capped_batch_reward_is_the_single_capped_reward():
    """Full longitudinal cyclic drifts the vehicle off the plan until the window costs pass the
    cap and it crosses a limit: both the capped cost and the kept termination penalty."""
    venv = CappedVectorWindowCost(RotorManeuverVectorEnv(2, plant="reduced", autoreset_mode=AutoresetMode.SAME_STEP))
    singles = [CappedWindowCost(gym.make(ENV_ID, plant="reduced", fast_step=True)) for _ in range(2)]
    push = np.zeros(venv.action_space.shape, np.float32)
    push[:, 3] = 0.6
    push[1, 3] = 0.2
    venv.reset(seed=1)
    for i, env in enumerate(singles):
        env.reset(seed=1 + i)
    capped = ended = False
    for _ in range(40):
        _, rew_v, term_v, trunc_v, info = venv.step(push)
        for i, env in enumerate(singles):
            _, rew_s, term_s, trunc_s, info_s = env.step(push[i])
            assert rew_v[i] == pytest.approx(rew_s, rel=1e-12) and term_v[i] == term_s
            assert info["uncapped_reward"][i] == pytest.approx(info_s["uncapped_reward"], rel=1e-12)
            capped |= info_s["uncapped_reward"] < rew_s - 1e-9
            ended |= term_s
        if term_v.any() or trunc_v.any():
            break
    assert capped and ended
