"""Compiled CasADi functions: background compilation and buffered calls give the VM's numbers."""

from __future__ import annotations

import time

import casadi as ca
import numpy as np
import pytest

from rotorgym.codegen import BackgroundCompiled, BufferedFunction, compile_function, compiler_available

needs_cc = pytest.mark.skipif(compiler_available() is None, reason="no C compiler")


def _function(name: str) -> ca.Function:
    x, p = ca.SX.sym("x", 3), ca.SX.sym("p", 2, 2)
    return ca.Function(name, [x, p], [ca.sin(x) * p[0, 1] + ca.exp(x[0]), ca.mtimes(p, x[:2])])


@needs_cc
def test_background_compile_switches_to_the_library_with_identical_results(tmp_path, monkeypatch):
    monkeypatch.setenv("ROTORGYM_CACHE_DIR", str(tmp_path))
    fn = _function("bg_identical")
    bg = compile_function(fn, background=True)
    assert isinstance(bg, BackgroundCompiled)
    args = (np.array([0.3, -1.2, 2.0]), np.array([[1.0, 2.0], [3.0, 4.0]]))
    vm = [np.array(o) for o in fn(*args)]
    deadline = time.monotonic() + 60.0
    while not bg.compiled and time.monotonic() < deadline:
        time.sleep(0.2)
    assert bg.compiled
    # same expression graph, same operation order, no FMA contraction: bit for bit
    assert all(np.array_equal(a, np.array(b)) for a, b in zip(vm, bg(*args)))
    assert not list((tmp_path / "codegen").glob("*.lock"))  # the compile cleaned up
    again = compile_function(fn, background=True)  # cached now: loaded, not recompiled
    assert not isinstance(again, BackgroundCompiled)


def test_buffered_function_matches_a_direct_call():
    fn = _function("buffered")
    buf = BufferedFunction(fn)
    x, p = np.array([0.1, 0.2, 0.3]), np.array([[1.0, -2.0], [0.5, 4.0]])
    buf.args[0][:] = x
    buf.args[1][:] = p.ravel(order="F")  # dense inputs: column-major nonzeros
    out = buf()
    direct = fn(x, p)
    assert np.array_equal(out[0], np.array(direct[0]).ravel())
    assert np.array_equal(out[1], np.array(direct[1]).ravel())


def test_native_flags_key_the_library_by_the_resolved_cpu(tmp_path):
    """``-march=native`` is resolved into the cache key (a shared cache never loads another CPU's
    library); a compiler that cannot say what it means compiles without it."""
    from rotorgym.codegen import NATIVE_FLAG, effective_flags, native_target

    plain = ("-O2", "-fPIC", "-shared")
    assert effective_flags("gcc", plain) == (plain, "-O2 -fPIC -shared")  # other keys unchanged
    missing = str(tmp_path / "no-such-cc")
    assert native_target(missing) is None
    assert effective_flags(missing, ("-O2", NATIVE_FLAG)) == (("-O2",), "-O2")
    cc = compiler_available()
    if cc is None or native_target(cc) is None:
        pytest.skip("no compiler that resolves -march=native")
    flags, key = effective_flags(cc, ("-O2", NATIVE_FLAG))
    assert flags == ("-O2", NATIVE_FLAG)
    assert key.startswith("-O2 -march=native\n") and "-march=" in key.split("\n", 1)[1]


@needs_cc
def test_native_compile_matches_the_vm(tmp_path, monkeypatch):
    """A block compiled with the MPC's flags (-march=native: fused multiply-adds) agrees with the
    VM to rounding, and a second build loads the cached library."""
    from rotorgym.codegen import library_path
    from rotorgym.mpc.transcription import BLOCK_FLAGS

    monkeypatch.setenv("ROTORGYM_CACHE_DIR", str(tmp_path))
    fn = _function("native_block")
    lib = compile_function(fn, flags=BLOCK_FLAGS)
    path = library_path(fn, flags=BLOCK_FLAGS)
    assert path is not None and path.exists()
    assert path != library_path(fn)  # another key than the default flags'
    args = (np.array([0.3, -1.2, 2.0]), np.array([[1.0, 2.0], [3.0, 4.0]]))
    for a, b in zip(fn(*args), lib(*args)):
        np.testing.assert_allclose(np.array(b), np.array(a), rtol=1e-14, atol=1e-14)
    before = path.stat().st_mtime_ns
    compile_function(fn, flags=BLOCK_FLAGS)
    assert path.stat().st_mtime_ns == before
