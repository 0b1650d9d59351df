"""Cold compile time of each study model's solver programs (issue 16, item 3).

For each model, in a fresh process with no disk cache: the time to trace and lower, then
the time XLA takes to compile,

* ``solve``: :func:`ligsim.solvers.equilibrium.solve_batch` for one chunk of 16 conditions
  (what ``solve_equilibrium`` runs);
* ``derive``: the batched equilibria with their implicit derivatives
  (:func:`ligsim.analysis.sensitivity.batch_derivatives`' program, 16 conditions): for
  ``knee-tka-balanced`` the squat's own program (its 15 parameters, the quadriceps tension
  solved), else one ligament stiffness;
* ``passive`` (the knee only): the passive protocol's program, flexion held by hand (no
  tension solved) and Newton globalized by the natural monotonicity test.

``--src DIR`` runs the same measurement with the ``ligsim`` package found in ``DIR`` (e.g.
the ``src`` of a worktree of an earlier commit), so before and after are measured by one
script on one machine, back to back. Run ``python benchmarks/bench_compile.py`` (``--help``).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
from pathlib import Path

from _sections import write_section

SECTION = "## Compile time per study model (issue 16, item 3)"
MODELS = ("bench-6dof", "ankle-ser", "knee-tka-balanced")
PROGRAMS = {"bench-6dof": ("solve", "derive"), "ankle-ser": ("solve", "derive"),
            "knee-tka-balanced": ("solve", "derive", "passive")}
N = 16


def _model(name: str):
    import ligsim

    if name == "bench-6dof":
        sys.path.insert(0, str(Path(__file__).parent))
        from bench_equilibrium import make_document

        return ligsim.Model.from_spec(make_document(), source="bench-6dof")
    if name == "knee-tka-balanced":
        from ligsim.studies import knee_tka

        return knee_tka.load_variant("balanced")
    return ligsim.load_model(name)


def measure(name: str, program: str) -> dict:
    """Trace + lower and XLA compile times (s) of one program, in this (fresh) process."""
    import time

    import jax.numpy as jnp
    import numpy as np

    import ligsim
    from ligsim.analysis import sensitivity
    from ligsim.parameters import Parameter
    from ligsim.solvers.equilibrium import SolverOptions, actuator_pairs, solve_batch
    from ligsim.solvers.newton import NewtonOptions

    ligsim.configure(cache_dir=None)
    model = _model(name)
    s = model.structure
    params = {k: jnp.asarray(v) for k, v in model.params.items()}
    knee = name == "knee-tka-balanced"
    actuators = {"quadriceps": "knee_flexion"} if knee and program != "passive" else None
    newton = NewtonOptions(globalization="natural" if program == "passive" else "residual")
    options = SolverOptions(1e-6, 1e-6, newton, actuator_pairs(model, actuators))
    n_unknowns = len(s.free) + len(options.actuators)
    x0 = jnp.zeros((N, n_unknowns))
    start = time.perf_counter()
    if program == "solve":
        q_base = jnp.tile(params["coordinate_value"], (N, 1))
        loads = jnp.tile(params["load_value"], (N, 1))
        lowered = solve_batch.lower(s, options, params, q_base, loads, x0)
    else:
        if knee:
            from ligsim.studies import knee_tka

            plist = knee_tka.parameter_set(model)
        else:
            first = next(e for e in s.element_names
                         if f"elements.{e}.law.stiffness" in model.parameters)
            plist = [Parameter(f"elements.{first}.law.stiffness")]
        columns = ((s.coordinate_names.index("knee_flexion"),) if knee else (), ())
        presc = jnp.zeros((N, len(columns[0])))
        lowered = sensitivity._solve_and_derive.lower(
            s, options, columns, sensitivity.parameter_applier(model, plist), params, presc,
            jnp.zeros((N, 0)), x0, jnp.zeros(len(plist)), jnp.asarray(60, jnp.int32))
    traced = time.perf_counter()
    lowered.compile()
    done = time.perf_counter()
    return {"trace_s": traced - start, "compile_s": done - traced,
            "unknowns": n_unknowns, "contacts": len(s.contacts), "numpy": np.__version__}


def run(src: str | None, models=MODELS) -> dict:
    env = dict(os.environ, LIGSIM_CACHE_DIR="")
    if src:
        env["PYTHONPATH"] = os.pathsep.join([str(Path(src).resolve()),
                                             env.get("PYTHONPATH", "")])
    rows = {}
    for name in models:
        for program in PROGRAMS[name]:
            out = subprocess.run([sys.executable, __file__, "--one", name, program], env=env,
                                 capture_output=True, text=True, check=True)
            rows[f"{name}/{program}"] = json.loads(out.stdout.strip().splitlines()[-1])
            print(name, program, rows[f"{name}/{program}"], file=sys.stderr)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--src", help="folder holding the ligsim package to measure")
    parser.add_argument("--before", help="folder holding the earlier ligsim package, measured "
                        "first (its column in the table)")
    parser.add_argument("--label", default="this tree", help="name of the measured column")
    parser.add_argument("--before-label", default="before")
    parser.add_argument("--no-write", action="store_true", help="print only")
    parser.add_argument("--models", nargs="+", choices=MODELS, default=MODELS)
    parser.add_argument("--one", nargs=2, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one:
        print(json.dumps(measure(*args.one)))
        return
    load0 = os.getloadavg()
    before = run(args.before, args.models) if args.before else None
    after = run(args.src, args.models)
    load1 = os.getloadavg()
    head = "| model | program | unknowns | contacts |"
    sep = "| --- | --- | --- | --- |"
    if before:
        head += f" {args.before_label}: trace + lower / XLA compile (s) |"
        sep += " --- |"
    head += f" {args.label}: trace + lower / XLA compile (s) |"
    sep += " --- |"
    lines = [head, sep]
    for key, row in after.items():
        name, program = key.split("/")
        cells = f"| {name} | {program} | {row['unknowns']} | {row['contacts']} |"
        if before:
            b = before[key]
            cells += f" {b['trace_s']:.1f} / {b['compile_s']:.1f} |"
        lines.append(cells + f" {row['trace_s']:.1f} / {row['compile_s']:.1f} |")
    text = "\n".join([
        SECTION, "",
        "`python benchmarks/bench_compile.py`: one fresh process per program, no disk cache "
        f"({N} conditions; `solve` is the chunk program of `solve_equilibrium`, `derive` the "
        "batched equilibria with their implicit derivatives, the knee squat's own program "
        "for knee-tka-balanced). Columns measured back to back on one machine"
        + (" (the earlier one first)." if before else "."), "",
        *lines, "",
        f"Machine: {os.cpu_count()} CPUs visible ({platform.machine()}, Python "
        f"{platform.python_version()}), load average (1, 5, 15 min) "
        f"{', '.join(f'{x:.1f}' for x in load0)} at start, "
        f"{', '.join(f'{x:.1f}' for x in load1)} at end. Goal of issue 16: every study's "
        "compile < 20 s.",
    ])
    print(text)
    if not args.no_write:
        write_section(SECTION, text)


if __name__ == "__main__":
    main()
