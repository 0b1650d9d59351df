"""JAX set-up shared by the numerical core: float64, and a persistent compilation cache.

Importing ligsim enables float64 (results must be float64) and points JAX's persistent
compilation cache at a user cache folder, so a second run of the same command does not
compile again. Set ``LIGSIM_CACHE_DIR`` to move it, or to an empty string to disable it.
"""

from __future__ import annotations

import os
from pathlib import Path

import jax

jax.config.update("jax_enable_x64", True)


def _cache_dir() -> str:
    configured = os.environ.get("LIGSIM_CACHE_DIR")
    if configured is not None:
        return configured
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return str(Path(base) / "ligsim" / "jax")


_dir = _cache_dir()
if _dir:
    jax.config.update("jax_compilation_cache_dir", _dir)
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.2)
    jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)
