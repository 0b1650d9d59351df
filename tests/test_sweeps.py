"""Sweeps: descriptions, sampling, the chunked Zarr runner (resume, Dask), Sobol indices."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import scipy.stats
import xarray as xr

import ligsim
from ligsim._errors import InputError, OutputError
from ligsim.io.yaml_protocol import load_protocol
from ligsim.sweeps import SweepSpec, load_sweep, sweep
from ligsim.sweeps.analytic import ISHIGAMI_INDICES, ishigami
from ligsim.sweeps.sampling import sample
from ligsim.sweeps.sobol import (
    is_converged,
    percentile_bands,
    sobol_convergence,
    sobol_figure,
    sobol_indices,
)

pytest.importorskip("zarr")
SRC = str(Path(ligsim.__file__).parents[1])

HINGE = """\
name: hinge-k
model: hinge-demo
protocol: hinge-demo-sweep
method: mc
n: 10
chunk: 4
seed: 3
parameters:
  - path: elements.lig.law.stiffness
    distribution: {dist: lognormal, median: 400, sigma: 0.2}
  - path: elements.lig.reference_strain
    distribution: {dist: uniform, low: -0.08, high: -0.02}
"""

U = {"dist": "uniform", "low": -np.pi, "high": np.pi}


def _ishigami_spec(**kw):
    return {"name": "ishigami", "method": "saltelli", "n": 4096, "seed": 1, "chunk": 8192,
            "parameters": [{"path": f"x{i}", "distribution": U} for i in (1, 2, 3)], **kw}


@pytest.fixture
def hinge_file(tmp_path):
    path = tmp_path / "sweep.yaml"
    path.write_text(HINGE)
    return path


def _same(a: xr.Dataset, b: xr.Dataset) -> None:
    a, b = a.load(), b.load()
    assert set(a.variables) == set(b.variables)
    for name in a.variables:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    assert a.attrs == b.attrs


# --- descriptions ------------------------------------------------------------------------

BAD = [
    ("n: 100\nmethod: saltelli\n", "stiffness", {"dist": "uniform", "low": 1, "high": 2},
     "sweep.yaml: n: must be a power of two for method saltelli; got 100"),
    ("n: 8\n", "stiffness", {"dist": "normal", "mean": 400, "sd": 0},
     "sweep.yaml: parameters.0.distribution.sd: must be > 0; got 0"),
    ("n: 8\n", "stifness", {"dist": "normal", "mean": 400, "sd": 10},
     "sweep.yaml: parameters.0.path: must be a numeric parameter of model hinge-demo; "
     "got 'elements.lig.law.stifness'"),
    ("n: 8\n", "stiffness", {"dist": "uniform", "low": -10, "high": 10},
     "sweep.yaml: parameters.0.distribution: support reaches -10 where "
     "elements.lig.law.stiffness must be >= 0; got {'dist': 'uniform', 'low': -10.0, "
     "'high': 10.0}"),
    ("n: 8\n", "stiffness", {"dist": "lognorm", "median": 4, "sigma": 1},
     "sweep.yaml: parameters.0.distribution: unknown distribution; expected one of uniform, "
     "normal, truncnormal, lognormal, discrete; got 'lognorm'"),
]


@pytest.mark.parametrize(("head", "name", "dist", "message"), BAD)
def test_bad_descriptions_name_file_field_rule_and_value(tmp_path, head, name, dist, message):
    path = tmp_path / "sweep.yaml"
    path.write_text(f"model: hinge-demo\nprotocol: hinge-demo-sweep\n{head}"
                    f"parameters:\n  - path: elements.lig.law.{name}\n"
                    f"    distribution: {dist}\n")
    spec = None
    with pytest.raises(InputError) as err:
        spec = load_sweep(path)
        sweep(spec, tmp_path / "s.zarr")
    assert str(err.value) == message.replace("sweep.yaml", str(path))
    assert not (tmp_path / "s.zarr").exists()


def test_cli_reports_a_bad_description_with_exit_code_2(tmp_path):
    path = tmp_path / "sweep.yaml"
    path.write_text(HINGE.replace("sigma: 0.2", "sigma: -1"))
    run = subprocess.run([sys.executable, "-m", "ligsim", "sweep", str(path), "--out",
                          str(tmp_path / "s.zarr")], capture_output=True, text=True,
                         env={**os.environ, "PYTHONPATH": SRC})
    assert run.returncode == 2
    assert run.stderr == (f"ligsim: error: {path}: parameters.0.distribution.sigma: "
                          "must be > 0; got -1\n")


# --- sampling ------------------------------------------------------------------------------

def test_marginals_and_correlation_follow_the_description():
    spec = SweepSpec.parse({"method": "lhs", "n": 4000, "seed": 5, "parameters": [
        {"path": "a", "distribution": {"dist": "truncnormal", "mean": 1, "sd": 1, "low": 0,
                                       "high": 3}},
        {"path": "b", "distribution": {"dist": "lognormal", "median": 2, "sigma": 0.5}},
        {"path": "c", "distribution": {"dist": "discrete", "values": [-3.2, 0, 3.2],
                                       "weights": [1, 2, 1]}},
    ], "correlations": [["a", "b", 0.6]]})
    x = sample(spec)
    assert x.shape == (4000, 3)
    # Kolmogorov–Smirnov against each marginal: a fixed 1 % significance level.
    tn = scipy.stats.truncnorm(-1, 2, loc=1, scale=1)
    assert scipy.stats.kstest(x[:, 0], tn.cdf).pvalue > 0.01
    assert scipy.stats.kstest(np.log(x[:, 1]), scipy.stats.norm(np.log(2), 0.5).cdf
                              ).pvalue > 0.01
    freq = [np.mean(x[:, 2] == v) for v in (-3.2, 0, 3.2)]
    np.testing.assert_allclose(freq, [0.25, 0.5, 0.25], atol=0.03)
    # A Gaussian copula with rho has Spearman 6/π asin(rho/2).
    rho_s = scipy.stats.spearmanr(x[:, 0], x[:, 1]).statistic
    assert abs(rho_s - 6 / np.pi * np.arcsin(0.3)) < 0.04
    np.testing.assert_array_equal(x, sample(spec))  # the seed fixes the samples


def test_latin_hypercube_fills_every_stratum_once():
    spec = SweepSpec.parse({"method": "lhs", "n": 50, "seed": 1, "parameters": [
        {"path": "a", "distribution": {"dist": "uniform", "low": 0, "high": 1}}]})
    strata = np.floor(sample(spec)[:, 0] * 50).astype(int)
    assert sorted(strata) == list(range(50))


# --- the runner ------------------------------------------------------------------------------

def test_sample_axis_equals_separate_models():
    model = ligsim.load_model("hinge-demo")
    protocol = load_protocol("hinge-demo-sweep")
    k = np.array([250.0, 800.0])
    ds = ligsim.run_protocol(model, protocol, samples={"elements.lig.law.stiffness": k})
    assert ds.q.dims == ("sample", "frame", "coordinate")
    for i, value in enumerate(k):
        one = ligsim.run_protocol(model.replace({"elements.lig.law.stiffness": value}),
                                  protocol)
        # The batch takes Newton's line-search decisions together: equal to the tolerance.
        np.testing.assert_allclose(ds.q.isel(sample=i), one.q, atol=1e-9)
        np.testing.assert_allclose(ds.force.isel(sample=i), one.force, atol=1e-6)


def test_a_sweep_factor_is_a_parameter_whose_value_is_the_sample():
    # One parameter type: a factor's targets become a ligsim.Parameter (relative: a scale
    # group; otherwise a set group in file units), applied by path_values with the
    # arithmetic the sweep always used, and equal to a single-truth model per row.
    from ligsim.parameters import model_with_values, path_values

    model = ligsim.load_model("hinge-demo")
    neutral = "joints.knee.coordinates.flexion.stiffness.neutral"  # deg in the file
    spec = SweepSpec.parse({"n": 2, "parameters": [
        {"group": ["elements.lig.law.stiffness",
                   "joints.knee.coordinates.flexion.stiffness.stiffness"],
         "relative": True, "name": "k", "distribution": {"dist": "lognormal",
                                                            "median": 1, "sigma": 0.2}},
        {"path": neutral, "distribution": {"dist": "uniform", "low": 0.0, "high": 30.0}}]})
    params = [p.parameter(model) for p in spec.parameters]
    assert all(isinstance(p, ligsim.Parameter) for p in params)
    assert [(p.label, p.combine, p.lower, p.upper) for p in params] == [
        ("k", "scale", None, None), (neutral, "set", None, None)]
    assert params[1].weights == (np.pi / 180,)
    values = [np.array([0.7, 1.3]), np.array([6.1, 28.7])]
    si = path_values(model, params, values)
    for p, v in zip(spec.parameters, values, strict=True):
        for path in p.paths:
            old = v * float(model.si_value(path)) if p.relative else \
                v * model.location(path).scale
            np.testing.assert_array_equal(si[path], old)
    row = model_with_values(model, params, [0.7, 6.1])
    for path, v in si.items():
        assert float(row.si_value(path)) == v[0]


def test_a_value_a_condition_sets_wins_over_the_sampled_one():
    """A removed ligament (stiffness 0 in a condition) stays removed in every sample."""
    model = ligsim.load_model("hinge-demo")
    protocol = {"name": "p", "units": {"angle": "deg", "moment": "N*m"},
                "conditions": {"stage": {"intact": {}, "cut": {"parameters": {
                    "elements.lig.law.stiffness": 0.0}}}},
                "steps": [{"name": "flex", "loads": {"flexion_moment": 0.5},
                           "increments": 2}]}
    ds = ligsim.run_protocol(model, protocol, samples={
        "elements.lig.law.stiffness": np.array([300.0, 600.0])})
    assert ds.force.dims == ("sample", "stage", "frame", "element")
    assert np.all(ds.force.sel(stage="cut").values == 0.0)
    intact = ds.force.sel(stage="intact").isel(frame=-1, element=0).values
    assert intact[1] > intact[0] > 0.0


def test_store_holds_samples_outputs_and_status(hinge_file, tmp_path):
    ds = sweep(load_sweep(hinge_file), tmp_path / "s.zarr")
    spec = load_sweep(hinge_file)
    assert ds.q.dims == ("sample", "frame", "coordinate")
    assert ds.measure.dims == ("sample", "frame", "channel")
    assert ds.status.dims == ("sample", "frame")
    assert ds.chunk_done.values.tolist() == [True, True, True]
    np.testing.assert_array_equal(ds.factor.values, sample(spec))
    assert bool(ds.converged.all())
    # A sample's outputs equal the protocol run on the model with that sample's values.
    model = ligsim.load_model("hinge-demo").replace(
        {"elements.lig.law.stiffness": float(ds.factor[5, 0]),
         "elements.lig.reference_strain": float(ds.factor[5, 1])})
    one = ligsim.run_protocol(model, load_protocol("hinge-demo-sweep"))
    np.testing.assert_allclose(ds.q.isel(sample=5).values, one.q.values, atol=1e-9)
    assert ds.attrs["sweep_digest"] == spec.digest()


def test_a_store_of_another_description_is_refused(hinge_file, tmp_path):
    sweep(load_sweep(hinge_file), tmp_path / "s.zarr")
    other = load_sweep(hinge_file).model_copy(update={"seed": 4})
    with pytest.raises(OutputError, match="was written for a different sweep description"):
        sweep(other, tmp_path / "s.zarr")
    sweep(other, tmp_path / "s.zarr", force=True)


def _chunk_files(store: Path) -> dict[str, float]:
    return {str(p.relative_to(store)): p.stat().st_mtime_ns
            for p in (store / "q" / "c").rglob("*") if p.is_file()}


def test_resume_after_a_kill_matches_an_uninterrupted_run(hinge_file, tmp_path):
    """A sweep hard-killed (SIGKILL) after 2 of 3 chunks, rerun, equals one that never died."""
    killed = tmp_path / "killed.zarr"
    script = textwrap.dedent(f"""
        import os, signal
        from ligsim.sweeps import load_sweep, sweep
        def progress(done, total, text):
            if done == 2:
                os.kill(os.getpid(), signal.SIGKILL)
        sweep(load_sweep({str(hinge_file)!r}), {str(killed)!r}, progress=progress)
    """)
    run = subprocess.run([sys.executable, "-c", script], env={**os.environ, "PYTHONPATH": SRC},
                         capture_output=True, text=True)
    assert run.returncode == -signal.SIGKILL
    assert xr.open_zarr(killed, consolidated=False).chunk_done.values.tolist() == [
        True, True, False]
    before = _chunk_files(killed)
    solved = []
    sweep(load_sweep(hinge_file), killed, progress=lambda d, t, s: solved.append(d))
    assert solved == [3]  # only the missing chunk was solved
    after = _chunk_files(killed)
    assert all(after[f] == t for f, t in before.items())  # finished chunks not rewritten
    _same(xr.open_zarr(killed, consolidated=False),
          sweep(load_sweep(hinge_file), tmp_path / "whole.zarr"))


# --- Sobol ----------------------------------------------------------------------------------

def test_ishigami_sobol_indices_match_the_analytic_values(tmp_path):
    """Rule fixed before the run: every S1 and ST within its 99 % bootstrap interval."""
    ds = sweep(_ishigami_spec(), tmp_path / "i.zarr", evaluate=ishigami)
    assert ds.sizes["sample"] == 4096 * 5
    table = sobol_indices(ds, "y", conf_level=0.99, num_resamples=300)
    for kind in ("S1", "ST"):
        error = np.abs(table[kind].to_numpy() - ISHIGAMI_INDICES[kind])
        assert np.all(error <= table[f"{kind}_conf"].to_numpy()), (kind, error)
    again = sobol_indices(ds, "y", conf_level=0.99, num_resamples=300)
    np.testing.assert_array_equal(again["S1_conf"], table["S1_conf"])  # seeded bootstrap
    fig = sobol_figure(table)
    assert len(fig.axes) == 3  # bars, heat map, colour bar


def test_convergence_compares_with_an_independent_sweep_of_half_the_base_size(tmp_path):
    """The store's first N/2 base rows are the design of base size N/2: same indices."""
    full = sweep(_ishigami_spec(n=256, chunk=2048), tmp_path / "full.zarr", evaluate=ishigami)
    half = sweep(_ishigami_spec(n=128, chunk=2048), tmp_path / "half.zarr", evaluate=ishigami)
    table = sobol_convergence(full, "y")
    np.testing.assert_array_equal(table["ST_half"], sobol_indices(half, "y")["ST"])
    np.testing.assert_array_equal(table[["S1", "ST"]], sobol_indices(full, "y")[["S1", "ST"]])
    np.testing.assert_allclose(table["ST_change"], np.abs(table["ST"] - table["ST_half"]))
    assert not is_converged(table)   # at N = 256 the half-widths exceed 0.05
    assert is_converged(table.assign(ST_conf=0.0, ST_change=0.05))


