"""Same seed, same episode: the env's step reproduces, bit for bit, trajectories recorded
before its per-step work was streamlined (issue 22: the reference evaluated once per step,
the observation filter on scipy's kernel, the task's constant arrays built once).

``data/env_identity.npz`` was recorded by this module's ``record`` on main at 37c5969
(``python tests/regression/test_env_identity.py``, with that checkout on ``PYTHONPATH``).
The ``reduced6`` case's observations, rewards and tracking costs were re-recorded for a
deliberate change (the 6-DOF reward became the MPC's cost in the reference's heading frame,
and the observation reads the same on every heading); its states, controls and references,
and the 2-D cases, kept every byte. All three were re-recorded when the planner's blocks
took their variable scaling as parameters instead of constants (issue 21): the planned
references moved by rounding, 7e-13 m in 2-D and 1.8e-7 in 6-DOF (IPOPT's convergence
tolerance carries the last bits further there), and the rewards with them; the states and
controls that do not depend on the reference kept every byte.
The comparison is exact (bytes), not a tolerance: a refactoring of the step must not move a
single bit of the observations, rewards, terminations or info values. Re-record only for a
deliberate change of the env's numbers, and say so in the commit.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import rotorgym  # noqa: F401 - registers the environment
from rotorgym.envs.disturbances import TurbulenceConfig

DATA = Path(__file__).parent / "data" / "env_identity.npz"
N_STEPS = 30
# the reduced plants (fast): 2-D with turbulence, variations and the filter; 2-D unfiltered in
# profile mode; 6-DOF with three-component turbulence and the filter
CASES: dict[str, dict[str, Any]] = {
    "reduced3": dict(plant="reduced", turbulence=TurbulenceConfig(1.0), mass_variation=0.05, cg_variation_m=0.02),
    "reduced3_nofilter_profile": dict(plant="reduced", filter_cutoff_hz=None, action_mode="profile", profile_nodes=2),
    "reduced6": dict(plant="reduced", dof=6, turbulence=TurbulenceConfig(1.0)),
}


def record(name: str, seed: int = 3) -> dict[str, np.ndarray]:
    """One episode of ``CASES[name]`` (at most ``N_STEPS`` steps of seeded random actions)."""
    env = gym.make("RotorManeuver-v0", **CASES[name])
    rng = np.random.default_rng(7)
    obs, info = env.reset(seed=seed)
    out: dict[str, list[Any]] = {"obs": [obs], "rew": [], "term": [], "trunc": [], "y_filtered": [info["y_filtered"]],
                                 "u": [info["u"]], "track": [], "rate": [], "y_reference": []}
    for _ in range(N_STEPS):
        obs, reward, terminated, truncated, info = env.step(
            rng.uniform(-0.3, 0.3, env.action_space.shape).astype(np.float32))
        for key, value in (("obs", obs), ("rew", reward), ("term", terminated), ("trunc", truncated),
                           ("y_filtered", info["y_filtered"]), ("u", info["u"]), ("track", info["tracking_cost"]),
                           ("rate", info["rate_cost"]), ("y_reference", info["y_reference_window"])):
            out[key].append(value)
        if terminated or truncated:
            break
    env.close()
    return {f"{name}/{k}": np.asarray(v) for k, v in out.items()}


@pytest.mark.parametrize("name", sorted(CASES))
def test_episode_is_bit_identical_to_the_recorded_one(name):
    with np.load(DATA) as stored:
        old = {k: np.array(stored[k]) for k in stored.files if k.startswith(f"{name}/")}
    new = record(name)
    assert sorted(new) == sorted(old)
    for key, value in new.items():
        assert value.dtype == old[key].dtype and value.shape == old[key].shape, key
        assert value.tobytes() == old[key].tobytes(), f"{key} differs from the recorded episode"


if __name__ == "__main__":  # re-record (module docstring)
    arrays: dict[str, np.ndarray] = {}
    for case in CASES:
        arrays.update(record(case))
    np.savez_compressed(DATA, **arrays)
    print(f"wrote {DATA}: {sorted({k.split('/')[0] for k in arrays})}", file=sys.stderr)
