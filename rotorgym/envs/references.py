"""Reference trajectories y*(t), u*(t) that the environment's task tracks.

:class:`TabulatedReference` interpolates a planned trajectory linearly in time (the planner's
controls are piecewise linear, so this is exact for them) and holds the end values after the
end. :func:`trim_hold` builds the simplest reference: steady level flight at a trim point.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rotorgym import __version__
from rotorgym.cache import cache_dir, content_hash
from rotorgym.reduced.conventions import IVX, IX, N_U, N_Y, check_array
from rotorgym.reduced.trim import TrimResult
from rotorgym.vehicle import to_dict


@dataclass(frozen=True)
class Obstacle:
    """A vertical obstacle for drawing and clearance checks: ground-based wall of given height
    over ``[x_start_m, x_end_m]`` (m, earth frame)."""

    x_start_m: float
    x_end_m: float
    top_m: float


@dataclass(frozen=True)
class TabulatedReference:
    """Reference on a time grid.

    Attributes
    ----------
    times_s : (N + 1,) ascending, starting at 0; y : (N + 1, 7); u : (N + 1, 5);
    name : maneuver name; obstacle : optional obstacle; metadata : free-form (JSON-able).
    """

    times_s: NDArray[np.float64]
    y: NDArray[np.float64]
    u: NDArray[np.float64]
    name: str = "reference"
    obstacle: Obstacle | None = None
    metadata: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        t = check_array(self.times_s, "times_s", (None,))
        if t.size < 2 or t[0] != 0.0 or np.any(np.diff(t) <= 0):
            raise ValueError("times_s must be ascending, start at 0 and have at least 2 entries")
        check_array(self.y, "y", (t.size, N_Y))
        check_array(self.u, "u", (t.size, N_U))

    @property
    def duration_s(self) -> float:
        return float(self.times_s[-1])

    def _interp(self, table: NDArray[np.float64], t_s: ArrayLike) -> NDArray[np.float64]:
        t = np.clip(np.atleast_1d(np.asarray(t_s, float)), 0.0, self.duration_s)
        out = np.stack([np.interp(t, self.times_s, table[:, j]) for j in range(table.shape[1])], axis=1)
        # Past the end the vehicle keeps flying the final state: position advances.
        late = np.atleast_1d(np.asarray(t_s, float)) - self.duration_s
        if table.shape[1] == N_Y:
            out[:, IX] += np.maximum(late, 0.0) * self.y[-1, IVX]
        return out

    def y_at(self, t_s: ArrayLike) -> NDArray[np.float64]:
        """Reference states (len(t), 7) at times ``t_s`` (s)."""
        return self._interp(self.y, t_s)

    def u_at(self, t_s: ArrayLike) -> NDArray[np.float64]:
        """Reference controls (len(t), 5) at times ``t_s`` (s)."""
        return self._interp(self.u, t_s)


def trim_hold(trim: TrimResult, duration_s: float, n_nodes: int = 101) -> TabulatedReference:
    """Steady level flight at ``trim`` for ``duration_s`` seconds (x advances at vx)."""
    if not duration_s > 0:
        raise ValueError(f"duration_s must be > 0, got {duration_s}")
    t = np.linspace(0.0, duration_s, n_nodes)
    y = np.tile(trim.y, (n_nodes, 1))
    y[:, IX] = trim.y[IX] + t * trim.y[IVX]
    return TabulatedReference(t, y, np.tile(trim.u, (n_nodes, 1)), name="trim_hold",
                              metadata={"airspeed_m_s": trim.airspeed_m_s, "altitude_m": trim.altitude_m})


def _source_digest() -> str:
    """Hash of the planner's and the reduced model's source: a code change re-plans even when
    the version number has not moved (development installs)."""
    root = Path(__file__).resolve().parents[1]
    files = sorted([*root.joinpath("mpc").glob("*.py"), *root.joinpath("reduced").glob("*.py")])
    return content_hash(*[f.read_bytes() for f in files])


def planned_reference(name: str, model, p: NDArray[np.float64] | None = None,  # noqa: ANN001, ANN201
                      limits: dict | None = None, **spec_kwargs: float):
    """The maneuver ``name`` of :mod:`rotorgym.mpc.maneuvers` planned on ``model`` with weights
    ``p`` (default ``model.p0``), from the disk cache when the same plan was made before.
    ``limits`` overrides fields of the maneuver's :class:`rotorgym.mpc.spec.Limits` (e.g.
    ``{"control_margin_fraction": 0.1}``); ``spec_kwargs`` go to the library function.

    The cache key hashes the specification, the weights, the model's metadata (reference-model options,
    network architecture and scales), the vehicle and the software versions, so a changed
    input always re-plans. Returns a
    :class:`rotorgym.mpc.reference.ReferenceTrajectory`.
    """
    import casadi as ca

    from rotorgym.mpc.maneuvers import maneuver
    from rotorgym.mpc.planner import Planner
    from rotorgym.mpc.reference import ReferenceTrajectory

    spec = maneuver(name, **spec_kwargs)
    if limits:
        spec = replace(spec, limits=replace(spec.limits, **limits))
    pv = model.p0 if p is None else np.asarray(p, float)
    key = content_hash(spec.to_json(), pv.tobytes(), model.metadata(), to_dict(model.vehicle), ca.__version__,
                       __version__, _source_digest())
    path = cache_dir("references") / f"{name}_{key}"
    if path.with_suffix(".json").is_file() and path.with_suffix(".npz").is_file():
        try:
            return ReferenceTrajectory.load(path)
        except (ValueError, OSError, KeyError):
            pass  # unreadable entry: plan again and overwrite it
    ref = Planner(model).plan(spec, pv)
    ref.save(path)
    return ref


def obstacle_of(reference) -> Obstacle | None:  # noqa: ANN001
    """The obstacle of a planned reference's specification, as a ground-based wall."""
    spec = getattr(reference, "spec", None)
    obst = getattr(spec, "obstacle", None)
    if obst is None or getattr(obst, "height_m", 0.0) <= 0.0:
        return None
    z0 = float(reference.y[0, 1])
    return Obstacle(float(obst.distance_m), float(obst.distance_m + obst.width_m), z0 + float(obst.height_m))
