"""Compile CasADi functions with the system C compiler, cached on disk by a content hash.

One cache for every part of rotorgym (the multibody windows, the transcription blocks of
planner and tracker). The generated C source, the CasADi version, the compiler and its
flags are hashed; the shared library lives in ``$ROTORGYM_CACHE_DIR/codegen`` (default
``~/.cache/rotorgym/codegen``) under that hash, so an unchanged expression is compiled once
per machine. CasADi's own ``jit`` would recompile on every build. Without a compiler (or
with ``ROTORGYM_COMPILE=0``) the function runs on CasADi's virtual machine instead.

``background=True`` starts the compiler as a detached process and returns at once: the
function runs on the virtual machine until the library appears in the cache, then on the
library (:class:`BackgroundCompiled`). The compile outlives the Python process, so even a
short first run leaves the cache filled for the next one; a lock file keeps concurrent
processes (e.g. vectorized env workers) from compiling the same function twice.

Verification before loading. ``casadi.external`` maps the library into the process: a
truncated file kills it with SIGBUS, a damaged one fails or misbehaves. So nothing is loaded
that has not been verified: each library ``<name>_<key>.so`` has a sidecar
``<name>_<key>.so.sha256`` with the SHA-256 of the bytes the compiler wrote, and a library is
loaded only when the SHA-256 of the file equals it (about a millisecond per megabyte, a
fraction of what ``casadi.external`` itself takes). Both ways of compiling publish in the
order of :mod:`rotorgym.cache`: the compiler writes a temporary file in the cache folder and
exits successfully, the file is hashed, the sidecar is written atomically, and only then is
the library moved to its final name with ``os.replace`` (never written in place). In the
background this is one detached Python process (this interpreter, standard library only:
:data:`_JOB`) that runs the compiler, hashes its output, writes the sidecar and moves the
library into place; the process waiting for it (:class:`BackgroundCompiled`) loads the
library only once the file verifies. So a file under the final name is always a complete
compiler output, and a half-written, truncated, bit-flipped or empty library, or one without
a sidecar, never verifies and is never loaded. :func:`compile_function` reports a mismatch
in one :class:`~rotorgym.cache.CacheWarning` line, removes the library and compiles it
again. Libraries compiled by rotorgym before the sidecars existed have none: they are
treated as unverified and recompiled once, without a warning (like a library of a new key).
The compiler runs in a folder of its own on a relative source name, so
two compiles of one function give the same bytes. An unwritable cache does not stop the
build: verified libraries already there are loaded, new ones are compiled into a per-process
temporary folder (one warning per process).

A background compile holds a lock file so that concurrent processes compile a function once:
:mod:`rotorgym.compile_lock` says when a lock may be taken over.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np

from rotorgym import cache
from rotorgym.compile_lock import acquire_lock
from rotorgym.io import atomic_write

DEFAULT_FLAGS: tuple[str, ...] = ("-O2", "-fPIC", "-shared")
NATIVE_FLAG = "-march=native"


@functools.cache
def native_target(cc: str) -> str | None:
    """What ``-march=native`` means to ``cc`` on this machine, or ``None`` if ``cc`` cannot say.

    The answer (``cc -march=native -Q --help=target``: the CPU name and every instruction-set
    switch it turns on) goes into the cache key of a library compiled with ``-march=native``,
    so a cache folder shared between machines never loads a library built for another CPU
    (which would die on an illegal instruction). A compiler that cannot print it (clang) does
    not get ``-march=native`` (:func:`effective_flags`).
    """
    try:
        out = subprocess.run([cc, NATIVE_FLAG, "-Q", "--help=target"], capture_output=True, text=True,
                             timeout=60, check=True).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    return out if "-march=" in out else None


def effective_flags(cc: str, flags: tuple[str, ...]) -> tuple[tuple[str, ...], str]:
    """The flags to compile with and the text they add to the cache key.

    ``-march=native`` stays only where :func:`native_target` resolves it, and then the resolved
    target is part of the key; other flags pass unchanged (their text is the key).
    """
    if NATIVE_FLAG not in flags:
        return flags, " ".join(flags)
    target = native_target(cc)
    if target is None:
        kept = tuple(f for f in flags if f != NATIVE_FLAG)
        return kept, " ".join(kept)
    return flags, " ".join(flags) + "\n" + target


def cache_dir() -> Path:
    """Directory of compiled functions: ``$ROTORGYM_CACHE_DIR/codegen`` (see :mod:`rotorgym.cache`)."""
    return cache.cache_dir("codegen")


def compiler_available() -> str | None:
    """Path of the C compiler (``$CC`` or ``gcc``), or ``None`` if absent or disabled."""
    if os.environ.get("ROTORGYM_COMPILE", "1").strip().lower() in ("0", "false", "no", "off"):
        return None
    return shutil.which(os.environ.get("CC", "gcc"))


def compile_function(fn: ca.Function, flags: tuple[str, ...] = DEFAULT_FLAGS,
                     directory: Path | None = None, background: bool = False) -> Any:
    """Return a compiled equivalent of ``fn`` (or ``fn`` itself if compiling is impossible).

    Parameters
    ----------
    fn : casadi.Function
        Any code-generatable function.
    flags : tuple of str
        Compiler flags (part of the cache key).
    directory : path, optional
        Cache folder (default :func:`cache_dir`).
    background : bool
        If the library is not cached yet, compile it in a detached process and return a
        :class:`BackgroundCompiled` (``fn`` on the virtual machine until the library exists).

    Returns
    -------
    casadi.Function or BackgroundCompiled
        ``casadi.external`` loaded from the cached shared library, same signature as ``fn``.
    """
    if not isinstance(fn, ca.Function):
        raise TypeError("fn must be a casadi.Function")
    cc = compiler_available()
    if cc is None:
        return fn
    flags, flags_key = effective_flags(cc, flags)
    source, name = _source_and_name(fn, cc, flags_key)
    home = Path(directory) if directory is not None else cache_dir()
    folder = home
    found = verified_library(home / name)
    if found is None and not cache.writable(home):
        try:
            folder = cache.memory_dir("codegen")
        except OSError as exc:
            warnings.warn(f"no folder to compile {fn.name()} into, using CasADi's VM: {exc}", UserWarning,
                          stacklevel=2)
            return fn
        found = verified_library(folder / name)
    if found is not None:
        return ca.external(fn.name(), str(found))
    lib = folder / name
    if background:
        try:
            _start_background_compile(source, lib, cc, flags)
        except OSError as exc:
            warnings.warn(f"background compile of {fn.name()} failed to start, using CasADi's VM: {exc}",
                          UserWarning, stacklevel=2)
            return fn
        return BackgroundCompiled(fn, lib)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=folder) as tmp:
            Path(tmp, f"{fn.name()}.c").write_text(source)
            # relative names: the object records the source file name, and this keeps it the same
            subprocess.run([cc, *flags, f"{fn.name()}.c", "-o", "lib.so", "-lm"], check=True, cwd=tmp,
                           capture_output=True, text=True)
            _publish(Path(tmp) / "lib.so", lib)
    except (OSError, subprocess.CalledProcessError) as exc:
        detail = getattr(exc, "stderr", "") or str(exc)
        warnings.warn(f"compiling {fn.name()} failed, using CasADi's VM: {detail[:500]}",
                      UserWarning, stacklevel=2)
        return fn
    return ca.external(fn.name(), str(lib))


def _source_and_name(fn: ca.Function, cc: str, flags_key: str) -> tuple[str, str]:
    """The C source of ``fn`` and the file name of its library (the hash of source, CasADi
    version, compiler and flags: ``flags_key`` from :func:`effective_flags`)."""
    gen = ca.CodeGenerator(f"{fn.name()}.c", {"with_header": False})
    gen.add(fn)
    source = gen.dump()
    key = hashlib.sha256("\n".join([source, ca.__version__, cc, flags_key]).encode()).hexdigest()[:20]
    return source, f"{fn.name()}_{key}.so"


def library_path(fn: ca.Function, flags: tuple[str, ...] = DEFAULT_FLAGS,
                 directory: Path | None = None) -> Path | None:
    """Where :func:`compile_function` keeps the library of ``fn`` in the cache (``None`` without
    a compiler)."""
    cc = compiler_available()
    if cc is None:
        return None
    return (Path(directory) if directory is not None else cache_dir()) / _source_and_name(
        fn, cc, effective_flags(cc, flags)[1])[1]


def verified_library(lib: Path) -> Path | None:
    """``lib`` if it exists and matches its checksum; ``None`` if it is absent, has no sidecar
    (older versions), or does not verify (then it is reported in one
    :class:`~rotorgym.cache.CacheWarning` line and removed); the caller compiles it again."""
    if not lib.is_file():
        return None
    if not cache.sidecar(lib).exists():
        # compiled by an older rotorgym: unverified, so compiled again, silently; left in place
        # for processes of that version until the new library replaces it
        return None
    problem = cache.checksum_problem(lib)
    if problem is None:
        return lib
    cache.warn(f"compiled library {lib} is not used: {problem}; compiling it again", stacklevel=3)
    cache.discard(lib, cache.sidecar(lib))
    return None


def _publish(compiled: Path, lib: Path) -> None:
    """Hash ``compiled`` (a complete compiler output), write ``lib``'s sidecar, move it to ``lib``."""
    digest = cache.sha256_file(compiled)
    text = cache.sidecar_text(digest, lib)
    atomic_write(cache.sidecar(lib), lambda fh: fh.write(text.encode()))
    os.replace(compiled, lib)


