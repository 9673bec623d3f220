"""The built-in MPC agent flies the env's objective: the tracker's weights are the env's."""

import gymnasium as gym

import rotorgym  # noqa: F401 - registers the env
from rotorgym.envs import ENV_ID
from rotorgym.mpc.tracking_cost import TrackingWeights
from rotorgym.runs.agents import make_agent


def test_the_mpc_agent_minimizes_the_cost_the_env_rewards():
    # a tighter along-track scale than the default 10 m: the env rewards it, the MPC must weigh it
    weights = TrackingWeights(state_scales=(5.0, 2.0, 1.0, 1.0, 0.05, 0.1, 0.5))
    env = gym.make(ENV_ID, plant="reduced", maneuver="trim_hold", weights=weights, action_mode="profile",
                   profile_nodes=2)
    agent = make_agent("mpc-reference-only", env, compiled=False)
    assert agent.tracker_config.weights == weights == env.unwrapped.task.weights
    env.close()
