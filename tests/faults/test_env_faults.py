"""Bad arguments, actions and calls on RotorManeuver-v0: each rejected by name, none accepted
silently; copies of the env fly exactly as the original.

Most cases use the fast reduced plant (the checks run before any plant is flown); copying is
checked on the comprehensive plant, whose compiled functions do not pickle and are rebuilt.
"""

import copy
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.error import ResetNeeded
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import rotorgym  # noqa: F401 - registers the environments
from rotorgym.envs import ENV_ID, RotorManeuverEnv
from rotorgym.envs.disturbances import TurbulenceConfig
from rotorgym.envs.task import TerminationLimits
from rotorgym.envs.task6 import LateralLimits
from rotorgym.mpc.tracking_cost import TrackingWeights

REDUCED = {"plant": "reduced", "maneuver": "trim_hold"}
NAN, INF = float("nan"), float("inf")

BAD_ARGUMENTS = [
    ("preview_s", INF), ("preview_s", NAN), ("preview_s", -1.0), ("preview_s", 1e6),
    ("preview_nodes", -1), ("preview_nodes", 2.5), ("preview_nodes", True), ("preview_nodes", 10**6),
    ("profile_nodes", 0), ("profile_nodes", 3.0),
    ("action_mode", "bang_bang"),
    ("termination_penalty_per_s", NAN), ("termination_penalty_per_s", -5.0), ("termination_penalty_per_s", INF),
    ("mass_variation", 3.0), ("mass_variation", -0.1), ("mass_variation", NAN),
    ("cg_variation_m", 100.0), ("cg_variation_m", INF),
    ("filter_cutoff_hz", 0.0), ("filter_cutoff_hz", NAN), ("filter_cutoff_hz", 1e4),  # above Nyquist (50 Hz)
    ("render_mode", "ascii"), ("timing_in_info", "yes"),
    ("plant", "quantum"), ("maneuver", "loop_the_loop"),
    ("plant_options", {"warp": 9}), ("plant_options", {"configuration": "full"}),  # options of the named
]
BAD_TYPES = [
    ("turbulence", 0.5), ("turbulence", [1.0]), ("weights", {"state_scales": 1}), ("limits", (0, 1)),
    ("plant", 42), ("plant_options", ["configuration"]),
]


@pytest.mark.parametrize("name, value", BAD_ARGUMENTS, ids=[f"{n}={v!r}" for n, v in BAD_ARGUMENTS])
def test_bad_argument_is_rejected_by_name(ledger, name, value):
    ledger.reject(f"env argument {name}", lambda: RotorManeuverEnv(**{**REDUCED, name: value}), ValueError,
                  match=name if name not in ("plant", "maneuver") else None)


def test_profile_nodes_must_divide_the_plant_substeps(ledger):
    ledger.reject("env argument profile_nodes", lambda: RotorManeuverEnv(**REDUCED, action_mode="profile",
                                                                         profile_nodes=7), ValueError,
                  match="profile_nodes")  # the reduced plant has 20 substeps a window


@pytest.mark.parametrize("name, value", BAD_TYPES, ids=[f"{n}={v!r}" for n, v in BAD_TYPES])
def test_bad_argument_type_is_rejected_by_name(ledger, name, value):
    ledger.reject(f"env argument type {name}", lambda: RotorManeuverEnv(**{**REDUCED, name: value}),
                  (TypeError, ValueError), match=name)


REDUCED6 = {"dof": 6, "plant": "reduced", "maneuver": "trim_hold"}
BAD_ARGUMENTS_6DOF = [  # (argument named in the error, overrides of REDUCED6)
    ("dof", {"dof": 4}), ("dof", {"dof": True}), ("dof", {"dof": "6"}), ("dof", {"dof": 6.0}), ("dof", {"dof": NAN}),
    ("maneuver", {"maneuver": "obstacle_avoidance"}), ("maneuver", {"maneuver": "loop_the_loop"}),
    ("plant", {"plant": "synthetic"}), ("plant_options", {"plant_options": {"configuration": "full"}}),
    ("lateral_limits", {"dof": 3, "maneuver": "trim_hold", "lateral_limits": LateralLimits()}),
    ("lateral_limits", {"lateral_limits": (60.0,)}),
]


@pytest.mark.parametrize("name, overrides", BAD_ARGUMENTS_6DOF, ids=[f"{n}={o!r}" for n, o in BAD_ARGUMENTS_6DOF])
def test_bad_6dof_argument_is_rejected_by_name(ledger, name, overrides):
    ledger.reject(f"env argument {name} (dof=6)", lambda: RotorManeuverEnv(**{**REDUCED6, **overrides}),
                  (TypeError, ValueError), match=name)


