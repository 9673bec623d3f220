"""Gymnasium registration of rotorgym's environments (light: imports no physics)."""

from __future__ import annotations

ENV_ID = "RotorManeuver-v0"
WINDOW_S = 0.2
# No fixed step limit: a minimum-time maneuver's duration is a result of its planning, so
# the env itself truncates at the end of its maneuver (env.unwrapped.n_steps windows).
DEFAULT_MAX_EPISODE_STEPS = None


def register_envs() -> None:
    """Register ``RotorManeuver-v0`` with Gymnasium (idempotent); episodes end (truncate)
    at the end of the maneuver, ``ceil(duration / 0.2 s)`` steps. Its vector entry point is
    :func:`rotorgym.envs.vector.make_vector`."""
    import gymnasium as gym

    if ENV_ID in gym.registry:
        return
    # gym.make_vec(ENV_ID, num_envs=N, plant="reduced") builds the native batched env
    # (rotorgym.envs.vector); other plants get the SyncVectorEnv make_vec would build anyway
    gym.register(id=ENV_ID, entry_point="rotorgym.envs.rotor_maneuver:RotorManeuverEnv",
                 vector_entry_point="rotorgym.envs.vector:make_vector", max_episode_steps=DEFAULT_MAX_EPISODE_STEPS)
