"""Where compiled kernels are cached, keyed by the source that produced them.

numba's on-disk cache (``cache=True``) checks the time stamp of the file that
defines a function, not of the files whose kernels it calls: after an edit to
``aero.py`` the cached ``plant_output`` of ``kernel.py`` (and the fused loop
that inlines it) would still run the old equation.  windftc therefore puts
numba's cache in a folder named after a hash of every kernel package's
source (the loop generator ``windftc_interfaces/fused.py`` among them), so any
edit that can change machine code gets fresh machine code, and an unchanged
tree (or an edit of the command layer only: cli, reports, bench) reuses it.

Imported by each kernel package's ``__init__`` before numba compiles
anything; ``NUMBA_CACHE_DIR`` set by the user wins.
"""
from __future__ import annotations

import hashlib
import os
from pathlib import Path

#: Packages whose modules define kernels or constants compiled into them: every file counts.
KERNEL_PACKAGES = ("windftc_interfaces", "windftc_plant", "windftc_faults", "windftc_control")


def _package_dirs():
    import importlib.util

    for name in KERNEL_PACKAGES:
        spec = importlib.util.find_spec(name)
        if spec is not None and spec.submodule_search_locations:
            yield from ((name, Path(p)) for p in spec.submodule_search_locations)


def source_digest() -> str:
    """Hash of the Python sources that compiled code depends on (16 hex digits)."""
    h = hashlib.sha1()
    for name, d in sorted(set(_package_dirs())):
        for f in sorted(d.rglob("*.py")):
            try:
                h.update(str(f.relative_to(d)).encode())
                h.update(f.read_bytes())
            except OSError:
                continue
    return h.hexdigest()[:16]


def cache_root() -> Path:
    """``$WINDFTC_CACHE`` or ``$XDG_CACHE_HOME/windftc`` (default ``~/.cache/windftc``)."""
    base = os.environ.get("WINDFTC_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "windftc")
    return Path(base)


_DIGEST = None


def digest() -> str:
    global _DIGEST
    if _DIGEST is None:
        _DIGEST = source_digest()
    return _DIGEST


def kernel_cache_dir() -> Path:
    """The numba cache folder of this source tree."""
    return cache_root() / "numba" / digest()


def configure() -> None:
    """Point numba's cache at :func:`kernel_cache_dir` unless the user chose one."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    d = str(kernel_cache_dir())
    os.environ["NUMBA_CACHE_DIR"] = d
    import sys

    cfg = sys.modules.get("numba.core.config")
    if cfg is not None:  # numba already imported: its config was read; set it directly
        cfg.CACHE_DIR = d


configure()