@pytest.mark.parametrize("make", [
    lambda: TrackingWeights(lateral_scales=(1.0,) * 5 + (NAN,)), lambda: TrackingWeights(lateral_scales=(0.0,) * 6),
    lambda: LateralLimits(max_abs_bank_rad=NAN), lambda: LateralLimits(max_heading_error_rad=-1.0),
    lambda: TurbulenceConfig(sigma_w_m_s=NAN), lambda: TurbulenceConfig(sigma_w_m_s=INF),
    lambda: TrackingWeights(state_scales=(1.0,) * 6 + (NAN,)), lambda: TrackingWeights(rate_scales=(0.0,) * 5),
    lambda: TerminationLimits(load_factor=(NAN, 2.0)), lambda: TerminationLimits(rotor_speed_fraction=(1.1, 0.9)),
    lambda: TerminationLimits(max_abs_pitch_rad=-1.0), lambda: TerminationLimits(max_position_error_m=(INF, 1.0)),
])
def test_bad_configuration_objects_are_rejected(ledger, make):
    ledger.reject("env configuration object", make, ValueError)


def test_turbulence_as_a_dict_flies():
    """The JSON form of the turbulence (e.g. in a training config) is the same configuration."""
    env = RotorManeuverEnv(**REDUCED, turbulence={"sigma_w_m_s": 0.5})
    assert env.turbulence_config == TurbulenceConfig(0.5)
    env.reset(seed=0)
    _, reward, *_ = env.step(np.zeros(5, np.float32))
    assert np.isfinite(reward)


def test_variations_stay_inside_the_plant_envelope():
    """The largest variations the reduced plant accepts: the sampled masses and CG shifts are
    truncated at its envelope (+-20 % mass, +-0.5 m), so no episode flies a negative mass."""
    env = RotorManeuverEnv(**REDUCED, mass_variation=0.2, cg_variation_m=0.5)
    nominal = env._nominal_mass_kg
    masses, cgs = [], []
    for seed in range(40):
        _, info = env.reset(seed=seed)
        masses.append(info["mass_kg"])
        cgs.append(info["cg_x_offset_m"])
    assert 0.8 * nominal - 1e-9 <= min(masses) and max(masses) <= 1.2 * nominal + 1e-9
    assert max(abs(c) for c in cgs) <= 0.5 + 1e-12
    assert max(masses) - min(masses) > 0.1 * nominal  # the variation is there


def test_a_vehicle_that_does_not_trim_is_redrawn_and_never_crashes_the_reset(monkeypatch):
    """The comprehensive plant's trim can fail for a drawn vehicle (a training run died on
    "trim did not converge at 30.867 m/s"): the reset draws another vehicle and says so; when
    none trims, or the nominal vehicle does not, it raises with the vehicle it tried."""
    from rotorgym.errors import TrimNotConverged

    env = RotorManeuverEnv(**REDUCED, mass_variation=0.05, cg_variation_m=0.05)
    real_reset, tried = env.plant.reset, []

    def fails_first(y0, u0, variation=None):
        tried.append(variation)
        if len(tried) == 1:
            raise TrimNotConverged("trim did not converge at 30.867 m/s: residual [...]")
        return real_reset(y0, u0, variation)

    monkeypatch.setattr(env.plant, "reset", fails_first)
    _, info = env.reset(seed=3)
    assert info["variation_redraws"] == 1 and len(tried) == 2 and tried[0] != tried[1]
    assert (info["mass_kg"], info["cg_x_offset_m"]) == (tried[1].mass_kg, tried[1].cg_x_offset_m)
    assert np.isfinite(env.step(np.zeros(env.action_space.shape, np.float32))[0]).all()

    def never(y0, u0, variation=None):
        raise TrimNotConverged("trim did not converge")

    monkeypatch.setattr(env.plant, "reset", never)
    with pytest.raises(RuntimeError, match="did not trim .* 3 vehicle variation.*mass .* kg"):
        env.reset(seed=4)
    nominal = RotorManeuverEnv(**REDUCED)
    monkeypatch.setattr(nominal.plant, "reset", never)
    with pytest.raises(RuntimeError, match="1 vehicle variation"):
        nominal.reset(seed=0)


def test_bad_actions_and_calls(ledger):
    env = RotorManeuverEnv(**REDUCED)
    ledger.reject("step before reset", lambda: env.step(np.zeros(5, np.float32)), ResetNeeded)
    env.reset(seed=0)
    for name, action in [("complex action", np.zeros(5) + 1j), ("bool action", np.zeros(5, bool)),
                         ("text action", np.array(["0"] * 5)), ("NaN action", np.full(5, NAN)),
                         ("inf action", np.full(5, INF)), ("short action", np.zeros(4)),
                         ("object action", np.array([None] * 5))]:
        ledger.reject(name, lambda a=action: env.step(a), ValueError, match="action")
    ledger.reject("reset options not a dict", lambda: env.reset(options=["reference"]), TypeError, match="options")
    ledger.reject("unknown reset option", lambda: env.reset(options={"referance": None}), ValueError,
                  match="referance")
    env.reset(seed=0)
    down = np.array([-1.0, 0, 0, 0, -1.0], np.float32)
    for _ in range(200):
        *_, term, trunc, _ = env.step(down)
        if term or trunc:
            break
    assert term or trunc
    ledger.reject("step after the episode ended", lambda: env.step(down), ResetNeeded, match="reset")
    env.reset(seed=1)  # and a reset starts a new episode
    env.step(np.zeros(5, np.float32))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**6, 10**6)),
                min_size=5, max_size=5))
