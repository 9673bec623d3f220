"""The native batched env (envs/vector.py): env i is the single fast env with seed + i, the
Gymnasium 1.x autoreset semantics, bad input, a diverged env, and the SB3 adapter.

The kernels run on CasADi's virtual machine here (``ROTORGYM_COMPILE=0``): the same
expression as the compiled one (``test_step_kernel.py`` compares them, marked slow), without a
20-second compile per batch size in the default suite.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import rotorgym  # noqa: F401 - registers the environments
from rotorgym.envs import ENV_ID
from rotorgym.envs.disturbances import TurbulenceConfig
from rotorgym.envs.vector import RotorManeuverVectorEnv, make_vector

KW = dict(turbulence=TurbulenceConfig(1.0), mass_variation=0.05, cg_variation_m=0.02)


@pytest.fixture(autouse=True)
def _virtual_machine(monkeypatch):
    monkeypatch.setenv("ROTORGYM_COMPILE", "0")


@pytest.fixture(scope="module")
def pair():
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("ROTORGYM_COMPILE", "0")
        yield RotorManeuverVectorEnv(2, plant="reduced", **KW), \
            [gym.make(ENV_ID, plant="reduced", fast_step=True, **KW) for _ in range(2)]


def test_env_i_flies_the_single_fast_env_with_seed_plus_i(pair):
    """Bit for bit but for the turbulence, which the batch generates for all envs at once
    (envs/batch_turbulence.py: the same noise, products rounded differently)."""
    venv, singles = pair
    obs, info = venv.reset(seed=11)
    for i, env in enumerate(singles):
        o, inf = env.reset(seed=11 + i)
        assert o.tobytes() == obs[i].tobytes() and inf["mass_kg"] == info["mass_kg"][i]
    rng = np.random.default_rng(2)
    ended = np.zeros(2, dtype=bool)
    for _ in range(40):
        actions = rng.uniform(-0.4, 0.4, venv.action_space.shape).astype(np.float32)
        obs, reward, term, trunc, info = venv.step(actions)
        for i, env in enumerate(singles):
            if ended[i]:  # NEXT_STEP: this step reset it; reward 0, the single env's reset observation
                assert reward[i] == 0.0 and not term[i] and obs[i].tobytes() == env.reset()[0].tobytes()
                ended[i] = False
                continue
            o, r, te, tr, inf = env.step(actions[i])
            assert (te, tr) == (term[i], trunc[i])
            np.testing.assert_allclose(obs[i], o, rtol=1e-6, atol=1e-6)  # float32
            np.testing.assert_allclose(reward[i], r, rtol=1e-10)
            np.testing.assert_allclose(venv.state["y"][i], env.unwrapped._y, rtol=1e-10, atol=1e-10)
            if te:
                assert info["termination"][i] == inf["termination"]
            ended[i] = te or tr
    assert venv.observation_space.contains(obs)


def test_same_step_autoreset_gives_the_final_observation_and_the_adapter_speaks_sb3():
    pytest.importorskip("stable_baselines3")
    from rotorgym.baselines.vec_adapter import RotorSB3VecEnv

    adapter = RotorSB3VecEnv.make(2, plant="reduced", maneuver="trim_hold", limits=None)
    adapter.seed(3)
    obs = adapter.reset()
    assert obs.shape == (2, adapter.observation_space.shape[0])
    for _ in range(100):  # full longitudinal cyclic pitches past the attitude limit soon
        obs, rewards, dones, infos = adapter.step(np.tile(np.float32([0, 0, 0, 1, 0]), (2, 1)))
        if dones.any():
            break
    i = int(np.flatnonzero(dones)[0])
    assert rewards.dtype == np.float32 and "terminal_observation" in infos[i]
    assert infos[i]["termination"] and not infos[i]["TimeLimit.truncated"]
    assert obs[i][-1] == 0.0 and infos[i]["terminal_observation"][-1] > 0.0  # a new episode's time


@pytest.mark.slow  # imports torch
def test_ppo_trains_on_the_adapter():
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor

    from rotorgym.baselines.vec_adapter import RotorSB3VecEnv

    venv = VecMonitor(RotorSB3VecEnv.make(2, plant="reduced", maneuver="trim_hold"))
    PPO("MlpPolicy", venv, n_steps=16, batch_size=16, n_epochs=1, seed=0).learn(64)


def test_a_diverged_env_ends_with_a_reason_and_never_a_nan_observation(pair):
    venv, _ = pair
    obs0, _ = venv.reset(seed=0)
    venv.kernel.args["y0"][0, 2] = np.nan  # a plant state that blew up
    obs, reward, term, trunc, info = venv.step(np.zeros(venv.action_space.shape, np.float32))
    assert term[0] and info["termination"][0] == "plant_diverged" and reward[0] < 0
    assert np.isfinite(obs).all() and obs[0].tobytes() == obs0[0].tobytes()
    assert not term[1] and info["_termination"][1] == False  # noqa: E712
    obs, reward, term, _, _ = venv.step(np.zeros(venv.action_space.shape, np.float32))
    assert reward[0] == 0.0 and np.isfinite(obs).all()  # reset on the next step


def test_bad_input_names_the_argument(pair):
    venv, _ = pair
    for bad in (0, -1, 2.5, "2", True):
        with pytest.raises(ValueError, match="num_envs"):
            RotorManeuverVectorEnv(bad)
    with pytest.raises(ValueError, match="plant"):
        RotorManeuverVectorEnv(2, plant="comprehensive")
    with pytest.raises(ValueError, match="dof"):
        RotorManeuverVectorEnv(2, dof=6)
    with pytest.raises(ValueError, match="autoreset_mode"):
        RotorManeuverVectorEnv(2, autoreset_mode=AutoresetMode.DISABLED)
    venv.reset(seed=0)
    for actions, match in ((np.zeros((3, 5)), "actions must have shape"), (np.zeros(5), "actions must have shape"),
                           (np.full((2, 5), np.nan), "NaN"), (np.full((2, 5), "a"), "real numbers")):
        with pytest.raises(ValueError, match=match):
            venv.step(actions)
    with pytest.raises(ValueError, match="reset_mask"):
        venv.reset(options={"reset_mask": np.zeros(2, dtype=bool)})
    with pytest.raises(ValueError, match="per_env_p"):
        venv.set_defect_parameters(np.zeros(3))


def test_make_vec_builds_the_native_env_for_the_reduced_plant_and_sync_envs_otherwise():
    venv = gym.make_vec(ENV_ID, num_envs=2, plant="reduced")
    assert isinstance(venv, RotorManeuverVectorEnv) and venv.num_envs == 2
    partial = np.array([False, True])
    obs, info = venv.reset(seed=0)
    again, info = venv.reset(options={"reset_mask": partial})
    assert info["_mass_kg"].tolist() == [False, True] and again.tobytes() == obs.tobytes()
    sync = make_vector(2, plant="reduced", render_mode="rgb_array")
    assert isinstance(sync, gym.vector.SyncVectorEnv)
    sync.close()


def test_the_fast_single_env_passes_gymnasiums_checker():
    from gymnasium.utils.env_checker import check_env

    env = gym.make(ENV_ID, plant="reduced", fast_step=True, maneuver="trim_hold")
    check_env(env.unwrapped, skip_render_check=True)
    with pytest.raises(ValueError, match="fast_step"):
        gym.make(ENV_ID, plant="reduced", fast_step=True, dof=6)


def test_reset_is_seed_deterministic_and_returned_arrays_are_not_reused(pair):
    """gymnasium.utils.env_checker's reset/step checks, on the batch (it has no vector checker)."""
    venv, _ = pair
    a, _ = venv.reset(seed=4)
    a_copy = a.copy()
    b, _ = venv.reset(seed=4)
    assert a.tobytes() == b.tobytes() and venv.observation_space.contains(a)
    obs, reward, *_ = venv.step(np.zeros(venv.action_space.shape, np.float32))
    obs[:] = 0.0
    assert a.tobytes() == a_copy.tobytes() and venv.step(np.zeros(venv.action_space.shape, np.float32))[0].any()


