"""JAX set-up shared by the numerical core: float64, CPU threading, a compilation cache.

Importing ligsim enables float64 (results must be float64) and points JAX's persistent
compilation cache at a user cache folder, so a second run of the same command does not
compile again. Set ``LIGSIM_CACHE_DIR`` to move it, or to an empty string to disable it.

It also turns off XLA's intra-op threading of small matrix products on CPU
(``--xla_cpu_multi_thread_eigen=false``) unless ``XLA_FLAGS`` already sets it: ligsim's
batches are thousands of tiny products, which threads only slow down, and large batches are
split over the cores by the solver itself (15-30 % faster on benchmark 2b). This takes
effect only if no JAX computation ran before ligsim was imported.
"""

from __future__ import annotations

import os
from pathlib import Path

_EIGEN_FLAG = "--xla_cpu_multi_thread_eigen"
if _EIGEN_FLAG not in os.environ.get("XLA_FLAGS", ""):
    os.environ["XLA_FLAGS"] = f"{os.environ.get('XLA_FLAGS', '')} {_EIGEN_FLAG}=false".strip()

import jax  # noqa: E402  (XLA reads XLA_FLAGS when its CPU client starts)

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