def test_any_real_action_is_clipped_or_rejected(ledger, values):
    """Property: an action of any five numbers either raises ValueError (NaN or inf) or flies,
    clipped into the box, with a finite observation and reward."""
    env = _hypothesis_env()
    env.reset(seed=0)
    with np.errstate(over="ignore"):  # a float beyond float32 becomes inf, and is then rejected
        a = np.array(values, dtype=float).astype(np.float32)
    if not np.all(np.isfinite(a)):
        ledger.reject("non-finite action", lambda: env.step(a), ValueError, match="action")
        return
    obs, reward, _, _, info = env.step(a)
    assert np.all(np.isfinite(obs)) and np.isfinite(reward)
    assert info["action_clipped"] == bool(np.any(np.abs(a) > 1.0))


_ENV: list[RotorManeuverEnv] = []


def _hypothesis_env() -> RotorManeuverEnv:
    if not _ENV:
        _ENV.append(RotorManeuverEnv(**REDUCED))
    return _ENV[0]


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(preview_s=st.floats(allow_nan=True, allow_infinity=True),
       mass_variation=st.floats(allow_nan=True, allow_infinity=True),
       penalty=st.floats(allow_nan=True, allow_infinity=True))
def test_any_scalar_arguments_give_an_env_or_a_named_error(ledger, preview_s, mass_variation, penalty):
    """Property: any float arguments either build an env whose observations are finite or fail
    with a ValueError naming one of them."""
    kwargs = {**REDUCED, "preview_s": preview_s, "mass_variation": mass_variation,
              "termination_penalty_per_s": penalty}
    try:
        env = RotorManeuverEnv(**kwargs)
    except ValueError as exc:
        assert any(n in str(exc) for n in ("preview_s", "mass_variation", "termination_penalty_per_s")), exc
        return
    obs, _ = env.reset(seed=0)
    assert np.all(np.isfinite(obs))


def test_the_comprehensive_env_pickles_and_copies_and_flies_on_identically(ledger):
    """A pickled or deep-copied env continues bit for bit like the original; env.spec survives
    a plant object (gym.make deep-copies its kwargs), and Gymnasium's checker can re-make it."""
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    a = np.full(5, 0.05, np.float32)
    env.step(a)
    ledger.fault("pickle round trip of a flying env")
    restored = pickle.loads(pickle.dumps(env.unwrapped))
    copied = copy.deepcopy(env.unwrapped)
    o1, r1, *_ = env.step(a)
    o2, r2, *_ = restored.step(a)
    o3, r3, *_ = copied.step(a)
    if not (np.array_equal(o1, o2) and np.array_equal(o1, o3) and r1 == r2 == r3):
        ledger.lost("copied env diverged from the original")
    assert np.array_equal(o1, o2) and np.array_equal(o1, o3) and r1 == r2 == r3
    # a plant object in the kwargs (gym.make deep-copies them): the reduced plant stands for any
    # (the comprehensive one in the slow test below)
    from rotorgym.envs.plants import ReducedPlant

    with_object = gym.make(ENV_ID, plant=ReducedPlant(window_s=0.2), maneuver="trim_hold")
    assert with_object.spec is not None and isinstance(with_object.spec.kwargs["plant"], ReducedPlant)


def test_vector_env_with_spawned_workers():
    """Workers started with ``spawn`` (a fresh interpreter each, as on macOS and Windows) build
    their envs from the pickled factories; ``"rotorgym:RotorManeuver-v0"`` (Gymnasium's
    ``module:id`` form) imports rotorgym, which registers the env, in each worker."""
    envs = gym.vector.AsyncVectorEnv([lambda: gym.make(f"rotorgym:{ENV_ID}", **REDUCED) for _ in range(2)],
                                     context="spawn")
    try:
        envs.reset(seed=[0, 1])
        obs, reward, *_ = envs.step(np.zeros((2, 5), np.float32))
        assert obs.shape[0] == 2 and np.all(np.isfinite(reward))
    finally:
        envs.close()


@pytest.mark.slow
@pytest.mark.parametrize("options", [{"configuration": "full"}, {"inflow": "peters_he"}, {"ground_effect": True}])
def test_check_env_remakes_comprehensive_variants_from_their_spec(options):
    """Gymnasium's checker re-makes the env from ``env.spec``: with plant options (JSON) and with
    a plant object (deep-copied by gym.make) alike."""
    from gymnasium.utils.env_checker import check_env

    from rotorgym.plant import make_comprehensive_plant

    for env in (gym.make(ENV_ID, plant_options=options), gym.make(ENV_ID, plant=make_comprehensive_plant(**options))):
        assert env.spec is not None
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            check_env(env.unwrapped)
        gym.make(env.spec).close()
