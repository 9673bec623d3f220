"""A CasADi SX function compiled to evaluate several envs in lock step ("lanes"), for the batch.

CasADi's C code for a mapped function runs one env after the other, and one env's step is a
long chain of dependent divisions, square roots and products: the core waits on latencies
most of the time (about 1.2 ns an instruction). :func:`compile_lanes` writes C in which every
instruction of the function is applied to :data:`LANES` envs at once (``w[i][l]`` for lane
``l``), so the independent lanes fill the pipeline and gcc packs pairs of them into SSE2
instructions. Each lane performs exactly the operations CasADi's own C code performs for
that instruction (the same C expressions, e.g. ``2.*x`` for ``OP_TWICE``, ``fmax`` for
``OP_FMAX``), so a lane gives CasADi's bits (``tests/unit/envs/test_step_kernel.py``). The
envs can be split over cores with OpenMP (``threads``). The library is cached and verified like
:mod:`rotorgym.codegen`'s (SHA-256 sidecar, published by rename).

Only the operations the step kernel uses are written; a function with another one gets
``None`` (the caller falls back to CasADi's C code).
"""

from __future__ import annotations

import ctypes
import hashlib
import subprocess
import tempfile
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from rotorgym import cache, codegen

LANES = 4
_BINARY = {ca.OP_ADD: "{a}+{b}", ca.OP_SUB: "{a}-{b}", ca.OP_MUL: "{a}*{b}", ca.OP_DIV: "{a}/{b}",
           ca.OP_FMAX: "fmax({a},{b})", ca.OP_FMIN: "fmin({a},{b})", ca.OP_LE: "{a}<={b}", ca.OP_LT: "{a}<{b}",
           ca.OP_IF_ELSE_ZERO: "{a}?{b}:0", ca.OP_CONSTPOW: "pow({a},{b})", ca.OP_POW: "pow({a},{b})",
           ca.OP_ATAN2: "atan2({a},{b})", ca.OP_EQ: "{a}=={b}", ca.OP_NE: "{a}!={b}", ca.OP_AND: "{a}&&{b}",
           ca.OP_OR: "{a}||{b}"}
_UNARY = {ca.OP_TWICE: "2.*{a}", ca.OP_SQ: "{a}*{a}", ca.OP_SQRT: "sqrt({a})", ca.OP_COS: "cos({a})",
          ca.OP_SIN: "sin({a})", ca.OP_NOT: "!{a}", ca.OP_FABS: "fabs({a})", ca.OP_NEG: "-{a}",
          ca.OP_EXP: "exp({a})", ca.OP_LOG: "log({a})", ca.OP_TANH: "tanh({a})", ca.OP_TAN: "tan({a})",
          ca.OP_ATAN: "atan({a})", ca.OP_ASSIGN: "{a}", ca.OP_INV: "1./{a}"}


def _constant(value: float) -> str:
    if np.isnan(value):
        return "NAN"
    if np.isinf(value):
        return "INFINITY" if value > 0 else "-INFINITY"
    return repr(float(value))  # shortest repr: reads back as the same double