@pytest.mark.slow  # builds the p-input kernel (about 20 s of CasADi)
def test_per_env_defect_parameters_at_p0_fly_the_folded_batchs_bits():
    general, folded = RotorManeuverVectorEnv(2, per_env_p=True), RotorManeuverVectorEnv(2)
    assert general.reset(seed=1)[0].tobytes() == folded.reset(seed=1)[0].tobytes()
    rng = np.random.default_rng(0)
    for _ in range(10):
        actions = rng.uniform(-0.3, 0.3, (2, 5)).astype(np.float32)
        a, b = general.step(actions), folded.step(actions)
        assert a[0].tobytes() == b[0].tobytes() and a[1].tobytes() == b[1].tobytes()
    p = np.tile(general.plant.p, (2, 1))
    p[1] += 0.05  # a defect for env 1 only (at p0 the output layer is zero: no defect)
    general.set_defect_parameters(p)
    a, b = general.step(np.zeros((2, 5), np.float32)), folded.step(np.zeros((2, 5), np.float32))
    assert a[0][0].tobytes() == b[0][0].tobytes() and a[0][1].tobytes() != b[0][1].tobytes()


def test_without_turbulence_env_i_is_the_single_fast_env_bit_for_bit():
    venv = RotorManeuverVectorEnv(2, plant="synthetic", mass_variation=0.05, action_mode="profile", profile_nodes=2)
    singles = [gym.make(ENV_ID, plant="synthetic", fast_step=True, mass_variation=0.05, action_mode="profile",
                        profile_nodes=2) for _ in range(2)]
    obs, _ = venv.reset(seed=8)
    assert all(obs[i].tobytes() == e.reset(seed=8 + i)[0].tobytes() for i, e in enumerate(singles))
    rng = np.random.default_rng(5)
    for _ in range(15):
        actions = rng.uniform(-0.3, 0.3, venv.action_space.shape).astype(np.float32)
        obs, reward, term, trunc, _ = venv.step(actions)
        for i, env in enumerate(singles):
            o, r, te, tr, _ = env.step(actions[i])
            assert (o.tobytes(), r, te, tr) == (obs[i].tobytes(), reward[i], term[i], trunc[i])
        if (term | trunc).any():
            break