# The detached background compile: standard library only, run by this interpreter with -I, so it
# needs nothing importable. It takes the lock as its own (pid, start time), runs the compiler in
# its folder, then publishes as _publish (sidecar first, then os.replace), and cleans up.
_JOB = r"""
import hashlib, json, os, shutil, subprocess, sys, tempfile, time
command, work, lib, lock = json.loads(sys.argv[1]), sys.argv[2], sys.argv[3], sys.argv[4]

def start_time(pid):
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[19]
    except (OSError, IndexError):
        return None

def write_atomic(path, text):
    fd, part = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", suffix=".tmp",
                                dir=os.path.dirname(path))
    with os.fdopen(fd, "w") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())
    os.chmod(part, 0o644)
    os.replace(part, path)

try:
    write_atomic(lock, json.dumps({"pid": os.getpid(), "start": start_time(os.getpid()), "time": time.time()}))
    if subprocess.run(command, cwd=work).returncode == 0:
        out = os.path.join(work, "lib.so")
        h = hashlib.sha256()
        with open(out, "rb") as fh:
            for block in iter(lambda: fh.read(1 << 20), b""):
                h.update(block)
        write_atomic(lib + ".sha256", h.hexdigest() + "  " + os.path.basename(lib) + "\n")
        os.replace(out, lib)
finally:
    try:
        os.unlink(lock)
    except OSError:
        pass
    shutil.rmtree(work, ignore_errors=True)
"""


