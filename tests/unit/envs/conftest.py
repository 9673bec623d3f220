"""Checks shared by the 2-D and 6-DOF task tests."""

import numpy as np
import pytest


def _check_step_references(tk):
    """The env's one-pass reference evaluation (``step_references``) gives the bytes of
    evaluating the window's and the next observation's references apart, also past the
    maneuver's end, and ``observation_from`` on them gives ``observation``'s bytes."""
    for t0 in (0.0, 1.3, tk.duration_s - 0.1, tk.duration_s + 0.7):
        grid = t0 + np.linspace(0.0, 0.2, 21)
        window, next_obs = tk.step_references(grid)
        assert window.tobytes() == tk.reference_at(grid).tobytes()
        assert next_obs.tobytes() == tk.reference_at(float(grid[-1]) + tk._observation_times_s).tobytes()
        y, u = tk.y_trim + 0.1, tk.u_trim + 0.01
        assert tk.observation_from(float(grid[-1]), y, u, next_obs).tobytes() == \
            tk.observation(float(grid[-1]), y, u).tobytes()


@pytest.fixture
def check_step_references():
    return _check_step_references