def test_percentile_bands_of_a_monte_carlo_sweep(tmp_path):
    from ligsim.sweeps.analytic import ishigami_series

    ds = sweep(_ishigami_spec(method="mc", n=20000, chunk=5000), tmp_path / "m.zarr",
               evaluate=ishigami_series)
    bands = percentile_bands(ds, "y", (5, 50, 95))
    assert bands.dims == ("percentile", "frame", "channel")
    # Against the exact quantiles of the Ishigami output, from 10^6 direct draws.
    x = np.random.default_rng(9).uniform(-np.pi, np.pi, (10**6, 3))
    g = ishigami({"x1": x[:, 0], "x2": x[:, 1], "x3": x[:, 2]})["y"].values
    exact = np.percentile(g, [5, 50, 95])
    top = bands.isel(frame=24, channel=0) / np.sin(np.pi * 25 / 50)
    np.testing.assert_allclose(top.values, exact, atol=0.15)


# --- memory -------------------------------------------------------------------------------------

MEMORY = """
import resource, sys, numpy as np
from ligsim.sweeps import sweep
from ligsim.sweeps.analytic import ishigami_series
if __name__ == "__main__":
    u = {"dist": "uniform", "low": -np.pi, "high": np.pi}
    spec = {"method": "mc", "n": int(sys.argv[1]), "seed": 0, "chunk": 2000,
            "parameters": [{"path": f"x{i}", "distribution": u} for i in (1, 2, 3)]}
    sweep(spec, sys.argv[2], evaluate=ishigami_series)
    print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
"""


