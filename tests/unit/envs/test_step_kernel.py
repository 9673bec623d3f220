"""The folded and flat windows fly the p-input window's bits; the compiled step kernel agrees
with the default NumPy step (rewards to 1e-12, observations and terminations exactly in these
episodes), and the compiled batch with the virtual machine's."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import rotorgym  # noqa: F401 - registers the environments
from rotorgym import codegen
from rotorgym.envs import ENV_ID
from rotorgym.envs.disturbances import TurbulenceConfig
from rotorgym.envs.plants import ReducedPlant, flat_window_function, window_function


def _inputs(plant: ReducedPlant, seed: int = 0) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    trim = plant.trim(30.0, 100.0)
    n1 = plant.substeps + 1
    u = np.tile(trim.u, (n1, 1)) + rng.normal(0.0, 0.003, (n1, 5)) * np.array([1, 1, 1, 1, 1e5])
    return [trim.y + rng.normal(0.0, 0.01, 7), u.T, rng.normal(0.0, 1.0, (2, n1)),
            np.array([plant.vehicle.airframe.mass_kg * 1.02, 0.03])]


def test_folding_p_and_merging_subexpressions_keep_every_bit():
    plant = ReducedPlant()
    y0, u, w, var = _inputs(plant)
    general = window_function(plant.model, plant.steering_dt_s, plant.substeps)
    reference = [np.asarray(x) for x in general(y0, u, w, plant.p, var)]
    for fn in (window_function(plant.model, plant.steering_dt_s, plant.substeps, plant.p),
               flat_window_function(plant.model, plant.steering_dt_s, plant.substeps, plant.p)):
        for got, want in zip(fn(y0, u, w, var), reference):
            assert np.asarray(got).tobytes() == want.tobytes()
    with pytest.raises(ValueError, match="p must be"):
        plant.p = np.zeros(3)


@pytest.mark.slow  # compiles the kernels (about 20 s of gcc each on a fresh cache)
@pytest.mark.skipif(codegen.compiler_available() is None, reason="no C compiler")
@pytest.mark.parametrize("kwargs", [dict(turbulence=TurbulenceConfig(1.0), mass_variation=0.05),
                                    dict(filter_cutoff_hz=None, action_mode="profile", profile_nodes=2),
                                    dict(plant="synthetic")])
def test_the_compiled_step_agrees_with_the_numpy_step(kwargs):
    kwargs = {"plant": "reduced", **kwargs}
    default, fast = gym.make(ENV_ID, **kwargs), gym.make(ENV_ID, fast_step=True, **kwargs)
    a, b = default.reset(seed=3)[0], fast.reset(seed=3)[0]
    assert a.tobytes() == b.tobytes()
    rng = np.random.default_rng(7)
    for _ in range(200):
        action = rng.uniform(-0.3, 0.3, default.action_space.shape).astype(np.float32)
        ra, rb = default.step(action), fast.step(action)
        assert ra[0].tobytes() == rb[0].tobytes() and ra[2:4] == rb[2:4]
        np.testing.assert_allclose(rb[1], ra[1], rtol=1e-12)
        np.testing.assert_allclose(rb[4]["y_window"], ra[4]["y_window"], rtol=1e-12, atol=1e-12)
        if ra[2] or ra[3]:
            assert ra[4].get("termination") == rb[4].get("termination")
            break


@pytest.mark.slow
@pytest.mark.skipif(codegen.compiler_available() is None, reason="no C compiler")
def test_the_compiled_batch_flies_the_virtual_machines_bits(monkeypatch):
    from rotorgym.envs.vector import RotorManeuverVectorEnv

    compiled = RotorManeuverVectorEnv(4, turbulence=TurbulenceConfig(0.5))
    vm = RotorManeuverVectorEnv(4, turbulence=TurbulenceConfig(0.5), plant_options={"compile": False})
    assert compiled.reset(seed=1)[0].tobytes() == vm.reset(seed=1)[0].tobytes()
    rng = np.random.default_rng(0)
    for _ in range(30):
        actions = rng.uniform(-0.3, 0.3, compiled.action_space.shape).astype(np.float32)
        rc, rv = compiled.step(actions), vm.step(actions)
        assert rc[0].tobytes() == rv[0].tobytes() and rc[1].tobytes() == rv[1].tobytes()
