"""Numba for the kernels, with a compiled-kernel cache keyed by the kernels' own sources.

Numba's cache is checked against the timestamp of the file that defines a kernel, not of the
files its inlined functions come from: change ``model/_equations.py`` and the kernels in
``integrate/`` would load stale machine code. And its default place, ``__pycache__`` beside the
sources, is not writable in a read-only site-packages. So the kernels import Numba from here:
unless ``NUMBA_CACHE_DIR`` is set, the cache lives in the user's cache folder
(``$XDG_CACHE_HOME`` or ``~/.cache``, else the temporary folder) under a name made from the
Numba version and a hash of every kernel source file, and any edit to any of them starts a
fresh cache.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

import numba as nb

# The kernels let LLVM fuse a multiply and an add into one fused multiply-add (one rounding
# instead of two), as C compilers do by default; nothing else of fast math (no reassociation,
# no approximate functions, NaN and infinity kept). Fusing makes the kernel (bench_kernel) 1.4x faster
# on an AVX-512 machine and 1.3x on AVX2 (``docs/performance.md``). The last bits of a state
# then differ from an unfused build, so a chaotic trajectory follows another path of the same
# attractor after some periods; periodic results agree to about 1e-14.
CONTRACT = {"contract"}

KERNEL_SOURCES = ("model/_layout.py", "model/_equations.py", "road/_pieces.py",
                  "integrate/_path.py", "integrate/_strobe.py", "integrate/_tangent.py",
                  "integrate/_jacobian.py", "integrate/_switches.py",
                  "integrate/_reference.py")  # fmt: skip


def kernel_digest() -> str:
    root = Path(__file__).parent
    h = hashlib.sha256(nb.__version__.encode())
    for name in KERNEL_SOURCES:
        h.update((root / name).read_bytes())
    return h.hexdigest()[:16]


def _writable(path: Path) -> bool:
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=path):
            pass
        return True
    except OSError:
        return False


def cache_dir() -> Path | None:
    """The folder the kernels are cached in (None: Numba's own choice, ``NUMBA_CACHE_DIR``)."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return None
    leaf = Path("ridechaos", "numba", kernel_digest())
    bases = [os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache", tempfile.gettempdir()]
    for base in bases:
        path = Path(base) / leaf
        if _writable(path):
            return path
    return None


_DIR = cache_dir()
if _DIR is not None:
    nb.config.CACHE_DIR = str(_DIR)

__all__ = ["CONTRACT", "nb", "cache_dir", "kernel_digest"]
