"""References of the 6-DOF env (``dof=6``) by name.

Names: the 3-D maneuver library's (:data:`rotorgym.mpc.maneuvers3d.LIBRARY_3D`:
``"coordinated_turn"``, ``"lateral_reposition"``, ``"slalom"``, ``"pirouette"``), planned on the
nominal 6-DOF reduced model (the reduced plant's own model and weights for the reduced plant) by
:func:`rotorgym.mpc.planning.planned_reference`, which keeps each plan in the disk cache. The
plan is solved on CasADi's virtual machine (``Planner(model)`` with ``compiled=False``): the
planner's compiled mode costs minutes of gcc on a machine's first use of the 6-DOF blocks
(3.4 min for the interval block's library, shared by every maneuver of the grid), which
building an env must never start. ``"trim_hold"``: 20 s of the plant's straight level trim at 60 kt and 100 m,
heading 0 (no planning; :func:`rotorgym.mpc.reference.trim_hold`, whose
:class:`~rotorgym.mpc.reference.TabulatedReference` also tabulates any other 13-state reference).
"""

from __future__ import annotations

import numpy as np

from rotorgym.interfaces import Plant, Reference
from rotorgym.mpc.maneuvers import LIBRARY as MANEUVERS_2D
from rotorgym.mpc.maneuvers3d import LIBRARY_3D
from rotorgym.mpc.reference import trim_hold
from rotorgym.reduced.conventions import N_Y6

TRIM_HOLD_DURATION_S = 20.0
MANEUVER_NAMES_6DOF = ("trim_hold", *sorted(LIBRARY_3D))


def make_reference6(maneuver: str | Reference, plant: Plant, airspeed_m_s: float, altitude_m: float) -> Reference:
    """The 6-DOF reference of ``maneuver`` (module docstring) for ``plant``; ``airspeed_m_s``,
    ``altitude_m``: the trim hold's condition. A reference object is taken as given (13 states).

    Raises
    ------
    ValueError : an unknown name, or a 2-D maneuver's name (it says so and names ``dof``).
    """
    from rotorgym.envs.plants6 import ReducedPlant6, default_model6
    from rotorgym.mpc.planning import planned_reference

    if not isinstance(maneuver, str):
        for attr in ("y_at", "u_at", "y", "u", "duration_s"):
            if not hasattr(maneuver, attr):
                raise ValueError(f"maneuver: a reference needs attribute {attr!r}")
        if np.shape(maneuver.y)[1:] != (N_Y6,):
            raise ValueError(f"maneuver: a dof=6 reference has {N_Y6} states, got y of shape {np.shape(maneuver.y)}")
        return maneuver
    if maneuver == "trim_hold":
        return trim_hold(plant.trim(airspeed_m_s, altitude_m), TRIM_HOLD_DURATION_S)
    if maneuver in LIBRARY_3D:
        if isinstance(plant, ReducedPlant6):
            return planned_reference(maneuver, plant.model, plant.p)
        return planned_reference(maneuver, default_model6())
    check_maneuver_name6(maneuver)
    raise AssertionError("unreachable")


def check_maneuver_name6(maneuver: object) -> None:
    """A ``ValueError`` for a name that is not a 6-DOF maneuver (the 2-D ones are named as such);
    objects pass (they are checked as references)."""
    if not isinstance(maneuver, str) or maneuver in MANEUVER_NAMES_6DOF:
        return
    if maneuver in MANEUVERS_2D:
        raise ValueError(f"maneuver {maneuver!r} is a longitudinal (dof=3) maneuver; with dof=6 choose one of "
                         f"{', '.join(MANEUVER_NAMES_6DOF)}")
    raise ValueError(f"unknown maneuver {maneuver!r} for dof=6; available: {', '.join(MANEUVER_NAMES_6DOF)}")
