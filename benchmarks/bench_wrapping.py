"""Issue 17: wrapped path evaluation of the Lenhart 2015 knee, ligsim vs OpenSim 4.6.

76 Blankevoort strands, 30 of them wrapping (ellipsoids with OpenSim's discretization, one
cylinder), lengths at random knee poses (12 knee coordinates, the test's pose box):

* ligsim: ``element_lengths`` and ``element_geometry`` (lengths + moment arms about all 21
  coordinates, autodiff through the wraps) under ``jit`` + ``vmap`` over the batch; the
  first (compiling) call is timed apart.
* OpenSim 4.6, same process, same file (JAM contact classes removed): per pose, set the 12
  coordinates, ``realizePosition``, ``getLength`` of every strand — the loop a user writes.

Rounds interleave the two; the median and the spread (min–max) over rounds are reported.
Run: ``python benchmarks/bench_wrapping.py [--poses 2000] [--rounds 3]``. Writes the
section ``## Wrapped paths (issue 17)`` of ``BENCHMARKS.md``.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

import jax
import numpy as np
from _sections import write_section

import ligsim
from ligsim.model.kinematics import element_geometry, element_lengths
from ligsim.model.wrap_paths import with_ellipsoid_discretization

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from test_wrapping_lenhart_opensim import (
    KNEE,
    VENDOR,
    OpenSimKnee,
    random_poses,
    without_jam_contact,
)

SECTION = "## Wrapped paths (issue 17)"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--poses", type=int, default=2000)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    load = os.getloadavg()
    ref = OpenSimKnee(without_jam_contact(VENDOR, Path("/tmp/lenhart2015_nocontact.osim")))
    # OpenSim's ellipsoid discretization, as the importer maps it (the bundled model's is
    # smooth): the benchmark compares the same computation
    model = with_ellipsoid_discretization(ligsim.load_model("knee-lenhart2015"), "opensim")
    s, p = model.structure, {k: jax.numpy.asarray(v) for k, v in model.params.items()}
    cols = [s.coordinate_names.index(n) for n in KNEE]
    poses = random_poses(ref.defaults(), args.poses, seed=1)  # n + n/5 (lift-off box)
    n = len(poses)
    full = np.tile(np.asarray(p["coordinate_value"]), (n, 1))
    full[:, cols] = poses
    lengths = jax.jit(jax.vmap(lambda q: element_lengths(s, p, q)))
    geometry = jax.jit(jax.vmap(lambda q: element_geometry(s, p, q)))
    smooth = ligsim.load_model("knee-lenhart2015")  # the bundled, smooth ellipsoids
    ss, sp = smooth.structure, {k: jax.numpy.asarray(v) for k, v in smooth.params.items()}
    smooth_geometry = jax.jit(jax.vmap(lambda q: element_geometry(ss, sp, q)))
    jax.block_until_ready(smooth_geometry(full))
    t0 = time.perf_counter()
    jax.block_until_ready(lengths(full))
    compile_l = time.perf_counter() - t0
    t0 = time.perf_counter()
    jax.block_until_ready(geometry(full))
    compile_g = time.perf_counter() - t0
    n_os = min(n, 500)
    rates = {"ligsim lengths": [], "ligsim lengths + moment arms": [],
             "ligsim lengths + moment arms, smooth ellipsoids (bundled model)": [],
             "OpenSim lengths": []}
    for _ in range(args.rounds):
        t0 = time.perf_counter()
        jax.block_until_ready(lengths(full))
        rates["ligsim lengths"].append(n / (time.perf_counter() - t0))
        t0 = time.perf_counter()
        jax.block_until_ready(geometry(full))
        rates["ligsim lengths + moment arms"].append(n / (time.perf_counter() - t0))
        t0 = time.perf_counter()
        jax.block_until_ready(smooth_geometry(full))
        rates["ligsim lengths + moment arms, smooth ellipsoids (bundled model)"].append(
            n / (time.perf_counter() - t0))
        t0 = time.perf_counter()
        for q in poses[:n_os]:
            ref.lengths(q)
        rates["OpenSim lengths"].append(n_os / (time.perf_counter() - t0))
    base = np.median(rates["OpenSim lengths"])
    rows = [f"| {k} | {np.median(v):.4g} | {min(v):.4g}–{max(v):.4g} | "
            f"{np.median(v) / base:.3g} |" for k, v in rates.items()]
    text = "\n".join([
        SECTION, "",
        f"Lenhart 2015 knee (`knee-lenhart2015`): 76 strands, 30 wrapped; {n} random "
        f"knee poses per batch (OpenSim: {n_os} poses per round), {args.rounds} interleaved "
        f"rounds, median and min–max; {platform.processor() or platform.machine()}, "
        f"{os.cpu_count()} CPUs, load average before {load[0]:.2f}, after "
        f"{os.getloadavg()[0]:.2f}. Ellipsoids in OpenSim's discretization (as imported; "
        "the bundled model's are smooth). First (compiling) call: lengths "
        f"{compile_l:.1f} s, lengths + moment arms {compile_g:.1f} s.", "",
        "| path evaluation | poses/s | spread | vs OpenSim |", "|---|---|---|---|", *rows, "",
        "Equilibria/s of the knee's secondary coordinates: `## Lenhart knee passive "
        "flexion (issue 17)`; elastic-foundation contact per face: `## Elastic-foundation "
        "contact (issue 17)`.", ""])
    print(text)
    if not args.no_write:
        write_section(SECTION, text)


if __name__ == "__main__":
    main()