def _start_background_compile(source: str, lib: Path, cc: str, flags: tuple[str, ...]) -> None:
    """Start the detached compile of ``source`` into ``lib`` (:data:`_JOB`); no-op while
    another live process holds ``lib``'s lock file."""
    lib.parent.mkdir(parents=True, exist_ok=True)
    lock = lib.with_suffix(".lock")
    if not acquire_lock(lock):
        return  # someone is compiling it
    try:
        if not sys.executable:
            raise OSError("no Python interpreter to run the compile (sys.executable is empty)")
        work = Path(tempfile.mkdtemp(prefix=f".{lib.stem}.", dir=lib.parent))
        stem = lib.stem.rsplit("_", 1)[0]
        (work / f"{stem}.c").write_text(source)
        command = [cc, *flags, f"{stem}.c", "-o", "lib.so", "-lm"]
        log = lib.with_suffix(".log")  # the compiler's messages, should it fail
        # sh puts the job in the background and exits at once: nothing of it stays a child of
        # this process (no zombie, no Popen still running at exit)
        launcher = 'log=$1; shift; "$@" > "$log" 2>&1 < /dev/null &'
        subprocess.run(["sh", "-c", launcher, "sh", str(log), sys.executable, "-I", "-c", _JOB,
                        json.dumps(command), str(work), str(lib), str(lock)],
                       capture_output=True, text=True, check=True, start_new_session=True)
    except (OSError, subprocess.CalledProcessError):
        lock.unlink(missing_ok=True)
        raise


