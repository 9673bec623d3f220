"""Validation of RotorManeuver-v0's constructor arguments, in one place.

Every argument is checked when the env is built, so a wrong value fails at once with a
``ValueError`` (or ``TypeError`` for a wrong kind of object) that names it, instead of a NaN
observation, a negative mass or a crash at the first step. :class:`EnvArguments` holds the
checked values; the plant-dependent checks (the variation envelope, the filter's Nyquist
frequency, profile nodes against the plant's substeps) are :meth:`EnvArguments.check_against`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rotorgym.checks import non_negative, positive, positive_int
from rotorgym.envs.disturbances import TurbulenceConfig
from rotorgym.envs.plants import REDUCED_PLANT_OPTION_NAMES, ReducedPlant
from rotorgym.envs.task import ACTION_MODES, TerminationLimits
from rotorgym.envs.task6 import LateralLimits
from rotorgym.interfaces import Plant, VariationLimits
from rotorgym.mpc.tracking_cost import TrackingWeights

RENDER_MODES = ("rgb_array", "human")
DOFS = (3, 6)  # longitudinal (x, z, pitch: the default) and six degrees of freedom
MAX_PREVIEW_S = 60.0  # a preview longer than any library maneuver says nothing more
MAX_PREVIEW_NODES = 200
PLANT_OPTION_NAMES = ("configuration", "inflow", "inflow_harmonics", "inflow_coupling", "ground_effect",
                      "ground_elevation_m", "n_stations", "step_s", "airfoil_dynamics", "stabilator_schedule",
                      "tip_loss", "engine", "blade_model")


def _turbulence(value: Any) -> TurbulenceConfig:
    if value is None:
        return TurbulenceConfig()
    if isinstance(value, TurbulenceConfig):
        return value
    if isinstance(value, dict):  # JSON-able form, e.g. from a training config
        unknown = set(value) - {"sigma_w_m_s"}
        if unknown:
            raise ValueError(f"turbulence: unknown keys {sorted(unknown)} (known: sigma_w_m_s)")
        return TurbulenceConfig(**value)
    raise TypeError(f"turbulence must be a TurbulenceConfig, a dict or None, got {type(value).__name__}")


def _instance(value: Any, kind: type, name: str) -> Any:
    if value is None:
        return kind()
    if not isinstance(value, kind):
        raise TypeError(f"{name} must be a {kind.__name__} or None, got {type(value).__name__}")
    return value


@dataclass(frozen=True)
class EnvArguments:
    """The env's arguments, checked (see :class:`rotorgym.envs.rotor_maneuver.RotorManeuverEnv`)."""

    action_mode: str = "hold"
    profile_nodes: int = 2
    preview_s: float = 2.0
    preview_nodes: int = 10
    weights: Any = None
    turbulence: Any = None
    mass_variation: float = 0.0
    cg_variation_m: float = 0.0
    filter_cutoff_hz: float | None = 6.0
    limits: Any = None
    termination_penalty_per_s: float = 50.0
    render_mode: str | None = None
    timing_in_info: bool = False
    plant_options: dict[str, Any] = field(default_factory=dict)
    dof: int = 3
    lateral_limits: Any = None
    fast_step: bool = False

    def __post_init__(self) -> None:
        if isinstance(self.dof, bool) or not isinstance(self.dof, (int, np.integer)) or int(self.dof) not in DOFS:
            raise ValueError(f"dof must be 3 (longitudinal) or 6 (six degrees of freedom), got {self.dof!r}")
        object.__setattr__(self, "dof", int(self.dof))
        if self.dof == 3 and self.lateral_limits is not None:
            raise ValueError("lateral_limits applies to dof=6 only")
        object.__setattr__(self, "lateral_limits", _instance(self.lateral_limits, LateralLimits, "lateral_limits"))
        if self.action_mode not in ACTION_MODES:
            raise ValueError(f"action_mode must be one of {ACTION_MODES}, got {self.action_mode!r}")
        set_ = object.__setattr__
        set_(self, "profile_nodes", positive_int(self.profile_nodes, "profile_nodes"))
        set_(self, "preview_nodes", positive_int(self.preview_nodes, "preview_nodes", minimum=0))
        if self.preview_nodes > MAX_PREVIEW_NODES:
            raise ValueError(f"preview_nodes must be <= {MAX_PREVIEW_NODES}, got {self.preview_nodes}")
        set_(self, "preview_s", non_negative(self.preview_s, "preview_s"))
        if self.preview_s > MAX_PREVIEW_S:
            raise ValueError(f"preview_s must be <= {MAX_PREVIEW_S} s, got {self.preview_s}")
        set_(self, "weights", _instance(self.weights, TrackingWeights, "weights"))
        set_(self, "limits", _instance(self.limits, TerminationLimits, "limits"))
        set_(self, "turbulence", _turbulence(self.turbulence))
        set_(self, "mass_variation", non_negative(self.mass_variation, "mass_variation"))
        set_(self, "cg_variation_m", non_negative(self.cg_variation_m, "cg_variation_m"))
        set_(self, "termination_penalty_per_s", non_negative(self.termination_penalty_per_s,
                                                              "termination_penalty_per_s"))
        if self.filter_cutoff_hz is not None:
            set_(self, "filter_cutoff_hz", positive(self.filter_cutoff_hz, "filter_cutoff_hz"))
        if self.render_mode is not None and self.render_mode not in RENDER_MODES:
            raise ValueError(f"render_mode must be one of {RENDER_MODES} or None, got {self.render_mode!r}")
        if not isinstance(self.timing_in_info, bool):
            raise ValueError(f"timing_in_info must be True or False, got {self.timing_in_info!r}")
        if not isinstance(self.fast_step, bool):
            raise ValueError(f"fast_step must be True or False, got {self.fast_step!r}")
        if self.fast_step and self.dof != 3:
            raise ValueError("fast_step=True is for dof=3 (the compiled step is the longitudinal task's)")
        if not isinstance(self.plant_options, dict):
            raise TypeError(f"plant_options must be a dict, got {type(self.plant_options).__name__}")
        set_(self, "plant_options", dict(self.plant_options))
        unknown = set(self.plant_options) - set(PLANT_OPTION_NAMES) - set(REDUCED_PLANT_OPTION_NAMES)
        if unknown:
            raise ValueError(f"plant_options: unknown keys {sorted(unknown)} (known: "
                             f"{', '.join(PLANT_OPTION_NAMES + REDUCED_PLANT_OPTION_NAMES)})")

    def check_against(self, plant: Plant, n_substeps: int) -> None:
        """The checks that need the plant: its variation envelope, its steering grid."""
        limits = getattr(plant, "variation_limits", VariationLimits())
        if self.mass_variation > limits.mass_fraction:
            raise ValueError(f"mass_variation must be <= {limits.mass_fraction} (the {plant.name} plant's mass "
                             f"envelope, +-{limits.mass_fraction:.0%}), got {self.mass_variation}")
        if self.cg_variation_m > limits.cg_x_offset_m:
            raise ValueError(f"cg_variation_m must be <= {limits.cg_x_offset_m} m (the {plant.name} plant's CG "
                             f"envelope), got {self.cg_variation_m}")
        nyquist = 0.5 / plant.steering_dt_s
        if self.filter_cutoff_hz is not None and not self.filter_cutoff_hz < nyquist:
            raise ValueError(f"filter_cutoff_hz must be below the plant's Nyquist frequency {nyquist:g} Hz, "
                             f"got {self.filter_cutoff_hz}")
        nodes = self.profile_nodes if self.action_mode == "profile" else 1
        if n_substeps % nodes:
            raise ValueError(f"profile_nodes={self.profile_nodes} must divide the plant's {n_substeps} substeps")
        if not math.isfinite(plant.steering_dt_s):
            raise ValueError("plant: its steering grid must be finite")
        if self.fast_step and (not isinstance(plant, ReducedPlant) or getattr(plant, "dof", 3) != 3):
            raise ValueError(f"fast_step=True needs the reduced or synthetic plant (its step is compiled whole), "
                             f"not the {plant.name} plant")
