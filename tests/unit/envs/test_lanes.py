"""The lock-step C code (envs/lanes.py) gives CasADi's bits, lane by lane, for every
operation it writes, on a batch that is not a multiple of the lane width."""

import casadi as ca
import numpy as np
import pytest

from rotorgym import codegen
from rotorgym.envs.lanes import LANES, LanesFunction, compile_lanes, lanes_source
from rotorgym.envs.step_kernel import LANES_FLAGS

pytestmark = pytest.mark.skipif(codegen.compiler_available() is None, reason="no C compiler")


def _function() -> ca.Function:
    x, y = ca.SX.sym("x", 3), ca.SX.sym("y", 2)
    a = ca.sqrt(ca.fabs(x[0]) + 1.5) / (x[1] ** 2 + 0.3) - 2 * x[2]
    b = ca.if_else(x[0] <= y[0], ca.sin(x[1]), ca.cos(y[1])) + ca.fmin(x[2], y[0]) * ca.fmax(x[1], y[1])
    c = ca.if_else(x[1] < y[1], (x[0] ** 2 + 1.0) ** 0.37, -x[2]) + ca.logic_not(x[0] < 0.0)
    return ca.Function("lanes_probe", [x, y], [ca.vertcat(a, b), c])


def test_lanes_give_casadis_bits_on_a_ragged_batch(tmp_path, monkeypatch):
    monkeypatch.setenv("ROTORGYM_CACHE_DIR", str(tmp_path))
    fn = _function()
    lib = compile_lanes(fn, LANES_FLAGS)
    assert lib is not None
    n = LANES + 2
    batch = LanesFunction(fn, lib, n)
    rng = np.random.default_rng(0)
    x, y = rng.normal(size=(n, 3)), rng.normal(size=(n, 2))
    x[0, 0] = y[0, 0]  # a tie for the comparison
    batch.args[0][:x.size], batch.args[1][:y.size] = x.ravel(), y.ravel()
    batch._eval_all()
    compiled = codegen.compile_function(fn)
    for e in range(n):
        want = [np.asarray(v).ravel() for v in compiled(x[e], y[e])]
        assert batch.res[0][2 * e:2 * e + 2].tobytes() == want[0].tobytes()
        assert batch.res[1][e:e + 1].tobytes() == want[1].tobytes()


def test_an_operation_it_does_not_write_falls_back():
    x = ca.SX.sym("x")
    assert lanes_source(ca.Function("f", [x], [ca.erf(x)])) is None
