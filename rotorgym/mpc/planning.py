"""Planned references by maneuver name, with a disk cache of the plans.

:func:`planned_reference` plans a maneuver of :mod:`rotorgym.mpc.maneuvers` on a reduced model
(:class:`rotorgym.mpc.planner.Planner`), or one of :mod:`rotorgym.mpc.maneuvers3d` on the 6-DOF
model (:class:`~rotorgym.reduced.model6.ReducedModel6`), and keeps the result in the cache folder
(``$ROTORGYM_CACHE_DIR/references``), so the env, the MMSA and the benchmarks plan each
maneuver once per machine. The key hashes everything the plan depends on: the maneuver's
specification, the weights, the model's metadata (reference-model options, network
architecture and scales), the vehicle, the software versions and the source of the planner,
the reduced model and the shared aerodynamics, so any changed input re-plans.

An entry is verified before it is used (:meth:`ReferenceTrajectory.load` with the entry's key:
the JSON must name this key and match its own checksum, the ``.npz`` the SHA-256 the JSON
records). A damaged entry or another entry's files under this key is reported in one
:class:`~rotorgym.cache.CacheWarning` line and planned again (and overwritten); an entry
written before the checksums existed is planned again without a warning. A cache that cannot
be written gives one warning per process, and the plan is simply not saved.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from rotorgym import __version__, cache
from rotorgym.cache import cache_dir, content_hash
from rotorgym.mpc.maneuvers import maneuver
from rotorgym.mpc.maneuvers3d import maneuver3d
from rotorgym.mpc.planner import Planner
from rotorgym.mpc.reference import ReferenceTrajectory
from rotorgym.reduced.model import ReducedModel
from rotorgym.reduced.model6 import ReducedModel6
from rotorgym.vehicle import to_dict

# Plans made for tracking keep this fraction of each control's range (and of the power limit)
# free for the tracker: the control margin handling-qualities practice asks of a maneuver
# (MIL-H-8501A, ADS-33E-PRF), which a minimum-time plan on the reduced model otherwise uses up.
DEFAULT_PLAN_MARGIN = 0.1
_SOURCE_PACKAGES = ("mpc", "reduced", "aero")


def source_digest() -> str:
    """Hash of the source of the planner, the reduced model and the shared aerodynamics: a
    code change re-plans even when the version number has not moved (development installs)."""
    root = Path(__file__).resolve().parents[1]
    files = sorted(f for pkg in _SOURCE_PACKAGES for f in root.joinpath(pkg).glob("*.py"))
    return content_hash(*[f.read_bytes() for f in files])


def planned_reference(name: str, model: ReducedModel | ReducedModel6, p: NDArray[np.float64] | None = None,
                      limits: dict[str, Any] | None = None, **spec_kwargs: float) -> ReferenceTrajectory:
    """The maneuver ``name`` planned on ``model`` with weights ``p`` (default ``model.p0``),
    from the disk cache when the same plan was made before.

    Parameters
    ----------
    name : a maneuver of :data:`rotorgym.mpc.maneuvers.LIBRARY`, or of
        :data:`rotorgym.mpc.maneuvers3d.LIBRARY_3D` when ``model`` is the 6-DOF model.
    model : the reduced model to plan on. The plan is solved on CasADi's virtual machine
        (``Planner(model)``, never the compiled blocks: the 6-DOF planner's libraries cost
        minutes of gcc on a machine's first use (3.4 min for the interval block's), which no
        cached lookup may trigger).
    p : (n_p,) network weights (default ``model.p0``: the reference model alone).
    limits : overrides of fields of the maneuver's :class:`rotorgym.mpc.spec.ManeuverLimits`
        (e.g. ``{"control_margin_fraction": 0.1}``).
    spec_kwargs : arguments of the library function (e.g. ``height_m``).

    Raises
    ------
    ValueError : unknown maneuver or bad arguments. PlanningError : the planner failed.
    """
    spec = maneuver3d(name, **spec_kwargs) if isinstance(model, ReducedModel6) else maneuver(name, **spec_kwargs)
    if limits:
        spec = replace(spec, limits=replace(spec.limits, **limits))
    pv = model.p0 if p is None else np.asarray(p, float)
    key = content_hash(spec.to_json(), pv.tobytes(), model.metadata(), to_dict(model.vehicle), ca.__version__,
                       __version__, source_digest())
    folder = cache_dir("references")
    path = folder / f"{name}_{key}"
    if path.with_suffix(".npz").is_file():  # (a JSON alone is a save under way, or interrupted)
        try:
            if not path.with_suffix(".json").is_file():
                raise cache.Unverified(f"{path.name}.json is missing")
            return ReferenceTrajectory.load(path, key=path.name)
        except cache.Unverified:
            pass  # no checksum: written by an older rotorgym; planned again
        except (ValueError, OSError) as exc:
            cache.warn(f"cached plan {path.name} is not used: {exc}; planning it again", stacklevel=2)
    ref = Planner(model).plan(spec, pv)
    if cache.writable(folder):
        try:
            ref.save(path, key=path.name)
        except OSError as exc:  # e.g. a full disk
            cache.mark_unwritable(folder, exc)
    return ref