class BackgroundCompiled:
    """A CasADi function whose compiled library is being built in the background.

    Calls run ``fn`` on CasADi's virtual machine until the library appears in the cache and
    verifies against its checksum (checked at most every ``poll_s``), then the library;
    :attr:`compiled` says which. Both evaluate the same expression graph in the same order,
    so results agree to rounding. Other attribute lookups go to the function in use.
    """

    def __init__(self, fn: ca.Function, lib: Path, poll_s: float = 0.5) -> None:
        self._fn, self._lib, self._poll_s = fn, Path(lib), float(poll_s)
        self._next_check = 0.0
        self._external: ca.Function | None = None
        self._rejected: tuple[Any, ...] | None = None  # the files last found not to verify

    @property
    def compiled(self) -> bool:
        """``True`` once calls run on the compiled library."""
        self._check()
        return self._external is not None

    def _check(self) -> None:
        if self._external is None and time.monotonic() >= self._next_check:
            self._next_check = time.monotonic() + self._poll_s
            if self._lib.is_file():
                try:
                    state = tuple((s.st_ino, s.st_size, s.st_mtime_ns) for s in
                                  (self._lib.stat(), cache.sidecar(self._lib).stat()))
                except OSError:
                    return  # the sidecar is written first, so this is someone's cleanup
                if state != self._rejected:
                    if cache.checksum_problem(self._lib) is None:
                        self._external = ca.external(self._fn.name(), str(self._lib))
                    else:  # never loaded; a later compile_function reports and rebuilds it
                        self._rejected = state

    def current(self) -> ca.Function:
        """The function calls run on now (the library once it exists)."""
        self._check()
        return self._external or self._fn

    def __call__(self, *args: Any) -> Any:
        return self.current()(*args)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._external or self._fn, name)


class BufferedFunction:
    """A CasADi function evaluated in place on preallocated NumPy arrays.

    Calling a CasADi function with NumPy arguments converts every element through SWIG
    (some 35 ns each: 3.5 ms for a 45 x 2250 input); CasADi's ``Function.buffer`` binds
    memory once instead. Fill :attr:`args` (flat, column-major nonzeros of each dense
    input), call, read :attr:`res` (overwritten by the next call: copy what you keep).
    ``call(*arrays)`` copies the arrays in first (``np.ravel``: C order, so a C-ordered
    2-D array arrives as its transpose in CasADi's column-major layout). A
    :class:`BackgroundCompiled` function is re-bound when its library arrives.
    """

    def __init__(self, fn: Any) -> None:
        self._source = fn
        f = self._target()
        self.args = [np.zeros(f.nnz_in(i)) for i in range(f.n_in())]
        self.res = [np.zeros(f.nnz_out(i)) for i in range(f.n_out())]
        self._bound: ca.Function | None = None
        self._bind()

    def _target(self) -> ca.Function:
        return self._source.current() if isinstance(self._source, BackgroundCompiled) else self._source

    def _bind(self) -> None:
        f = self._target()
        self._buf, self._eval = f.buffer()
        for i, a in enumerate(self.args):
            self._buf.set_arg(i, memoryview(a))  # type: ignore[arg-type]  # ndarray is a buffer
        for i, r in enumerate(self.res):
            self._buf.set_res(i, memoryview(r))  # type: ignore[arg-type]
        self._bound = f

    def __call__(self, *arrays: Any) -> list[np.ndarray]:
        for dst, src in zip(self.args, arrays):
            dst[:] = np.ravel(src)
        if self._target() is not self._bound:
            self._bind()
        self._eval()
        return self.res

    def stats(self) -> dict:
        """The last evaluation's statistics (e.g. a ``conic``'s ``success``)."""
        return self._buf.stats()
