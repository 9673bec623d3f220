"""Settings of an MMSA run (:class:`MMSAConfig`) and the key that decides whether a run
folder can be resumed."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace
from typing import Any

from rotorgym.cache import content_hash
from rotorgym.mpc.agent import CLOSED_LOOP_ADAPTATION, CLOSED_LOOP_DEFECT, MPCAgentConfig
from rotorgym.mpc.maneuvers3d import LIBRARY_3D
from rotorgym.mpc.planning import DEFAULT_PLAN_MARGIN
from rotorgym.mpc.tracker import TrackerConfig
from rotorgym.reduced.adaptation import AdaptationConfig
from rotorgym.reduced.defect import DefectConfig
from rotorgym.reduced.model import REFERENCE_PRESETS
from rotorgym.reduced.reference_model import check_reference_options

# reference-model options added after the first run folders were written: at their defaults
# they are left out of the key, so those folders still resume
_LATER_OPTIONS = ("tail_rotor", "blade_torsion")
# the same for the vehicle variation, added later still: left out of the key when zero
_LATER_ZERO = ("mass_variation", "cg_variation_m")


@dataclass(frozen=True)
class MMSAConfig:
    """Settings of a run.

    Attributes
    ----------
    maneuver : library maneuver name; plant : env plant ("comprehensive", "synthetic", ...).
    passes : maximum number of trackings of the maneuver.
    adaptive : learn on line (False: reference-only MPC, the comparison baseline).
    replan : re-plan with the adapted model when a pass improves the airspeed RMS error by
        less than ``stall_tolerance`` (fraction); max_replans : re-planning limit.
    plan_margin : ``ManeuverLimits.control_margin_fraction`` of every plan the run makes
        (default :data:`rotorgym.mpc.planning.DEFAULT_PLAN_MARGIN`; 0: plans to the vehicle's limits).
    seed : env seed.
    compiled : compile the MPC's derivative code (disk-cached).
    tracker, adaptation, defect : the MPC's, the learning's and the neural defect's settings
        (defaults: :class:`rotorgym.mpc.agent.MPCAgentConfig`'s).
    airframe, tail_rotor, blade_torsion : the reference model's options (``ReducedModel(...)``;
        presets: :data:`rotorgym.reduced.model.REFERENCE_PRESETS`). They are the MPC's model only:
        the env's ``"reduced"`` and ``"synthetic"`` plants stay built on the paper's reference
        model (the env does not depend on the agent).
    mass_variation, cg_variation_m : the env's vehicle variation (relative std of the gross mass,
        std of the CG shift in m, drawn from ``seed``: every pass flies the same vehicle; the
        plant's envelope is checked by the env). Default 0: the nominal vehicle.

    A maneuver of :data:`rotorgym.mpc.maneuvers3d.LIBRARY_3D` flies in 3-D (:attr:`dof` 6): the
    env's ``dof=6`` and the 6-DOF reduced model (:class:`~rotorgym.reduced.model6.ReducedModel6`,
    ``blade_torsion`` "collective"); the run key is the 2-D one's form (the maneuver names it).
    """

    maneuver: str = "obstacle_avoidance"
    plant: str = "comprehensive"
    passes: int = 4
    adaptive: bool = True
    replan: bool = True
    stall_tolerance: float = 0.10
    max_replans: int = 1
    plan_margin: float = DEFAULT_PLAN_MARGIN
    seed: int = 0
    compiled: bool = True
    tracker: TrackerConfig = field(default_factory=lambda: TrackerConfig(real_time_iteration=True))
    adaptation: AdaptationConfig = field(default_factory=lambda: CLOSED_LOOP_ADAPTATION)
    defect: DefectConfig = field(default_factory=lambda: CLOSED_LOOP_DEFECT)
    airframe: str = "uniform_downwash"
    tail_rotor: str = "in_plane"
    blade_torsion: str = "collective"
    mass_variation: float = 0.0
    cg_variation_m: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.passes, int) or self.passes < 1:
            raise ValueError(f"passes must be a positive integer, got {self.passes!r}")
        if not 0 <= self.stall_tolerance < 1:
            raise ValueError(f"stall_tolerance must be in [0, 1), got {self.stall_tolerance}")
        check_reference_options(airframe=self.airframe, tail_rotor=self.tail_rotor, blade_torsion=self.blade_torsion)
        for name in _LATER_ZERO:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 <= value < float("inf"):
                raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")

    @property
    def dof(self) -> int:
        """6 for a maneuver of :data:`rotorgym.mpc.maneuvers3d.LIBRARY_3D`, else 3 (longitudinal)."""
        return 6 if self.maneuver in LIBRARY_3D else 3

    def agent_config(self) -> MPCAgentConfig:
        """The MPC agent this run flies: its tracker compiled as ``compiled`` says, learning when
        ``adaptive``, started from the raw plant outputs (the paper's ``y(T0) = h(x(T0))``)."""
        return MPCAgentConfig(tracker=replace(self.tracker, compiled=self.compiled),
                              adaptation=self.adaptation if self.adaptive else None, defect=self.defect,
                              feedback="raw")

    def key(self) -> str:
        """Hash of the settings a run's passes depend on; a run folder resumes only under the same
        key. The number of passes is not among them, so a finished run can be extended."""
        settings = self._settings()
        del settings["passes"]
        return content_hash("mmsa-2", settings)

    def legacy_keys(self) -> set[str]:
        """The keys run folders written before format 2 had for these settings (they hashed the
        number of passes too: any of 1-200)."""
        settings = self._settings()
        return {content_hash({**settings, "passes": n}) for n in range(1, 201)}

    def _settings(self) -> dict[str, Any]:
        settings = asdict(self)
        del settings["tracker"]["threads"]  # the same numbers on any number of threads
        paper = dict(REFERENCE_PRESETS["paper"])
        for name in _LATER_OPTIONS:
            if settings[name] == paper[name]:
                del settings[name]
        for name in _LATER_ZERO:
            if settings[name] == 0:
                del settings[name]
        return settings