def test_peak_memory_does_not_grow_with_the_number_of_conditions(tmp_path):
    """10^5 samples × 50 frames × 4 channels (160 MB of results) vs 10^4 (16 MB).

    Held in memory, the results alone would add 144 MB (a ratio near 1.5 over the
    ~300 MB of an interpreter with JAX); the stated bound is 1.15.
    """
    peaks = []
    for n in (10**4, 10**5):
        run = subprocess.run([sys.executable, "-c", MEMORY, str(n), str(tmp_path / f"{n}.zarr")],
                             env={**os.environ, "PYTHONPATH": SRC}, capture_output=True,
                             text=True, check=True)
        peaks.append(int(run.stdout.split()[-1]))
    assert peaks[1] <= 1.15 * peaks[0], peaks


# --- Dask -----------------------------------------------------------------------------------------

def test_a_two_worker_cluster_gives_a_bit_identical_store_even_when_a_worker_dies(
        hinge_file, tmp_path):
    """A 2-worker cluster by address, then one that ``workers=2`` starts and whose worker
    is SIGKILLed mid-run: both stores equal the local one bit for bit."""
    pytest.importorskip("distributed")
    from distributed import LocalCluster, default_client

    spec = load_sweep(hinge_file).model_copy(update={"n": 24})
    local = sweep(spec, tmp_path / "local.zarr")
    killed = []

    def progress(done, total, text):
        if done == 1:  # the other worker is solving (or about to solve) a chunk
            pids = default_client().run(os.getpid)
            killed.append(sorted(pids.values())[0])
            os.kill(killed[-1], signal.SIGKILL)

    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=":0") as cluster:
        whole = sweep(spec, tmp_path / "dask.zarr", scheduler=cluster.scheduler_address)
    _same(local, whole)
    died = sweep(spec, tmp_path / "died.zarr", scheduler="local", workers=2,
                 progress=progress)
    assert killed
    assert died.chunk_done.values.all()
    _same(local, died)


