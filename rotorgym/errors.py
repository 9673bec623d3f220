"""Exceptions shared across rotorgym's cores.

A diverged simulation raises :class:`SimulationDiverged` (or a subclass defined by a core,
such as the multibody engine's Newton failure) carrying the time and a reason; the
environment turns it into ``terminated=True`` with ``info["termination"]``.
"""

from __future__ import annotations


class SimulationDiverged(RuntimeError):
    """A simulation left its domain of validity or produced non-finite values.

    Attributes
    ----------
    time_s : simulation time of the failure (s).
    reason : short machine-readable reason, e.g. ``"non_finite_state"``.
    """

    def __init__(self, message: str, time_s: float, reason: str = "diverged") -> None:
        super().__init__(message)
        self.time_s = float(time_s)
        self.reason = reason


class TrimNotConverged(ValueError):
    """The comprehensive plant's trim did not converge (a ``ValueError``, as before it had a
    class of its own). The env's reset draws another vehicle variation when a varied vehicle
    does not trim (:meth:`rotorgym.envs.rotor_maneuver.RotorManeuverEnv.reset`)."""