def lanes_source(fn: ca.Function) -> str | None:
    """C source of ``fn`` (an SX function) on :data:`LANES` envs per call of ``lanes``, and
    ``eval(arg, res, n)`` over ``n`` envs (a multiple of LANES; env ``e``'s input ``i`` at
    ``arg[i][e * nnz_in(i)]``, outputs likewise); None if ``fn`` uses an operation not written here.

    A work variable is a GCC vector of LANES doubles: ``+ - * /`` act lane by lane in the
    vector extension itself (IEEE, as the scalar code), everything else goes through small
    inline helpers that apply CasADi's scalar C expression to each lane (a vector comparison
    would give -1, not CasADi's 1). Straight-line code: gcc compiles it about as fast as
    CasADi's own (loops per instruction took it many minutes).
    """
    nnz_in = [fn.nnz_in(i) for i in range(fn.n_in())]
    nnz_out = [fn.nnz_out(i) for i in range(fn.n_out())]
    native = {ca.OP_ADD: "+", ca.OP_SUB: "-", ca.OP_MUL: "*", ca.OP_DIV: "/"}
    used: dict[str, str] = {}
    body = []
    for k in range(fn.n_instructions()):
        op, out, ins = fn.instruction_id(k), fn.instruction_output(k), fn.instruction_input(k)
        if op == ca.OP_INPUT:
            body.append(f"  LOAD(w{out[0]}, {ins[0]}, {nnz_in[ins[0]]}, {ins[1]});")
        elif op == ca.OP_OUTPUT:
            body.append(f"  STORE(w{ins[0]}, {out[0]}, {nnz_out[out[0]]}, {out[1]});")
        elif op == ca.OP_CONST:
            c = _constant(fn.instruction_constant(k))
            body.append(f"  w{out[0]} = (v){{{', '.join([c] * LANES)}}};")
        elif op in native:
            body.append(f"  w{out[0]} = w{ins[0]} {native[op]} w{ins[1]};")
        elif op in _BINARY:
            name = f"b{op}"
            used[name] = _BINARY[op].format(a="a[l]", b="b[l]")
            body.append(f"  w{out[0]} = {name}(w{ins[0]}, w{ins[1]});")
        elif op in _UNARY:
            name = f"u{op}"
            used[name] = _UNARY[op].format(a="a[l]")
            body.append(f"  w{out[0]} = {name}(w{ins[0]});")
        else:
            return None
    helpers = []
    for name, expr in used.items():
        params = "v a, v b" if name.startswith("b") else "v a"
        helpers.append(f"static inline v {name}({params}) {{ v r; int l; for (l = 0; l < L; ++l) r[l] = ({expr}); "
                       "return r; }")
    n_w = max(fn.sz_w(), 1)
    return "\n".join([
        "#include <math.h>", "#ifdef _OPENMP", "#include <omp.h>", "#endif", f"#define L {LANES}",
        "typedef double v __attribute__((vector_size(8 * L)));",
        "#define LOAD(x, i, m, k) do { int l_; for (l_ = 0; l_ < L; ++l_) x[l_] = arg[i][(e0 + l_) * m + k]; }"
        " while (0)",
        "#define STORE(x, i, m, k) do { int l_; for (l_ = 0; l_ < L; ++l_) res[i][(e0 + l_) * m + k] = x[l_]; }"
        " while (0)",
        *helpers,
        "static void lanes(const double* const* arg, double* const* res, long e0) {",
        "  v " + ", ".join(f"w{i}" for i in range(n_w)) + ";", *body, "}",
        "void eval(const double* const* arg, double* const* res, long n, int threads) {",
        "  long e0;", "  #pragma omp parallel for schedule(static) num_threads(threads) if(threads > 1)",
        "  for (e0 = 0; e0 < n; e0 += L) lanes(arg, res, e0);", "}", ""])


def compile_lanes(fn: ca.Function, flags: tuple[str, ...]) -> Path | None:
    """The cached library of :func:`lanes_source` (compiled now if absent), or None (no
    compiler, an unwritten operation, a failed compile: the caller uses CasADi's C code)."""
    cc = codegen.compiler_available()
    source = lanes_source(fn) if cc is not None else None
    if cc is None or source is None:
        return None
    key = hashlib.sha256("\n".join([source, cc, " ".join(flags)]).encode()).hexdigest()[:20]
    home = codegen.cache_dir()
    lib = home / f"{fn.name()}_lanes_{key}.so"
    if codegen.verified_library(lib) is not None:
        return lib
    try:
        home.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=home) as tmp:
            Path(tmp, "lanes.c").write_text(source)
            subprocess.run([cc, *flags, "lanes.c", "-o", "lib.so", "-lm"], check=True, cwd=tmp, capture_output=True)
            codegen._publish(Path(tmp) / "lib.so", lib)
    except (OSError, subprocess.CalledProcessError):
        return None
    return lib if cache.checksum_problem(lib) is None else None


class LanesFunction:
    """A :func:`compile_lanes` library bound to NumPy buffers for ``n_envs`` envs.

    :attr:`args` and :attr:`res` are flat float64 arrays, env after env (padded to a multiple
    of :data:`LANES`: the padding envs compute on zeros and are never read). ``threads`` > 1
    splits the envs over that many OpenMP threads: about that much faster on idle cores, and
    much slower on cores other processes keep busy (OpenMP's threads wait for each other).
    """

    def __init__(self, fn: ca.Function, lib: Path, n_envs: int, threads: int = 1) -> None:
        self.n_padded = -(-int(n_envs) // LANES) * LANES
        self.threads = int(threads)
        self._lib = ctypes.CDLL(str(lib))
        self._eval: Any = self._lib.eval
        self._eval.restype = None
        self._eval.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_long, ctypes.c_int]
        self.args: list[NDArray[np.float64]] = [np.zeros(self.n_padded * fn.nnz_in(i)) for i in range(fn.n_in())]
        self.res: list[NDArray[np.float64]] = [np.zeros(self.n_padded * fn.nnz_out(i)) for i in range(fn.n_out())]
        ptr = ctypes.POINTER(ctypes.c_double)
        self._arg_p = (ptr * len(self.args))(*[a.ctypes.data_as(ptr) for a in self.args])
        self._res_p = (ptr * len(self.res))(*[r.ctypes.data_as(ptr) for r in self.res])

    def _eval_all(self) -> None:
        self._eval(ctypes.cast(self._arg_p, ctypes.c_void_p), ctypes.cast(self._res_p, ctypes.c_void_p),
                   self.n_padded, self.threads)