def test_sweep_command_writes_then_resumes_a_finished_store(hinge_file, tmp_path):
    out = tmp_path / "s.zarr"
    cmd = [sys.executable, "-m", "ligsim", "sweep", str(hinge_file), "--out", str(out),
           "--chunk", "5", "--quiet"]
    env = {**os.environ, "PYTHONPATH": SRC}
    first = subprocess.run(cmd, capture_output=True, text=True, env=env)
    assert (first.returncode, first.stdout, first.stderr) == (0, "", "")
    again = subprocess.run(cmd[:-1], capture_output=True, text=True, env=env)
    assert again.returncode == 0
    assert again.stdout == f"sweep hinge-k: 10 samples in {out} (0 condition(s) flagged " \
                           "unconverged)\n"
    assert xr.open_zarr(out, consolidated=False).attrs["chunk"] == 5


def test_the_readme_sweep_example_is_valid(tmp_path):
    text = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    block = text.split("## Sweeps", 1)[1].split("```yaml\n", 1)[1].split("```", 1)[0]
    (tmp_path / "s.yaml").write_text(block)
    spec = load_sweep(tmp_path / "s.yaml")
    from ligsim.sweeps.spec import check_against_model

    check_against_model(spec, ligsim.load_model(spec.model))
    assert spec.n_samples == 1024 * 5
