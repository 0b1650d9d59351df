"""Equilibria/s of the Lenhart 2015 knee's 11 secondary coordinates (issue 17).

``python benchmarks/bench_lenhart_passive.py`` runs the bundled protocol
``knee-lenhart2015-passive`` on ``knee-lenhart2015`` (knee flexion prescribed, 0-90° in
10° increments; the other 5 tibiofemoral and 6 patellofemoral coordinates free under
ligaments, wrapping, cartilage contact on the meshes and muscle tone) in a fresh process
and writes the ``## Lenhart knee passive flexion (issue 17)`` section of BENCHMARKS.md: the
wall time of each increment (its equilibrium, solved from the previous one), Newton's
iterations, and the first increment's time with compilation.

No baseline: the reference implementation (OpenSim JAM's forsim/COMAK, dynamic, with the
Millard muscles) is not installable from PyPI, and a NumPy Newton with the same contact and
wrapping derivatives is not something a user would write; the rates are reported as they
are.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np
from _sections import write_section

import ligsim

SECTION = "## Lenhart knee passive flexion (issue 17)"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    ligsim.configure()
    t0 = time.perf_counter()
    model = ligsim.load_model("knee-lenhart2015")
    load = time.perf_counter() - t0
    protocol = ligsim.load_protocol("knee-lenhart2015-passive")
    marks = [time.perf_counter()]
    ds = ligsim.run_protocol(model, protocol, on_fail="flag",
                             progress=lambda *_: marks.append(time.perf_counter()))
    times = np.diff(marks)
    flex = np.degrees(ds.q.sel(coordinate="knee_flex_r").values)
    status, iters = ds.status.values, ds.iterations.values
    rows = [f"| {f:.0f} | {s:.0f} | {i:.0f} | {t:.1f} |"
            for f, s, i, t in zip(flex, status, iters, times, strict=True)]
    warm = times[1:][status[1:] == 0]
    text = "\n".join([
        SECTION, "",
        "`python benchmarks/bench_lenhart_passive.py` — `ligsim run knee-lenhart2015 "
        "knee-lenhart2015-passive` in one fresh process (disk cache as configured; "
        f"model load {load:.1f} s): 11 free coordinates, 76 ligament strands (30 "
        "wrapped, smooth ellipsoids), 11 muscle-tone cables, two elastic-foundation "
        "contacts (8602 tibia and 6052 patella faces casting rays onto 29 782 femur "
        "faces). Each increment is one equilibrium solved from the previous one; the "
        "first includes compilation. Tolerances 0.1 N / 0.001 N·m (the protocol's rule). "
        f"Machine: {platform.machine()}, {os.cpu_count()} CPUs, float64. No baseline "
        "(see the script's docstring).", "",
        "| knee flexion (deg) | status (0 = converged) | Newton iterations | wall time (s) |",
        "|---|---|---|---|", *rows, "",
        f"Converged increments after the first: {warm.size}, median {np.median(warm):.1f} s "
        f"[{warm.min():.1f}–{warm.max():.1f}] each, i.e. {1 / np.median(warm):.3f} "
        "equilibria/s; the cost per Newton iteration is dominated by the contact's ray "
        "search (every casting face tests a fixed set of candidate femur triangles) and "
        "the second derivatives of the wrapped paths." if warm.size else
        "No increment after the first converged.",
    ])
    print(text)
    if not args.no_write:
        write_section(SECTION, text)


if __name__ == "__main__":
    main()
