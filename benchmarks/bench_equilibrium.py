"""Benchmark (b) of issue 2: batched quasi-static equilibria of a 6-DOF joint.

A tibia on a 6-DOF joint to ground (3 translations, then 3 body-fixed rotations x-y-z), every
coordinate free with a linear FDK stiffness, 12 Blankevoort ligaments, under 1000 random load
cases (a force at the tibial origin and a moment, both in ground). ligsim solves all cases in
one batched ``solve_equilibrium`` call; the baseline is what a user would write without it: a
NumPy residual (ligament wrench mapped onto the joint axes) and ``scipy.optimize.root``
(``method='hybr'``, finite-difference Jacobian) per case. Both start from the neutral pose.

The model is synthetic: every number is an illustrative assumption chosen to look like a knee
(ligaments 30–60 mm, 1–5 kN per unit strain), not a published value.

Run ``python benchmarks/bench_equilibrium.py`` (``--help`` for options). The JAX persistent
compilation cache is disabled here so that the first-call compile time is the cold one.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time
from pathlib import Path

from _sections import write_section

os.environ["LIGSIM_CACHE_DIR"] = ""  # cold compile: measure it, do not reuse it

import numpy as np
import xarray as xr
from numpy_newton import BatchedJoint
from numpy_newton import solve as numpy_newton_solve
from scipy.optimize import root

import ligsim

ligsim.configure()  # the compilation cache and XLA flag of the ligsim command

SECTION = "## Equilibrium (issue 2b)"
N_LIGAMENTS = 12
K_TRANSLATION = 2.0e4  # N/m, FDK stiffness of each translation (assumption)
K_ROTATION = 20.0  # N·m/rad, FDK stiffness of each rotation (assumption)
COORDS = ("tx", "ty", "tz", "rx", "ry", "rz")


def make_document(seed: int = 0) -> dict:
    """The benchmark model as a plain model document (SI units)."""
    rng = np.random.default_rng(seed)
    coordinates = {}
    for name in COORDS:
        kind = "translation" if name[0] == "t" else "rotation"
        k = K_TRANSLATION if kind == "translation" else K_ROTATION
        coordinates[name] = {"type": kind, "axis": name[1], "mode": "free",
                             "stiffness": {"law": "linear", "stiffness": k, "neutral": 0.0}}
    elements = {}
    for i in range(N_LIGAMENTS):
        top = [rng.uniform(-0.03, 0.03), rng.uniform(0.01, 0.03), rng.uniform(-0.04, 0.04)]
        bottom = [rng.uniform(-0.03, 0.03), rng.uniform(-0.03, -0.01), rng.uniform(-0.04, 0.04)]
        elements[f"lig{i:02d}"] = {
            "path": [{"body": "ground", "position": top}, {"body": "tibia", "position": bottom}],
            "law": {"type": "Blankevoort1991", "stiffness": float(rng.uniform(1000, 5000)),
                    "eps_l": 0.03},
            "reference_strain": float(rng.uniform(0.01, 0.05)),
        }
    loads = {}
    for axis, vec in zip("xyz", np.eye(3), strict=True):
        loads[f"f{axis}"] = {"kind": "force", "body": "tibia", "direction": vec.tolist()}
        loads[f"m{axis}"] = {"kind": "moment", "body": "tibia", "direction": vec.tolist()}
    return {
        "name": "bench-6dof",
        "description": "Synthetic 6-DOF joint with 12 Blankevoort ligaments (benchmark only).",
        "units": {"length": "m", "angle": "rad", "force": "N", "moment": "N*m"},
        "bodies": ["tibia"],
        "joints": {"joint": {"parent": "ground", "child": "tibia", "coordinates": coordinates}},
        "elements": elements,
        "loads": loads,
        "metadata": {"sources": {"all": "ASSUMPTION: synthetic benchmark model"}},
    }


def load_cases(n: int, seed: int = 1) -> np.ndarray:
    """Random loads (n, 6): fx, fy, fz (N) in ±40 N and mx, my, mz (N·m) in ±2 N·m."""
    rng = np.random.default_rng(seed)
    return np.hstack([rng.uniform(-40.0, 40.0, (n, 3)), rng.uniform(-2.0, 2.0, (n, 3))])


# ------------------------------------------------------------------- NumPy baseline


class NumpyJoint:
    """The same joint written directly in NumPy, as a user would without ligsim."""

    def __init__(self, doc: dict) -> None:
        elements = list(doc["elements"].values())
        self.ground = np.array([e["path"][0]["position"] for e in elements])
        self.local = np.array([e["path"][1]["position"] for e in elements])
        self.k = np.array([e["law"]["stiffness"] for e in elements])
        self.eps_l = np.array([e["law"]["eps_l"] for e in elements])
        strain_r = np.array([e["reference_strain"] for e in elements])
        self.stiff = np.array([K_TRANSLATION] * 3 + [K_ROTATION] * 3)
        self.slack = 1.0  # placeholder so that _lengths can run at the reference pose
        self.slack = self._lengths(np.zeros(6))[0] / (1.0 + strain_r)

    @staticmethod
    def _rotation(a: float, b: float, c: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        ca, sa, cb, sb, cc, sc = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(c), np.sin(c)
        rx = np.array([[1, 0, 0], [0, ca, -sa], [0, sa, ca]])
        ry = np.array([[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]])
        rz = np.array([[cc, -sc, 0], [sc, cc, 0], [0, 0, 1]])
        return rx, ry, rz

    def _lengths(self, q: np.ndarray):
        rx, ry, rz = self._rotation(*q[3:])
        rot = rx @ ry @ rz
        points = q[:3] + self.local @ rot.T
        span = self.ground - points
        return np.linalg.norm(span, axis=1), span, points, (rx, ry)

    def residual(self, q: np.ndarray, load: np.ndarray) -> np.ndarray:
        """Generalized forces on (tx, ty, tz, rx, ry, rz): N and N·m."""
        length, span, points, (rx, ry) = self._lengths(q)
        strain = length / self.slack - 1.0
        toe = self.k * strain**2 / (4.0 * self.eps_l)
        linear = self.k * (strain - self.eps_l)
        tension = np.where(strain <= 0, 0.0, np.where(strain <= 2 * self.eps_l, toe, linear))
        f = (tension / length)[:, None] * span  # force of each ligament on the tibia
        force = f.sum(axis=0) + load[:3]
        moment = np.cross(points - q[:3], f).sum(axis=0) + load[3:]
        # Body-fixed x-y-z: the joint axes in ground are x, Rx y and Rx Ry z.
        axes = np.stack([np.array([1.0, 0, 0]), rx[:, 1], (rx @ ry)[:, 2]])
        return np.concatenate([force, axes @ moment]) - self.stiff * q


def scipy_solve(joint: NumpyJoint, loads: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    q = np.zeros_like(loads)
    ok = np.zeros(len(loads), bool)
    for i, load in enumerate(loads):
        sol = root(joint.residual, np.zeros(6), args=(load,), method="hybr")
        q[i], ok[i] = sol.x, sol.success
    return q, ok


# ---------------------------------------------------------------------------- run


def ligsim_solve(model: ligsim.Model, loads: np.ndarray) -> xr.Dataset:
    names = model.structure.load_names
    return ligsim.solve_equilibrium(model, loads={n: loads[:, i] for i, n in enumerate(names)})


def _time_core(model: ligsim.Model, ordered: np.ndarray, repeats: int) -> float:
    """Median time of the compiled ``solve_batch`` alone (no argument checks, no record)."""
    import jax

    from ligsim.solvers.equilibrium import SolverOptions, condition_arrays, solve_batch

    names = model.structure.load_names
    q_base, values, x0 = condition_arrays(
        model, None, {n: ordered[:, i] for i, n in enumerate(names)}, None)
    params = {k: jax.numpy.asarray(v) for k, v in model.params.items()}
    times = []
    for _ in range(repeats + 1):  # the first call compiles this entry point (same options)
        start = time.perf_counter()
        jax.block_until_ready(solve_batch(model.structure, SolverOptions(), params, q_base,
                                          values, x0))
        times.append(time.perf_counter() - start)
    return statistics.median(times[1:])


def _time_pieces(model: ligsim.Model, ordered: np.ndarray,
                 repeats: int) -> tuple[float, float, float]:
    """Per-case time (s): batched residual, closed-form residual + tangent (what Newton
    evaluates), and the tangent by forward-mode autodiff (for comparison)."""
    import jax

    from ligsim.model.kinematics import slack_lengths
    from ligsim.model.statics import forces_and_stiffness, generalized_forces

    s = model.structure
    params = {k: jax.numpy.asarray(v) for k, v in model.params.items()}
    slack = slack_lengths(s, params)
    q = np.random.default_rng(2).normal(0.0, 0.002, (len(ordered), 6))

    def residual(x, values):
        return generalized_forces(s, params, x, values, slack)

    def linearized(x, values):
        return forces_and_stiffness(s, params, x, values, slack)

    out = []
    for fn in (jax.vmap(residual), jax.vmap(linearized), jax.vmap(jax.jacfwd(residual))):
        fn = jax.jit(fn)
        jax.block_until_ready(fn(q, ordered))
        times = []
        for _ in range(repeats):
            start = time.perf_counter()
            jax.block_until_ready(fn(q, ordered))
            times.append(time.perf_counter() - start)
        out.append(statistics.median(times) / len(ordered))
    return out[0], out[1], out[2]


def run(n_cases: int, n_scipy: int, repeats: int) -> dict:
    doc = make_document()
    model = ligsim.Model.from_spec(doc, source="bench-6dof")
    assert model.structure.load_names == ("fx", "mx", "fy", "my", "fz", "mz")
    loads = load_cases(n_cases)
    ordered = loads[:, [0, 3, 1, 4, 2, 5]]  # fx, mx, fy, my, fz, mz: the model's load order

    load_start = os.getloadavg()
    start = time.perf_counter()
    eq = ligsim_solve(model, ordered)
    first_call = time.perf_counter() - start
    # Interleave ligsim calls with chunks of the SciPy loop, so that both see the same load
    # from other jobs on a shared machine.
    joint = NumpyJoint(doc)
    batched = BatchedJoint(joint.ground, joint.local, joint.k, joint.eps_l, joint.slack,
                           joint.stiff)
    chunks = np.array_split(np.arange(n_scipy), repeats)
    times, numpy_times, scipy_time = [], [], 0.0
    vs_numpy, vs_scipy = [], []
    q_scipy, ok = np.zeros((n_scipy, 6)), np.zeros(n_scipy, bool)
    for chunk in chunks:
        start = time.perf_counter()
        eq = ligsim_solve(model, ordered)
        times.append(time.perf_counter() - start)
        start = time.perf_counter()
        q_numpy, numpy_ok, numpy_iterations = numpy_newton_solve(batched, loads.T)
        numpy_times.append(time.perf_counter() - start)
        start = time.perf_counter()
        q_scipy[chunk], ok[chunk] = scipy_solve(joint, loads[chunk])
        chunk_time = time.perf_counter() - start
        scipy_time += chunk_time
        vs_numpy.append(numpy_times[-1] / times[-1])
        vs_scipy.append(chunk_time / len(chunk) * n_cases / times[-1])
    ligsim_time = statistics.median(times)
    core_time = _time_core(model, ordered, repeats)
    residual_time, tangent_time, autodiff_time = _time_pieces(model, ordered, repeats)

    q_ligsim = eq.q.values[:n_scipy]
    residual_of_ligsim = np.array([joint.residual(q, f) for q, f in zip(q_ligsim, loads[:n_scipy],
                                                                        strict=True)])
    return {
        "n_cases": n_cases, "n_scipy": n_scipy, "repeats": repeats,
        "load_start": load_start, "load_end": os.getloadavg(),
        "first_call_s": first_call, "ligsim_s": ligsim_time, "ligsim_all_s": times,
        "core_s": core_time, "residual_s": residual_time, "tangent_s": tangent_time,
        "autodiff_tangent_s": autodiff_time,
        "scipy_s": scipy_time,
        "numpy_s": statistics.median(numpy_times), "vs_numpy": vs_numpy, "vs_scipy": vs_scipy,
        "numpy_converged": int(numpy_ok.sum()),
        "numpy_max_dq": float(np.max(np.abs(q_numpy.T - eq.q.values))),
        "numpy_same_iterations": bool(np.array_equal(numpy_iterations, eq.iterations.values)),
        "ligsim_rate": n_cases / ligsim_time, "scipy_rate": n_scipy / scipy_time,
        "numpy_rate": n_cases / statistics.median(numpy_times),
        "converged": int(eq.converged.values.sum()), "scipy_success": int(ok.sum()),
        "iterations_mean": float(eq.iterations.mean()), "iterations_max": int(eq.iterations.max()),
        "max_dq": float(np.max(np.abs(q_ligsim - q_scipy))),
        "max_numpy_residual_at_ligsim": float(np.max(np.abs(residual_of_ligsim))),
        "slack_agree": float(np.max(np.abs(eq.slack_length.values - joint.slack))),
        "max_rotation_rad": float(np.max(np.abs(eq.q.values[:, 3:]))),
        "max_translation_m": float(np.max(np.abs(eq.q.values[:, :3]))),
    }


def _child(n: int, core: int | None) -> None:
    """In a fresh process: solve ``n`` cases twice, print first (compile + solve) and second
    wall times (s) and the peak resident memory (MB) as JSON. ``core`` pins the process to one
    CPU (the solver then uses one thread)."""
    import json
    import resource

    if core is not None:
        os.sched_setaffinity(0, {core})
    model = ligsim.Model.from_spec(make_document(), source="bench-6dof")
    ordered = load_cases(n, seed=7)[:, [0, 3, 1, 4, 2, 5]]
    times = []
    for _ in range(2):
        start = time.perf_counter()
        ligsim_solve(model, ordered)
        times.append(time.perf_counter() - start)
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(json.dumps({"first": times[0], "warm": times[1], "rss_mb": rss}))


def _spawn(n: int, core: int | None = None):
    import subprocess

    args = [sys.executable, __file__, "--child", str(n)] + ([] if core is None else
                                                           ["--core", str(core)])
    return subprocess.Popen(args, stdout=subprocess.PIPE, text=True)


def _collect(proc) -> dict:
    import json

    out, _ = proc.communicate()
    return json.loads(out.strip().splitlines()[-1])


def scaling(sizes: list[int]) -> str:
    """Throughput and peak memory from 1e3 to 1e5+ conditions (one fresh process each, the
    solver's threads), then the largest size as two single-core processes of half each."""
    rows = ["| conditions | how | first call (s) | warm (s) | solves/s warm | peak RSS (MB) | "
            "load |", "| --- | --- | --- | --- | --- | --- | --- |"]
    for n in sizes:
        r = _collect(_spawn(n))
        rows.append(f"| {n:,} | 1 process, {os.cpu_count()} threads | {r['first']:.1f} | "
                    f"{r['warm']:.2f} | {n / r['warm']:,.0f} | {r['rss_mb']:.0f} | "
                    f"{os.getloadavg()[0]:.1f} |")
    n = sizes[-1]
    procs = [_spawn(n // 2, core) for core in range(2)]
    rs = [_collect(p) for p in procs]
    rows.append(f"| {n:,} | 2 processes (1 core each, n/2 each) | "
                f"{max(r['first'] for r in rs):.1f} | {max(r['warm'] for r in rs):.2f} | "
                f"{n / max(r['warm'] for r in rs):,.0f} | "
                f"{sum(r['rss_mb'] for r in rs):.0f} (both) | {os.getloadavg()[0]:.1f} |")
    return "\n".join(rows)


def _spread(ratios: list[float]) -> str:
    return (f"**{statistics.median(ratios):,.2f}×** (median of {len(ratios)} interleaved rounds; "
            f"range {min(ratios):,.2f}–{max(ratios):,.2f}×)")


def report(r: dict) -> str:
    cpu = f"{os.cpu_count()} CPU cores visible ({platform.machine()}, Python "
    cpu += f"{platform.python_version()}, JAX float64)"
    load = (", load average (1, 5, 15 min) " + ", ".join(f"{x:.1f}" for x in r["load_start"])
            + " at start, " + ", ".join(f"{x:.1f}" for x in r["load_end"]) + " at end")
    return "\n".join([
        SECTION,
        "",
        "`python benchmarks/bench_equilibrium.py`: quasi-static equilibria of a synthetic 6-DOF "
        "joint (3 translations + 3 rotations, all free, linear FDK stiffness on each) with 12 "
        f"Blankevoort ligaments under {r['n_cases']} random load cases (force ±40 N at the "
        "tibial origin, moment ±2 N·m, both in ground), from the neutral pose. ligsim: one "
        "batched `solve_equilibrium` call (tolerances 1e-6 N and 1e-6 N·m). Baseline: a NumPy "
        "residual (ligament wrench on the joint axes) and `scipy.optimize.root(method='hybr')` "
        f"with its finite-difference Jacobian, one case at a time ({r['n_scipy']} cases). "
        "Strongest baseline: the same joint as a batched NumPy damped Newton "
        "(`benchmarks/numpy_newton.py`: batch on the last axis, closed-form Jacobian, "
        "ligsim's step limits, line search and damping, converged cases dropped), all "
        f"{r['n_cases']} cases at once.",
        "",
        "| measure | value |",
        "| --- | --- |",
        f"| ligsim, batched | {r['ligsim_rate']:,.0f} solves/s ({r['ligsim_s'] * 1e3:.1f} ms for "
        f"{r['n_cases']}, median of {r['repeats']}) |",
        f"| of which compiled `solve_batch` | {r['n_cases'] / r['core_s']:,.0f} solves/s "
        f"({r['core_s'] * 1e3:.1f} ms) |",
        f"| ligsim residual / residual + closed-form tangent / autodiff tangent, batched | "
        f"{r['residual_s'] * 1e6:.1f} / {r['tangent_s'] * 1e6:.1f} / "
        f"{r['autodiff_tangent_s'] * 1e6:.1f} µs per case |",
        f"| SciPy `root` per case | {r['scipy_rate']:,.0f} solves/s ({r['scipy_s']:.2f} s for "
        f"{r['n_scipy']}) |",
        f"| batched NumPy Newton | {r['numpy_rate']:,.0f} solves/s ({r['numpy_s'] * 1e3:.1f} ms "
        f"for {r['n_cases']}, median) |",
        f"| ratio ligsim / batched NumPy Newton | {_spread(r['vs_numpy'])} (goal ≥ 4×) |",
        f"| ratio ligsim / SciPy | {_spread(r['vs_scipy'])} |",
        f"| first call (trace + cold compile + solve) | {r['first_call_s']:.1f} s |",
        f"| converged | ligsim {r['converged']}/{r['n_cases']}, SciPy {r['scipy_success']}/"
        f"{r['n_scipy']} |",
        f"| Newton iterations | mean {r['iterations_mean']:.1f}, max {r['iterations_max']} |",
        f"| agreement | max \\|q_ligsim − q_scipy\\| = {r['max_dq']:.1e} (m or rad); NumPy "
        f"residual at ligsim's solutions ≤ {r['max_numpy_residual_at_ligsim']:.1e} N or N·m; "
        f"NumPy Newton: {r['numpy_converged']}/{r['n_cases']} converged, max \\|Δq\\| "
        f"{r['numpy_max_dq']:.1e}, "
        f"{'the same' if r['numpy_same_iterations'] else 'different'} iteration counts |",
        "",
        f"Machine: {cpu}{load}. Goals of issue 16: ≥ 100 000 solves/s on 2 cores "
        f"({'met' if r['ligsim_rate'] >= 1e5 else 'not met'}) and ≥ 4× the batched NumPy "
        f"Newton ({'met' if statistics.median(r['vs_numpy']) >= 4 else 'not met'}) in this "
        "run. Absolute rates depend on what else the machine runs (the load averages); "
        "ligsim calls, NumPy Newton calls and chunks of the SciPy loop are interleaved so "
        "that the ratios compare like with like. "
        "Largest pose reached: "
        f"{r['max_translation_m'] * 1e3:.1f} mm, {np.degrees(r['max_rotation_rad']):.1f}°. "
        "Where the time goes: an iteration linearizes once, at its trial point (a full "
        "step, here every step, accepts it; a backtracked one linearizes once more where it "
        "ended): residual and closed-form tangent together "
        f"({r['tangent_s'] / r['residual_s']:.1f}× the residual's cost; body wrenches and "
        "coordinate twists, `ligsim.model.statics`, segment incidence as static gathers), "
        "then the damped normal equations by Gaussian elimination unrolled into the program "
        "(no LAPACK call: chunks run on every CPU at once); conditions already "
        "converged skip the line search. ligsim turns XLA's intra-op threading of small "
        "products off; `solve_equilibrium` runs any batch as padded chunks of fixed sizes "
        "(4, 16, …, 4096) spread over the CPU threads. SciPy's own rate on this shared "
        "machine has varied between sessions (190–408 solves/s), so its ratio measures SciPy's "
        "noise as much as ligsim; the batched NumPy Newton is the baseline to beat.",
        "",
    ])



def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=1000)
    parser.add_argument("--scipy-cases", type=int, default=None,
                        help="cases for the SciPy baseline (default: all)")
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--no-write", action="store_true", help="print only")
    parser.add_argument("--scaling", type=int, nargs="*", default=None,
                        help="only the scaling table for these batch sizes (print only)")
    parser.add_argument("--child", type=int, default=None, help=argparse.SUPPRESS)
    parser.add_argument("--core", type=int, default=None, help=argparse.SUPPRESS)
    parser.add_argument("--out", type=Path,
                        default=Path(__file__).resolve().parents[1] / "BENCHMARKS.md")
    args = parser.parse_args(argv)
    if args.child is not None:
        _child(args.child, args.core)
        return 0
    if args.scaling is not None:
        print(scaling(args.scaling or [1000, 10000, 100000]))
        return 0
    result = run(args.cases, args.scipy_cases or args.cases, args.repeats)
    text = report(result)
    print(text)
    if result["converged"] != args.cases or max(result["max_dq"], result["numpy_max_dq"]) > 1e-6:
        print("ligsim and SciPy disagree: not writing", file=sys.stderr)
        return 1
    if not args.no_write:
        write_section(SECTION, text, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
