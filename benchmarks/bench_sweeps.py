"""Sweep throughput: plain loop vs the chunked Zarr runner, in-process vs Dask workers.

``python benchmarks/bench_sweeps.py [--rounds R]`` prints Markdown tables. Every timing is
warm (each configuration runs once to compile first, Dask workers included: their cluster
is reused by address) and is the median over R interleaved rounds with its spread.
Conditions = samples x the protocol's condition axes (each solved over all frames).
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

import ligsim
from ligsim.sweeps import SweepSpec, sweep
from ligsim.sweeps.run import ModelEvaluator, _chunks, solve_chunk
from ligsim.sweeps.sampling import sample

ligsim.configure()  # the compilation cache and XLA flag of the ligsim command

HINGE = {"name": "hinge", "model": "hinge-demo", "protocol": "hinge-demo-sweep",
         "method": "mc", "n": 4096, "seed": 0, "chunk": 512,
         "parameters": [
             {"path": "elements.lig.law.stiffness",
              "distribution": {"dist": "lognormal", "median": 400, "sigma": 0.2}},
             {"path": "elements.lig.reference_strain",
              "distribution": {"dist": "uniform", "low": -0.08, "high": -0.02}}]}


def _ser(tmp: Path) -> dict:
    from ligsim.studies.ankle_ser_sobol import protocol_document, sweep_document

    protocol = tmp / "ser-protocol.yaml"
    protocol.write_text(yaml.safe_dump(protocol_document()))
    doc = sweep_document(16, str(protocol))
    return {**doc, "method": "mc", "n": 1024, "chunk": 128}  # 4096 conditions, 8 chunks


def _knee() -> dict:
    """seed 001's knee Sobol factors as a Monte Carlo sweep, 4 chunks (the squat is the hook)."""
    from ligsim.studies.knee_tka_sobol import sweep_document

    return {**sweep_document(8), "method": "mc", "n": 64, "chunk": 16}


def plain_loop(spec: SweepSpec, evaluate=None) -> None:
    """What a user would write instead: the same batches, results kept in memory."""
    evaluate = evaluate or ModelEvaluator(spec)
    x = sample(spec)
    labels = [p.label for p in spec.parameters]
    out = []
    for rows in _chunks(spec.n_samples, spec.chunk):
        out.append(solve_chunk(evaluate, 0, {k: x[rows, j] for j, k in enumerate(labels)},
                               spec.chunk))


def timed(fn) -> float:
    t = time.perf_counter()
    fn()
    return time.perf_counter() - t


def run(doc: dict, rounds: int, chunks: tuple[int, ...], tmp: Path, cluster,
        evaluate=None) -> list[dict]:
    spec = SweepSpec.parse(doc)
    conditions = None

    def store(kind: str, chunk: int, scheduler=None) -> float:
        path = tmp / f"{kind}-{chunk}.zarr"
        shutil.rmtree(path, ignore_errors=True)
        s = spec.model_copy(update={"chunk": chunk})
        return timed(lambda: sweep(s, path, scheduler=scheduler, evaluate=evaluate))

    configs = {}
    for chunk in chunks:
        s = spec.model_copy(update={"chunk": chunk})
        configs[f"plain loop, chunk {chunk}"] = lambda s=s: timed(lambda: plain_loop(s, evaluate))
        configs[f"sweep in-process, chunk {chunk}"] = lambda c=chunk: store("local", c)
    for name, client in cluster.items():
        c = spec.chunk
        configs[f"sweep on {name}, chunk {c}"] = lambda a=client, c=c, n=name: store(n, c, a)
    for fn in configs.values():  # compile everywhere first
        fn()
    times = {k: [] for k in configs}
    for _ in range(rounds):
        for k, fn in configs.items():
            times[k].append(fn())
    ds = sweep(spec, tmp / f"local-{spec.chunk}.zarr", evaluate=evaluate)
    conditions = int(ds["converged"].size)
    return [{"config": k, "median_s": float(np.median(v)), "spread_s": float(np.ptp(v)),
             "conditions": conditions, "rate": conditions / float(np.median(v))}
            for k, v in times.items()]


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--skip-ser", action="store_true")
    parser.add_argument("--only-knee", action="store_true",
                        help="only the knee squat sweep (seed 001's Sobol factors, MC)")
    parser.add_argument("--skip-knee", action="store_true")
    args = parser.parse_args()
    from dask.distributed import LocalCluster

    tmp = Path(tempfile.mkdtemp())
    clusters = {n: LocalCluster(n_workers=n, threads_per_worker=1, dashboard_address=":0")
                for n in (1, 2)}
    addresses = {f"{n} Dask worker{'s' * (n > 1)}": c.scheduler_address
                 for n, c in clusters.items()}
    try:
        from ligsim.studies.knee_tka_sobol import KneeSquatSobol

        studies = [("hinge-demo x hinge-demo-sweep (30 frames)", HINGE, (128, 512, 2048),
                    None)]
        if not args.skip_ser:
            studies.append(("ankle-ser x lateral test, 4 stages (10 frames)", _ser(tmp),
                            (128,), None))
        knee = ("knee-tka-balanced squat, seed 001's Sobol factors (16 frames; one squat "
                "per condition)", _knee(), (16,), KneeSquatSobol())
        studies = [knee] if args.only_knee else studies if args.skip_knee else [*studies, knee]
        print(f"machine: {os.cpu_count()} CPUs, load average "
              f"{', '.join(f'{x:.1f}' for x in os.getloadavg())}")
        for title, doc, chunks, evaluate in studies:
            rows = run(doc, args.rounds, chunks, tmp, addresses, evaluate)
            base = next(r for r in rows if r["config"] == f"plain loop, chunk {doc['chunk']}")
            print(f"\n### {title}: {rows[0]['conditions']} conditions\n")
            print("| configuration | median time (s) | spread (s) | conditions/s | "
                  "time / plain loop (same chunk) |")
            print("|---|---|---|---|---|")
            for r in rows:
                print(f"| {r['config']} | {r['median_s']:.2f} | {r['spread_s']:.2f} | "
                      f"{r['rate']:,.0f} | {r['median_s'] / base['median_s']:.2f} |")
    finally:
        for c in clusters.values():
            c.close()
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
