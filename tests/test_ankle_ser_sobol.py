"""Seed 000 as a Sobol sweep: what it varies (seed 000's identified quantities and the
ligament groups), that shared paths compose, and what ``reproduce`` writes."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

import ligsim
from ligsim.cli import main
from ligsim.parameters import path_values
from ligsim.studies import ankle_ser_sobol as S
from ligsim.studies.ankle_ser import JOINT_DOFS
from ligsim.sweeps import SweepSpec

pytest.importorskip("zarr")
pytest.importorskip("SALib")


def test_factors_are_seed_000s_identified_quantities_and_the_groups():
    model = ligsim.load_model("ankle-ser")
    paths = S.factor_paths(model)
    assert list(paths) == ["talocrural_stiffness", "subtalar_stiffness", "ligament_strength",
                           *S.GROUPS]
    assert len(paths["subtalar_stiffness"]) == len(JOINT_DOFS["subtalar"])
    # The strength coefficient scales every ligament: all 13 stiffnesses.
    assert paths["ligament_strength"] == [f"elements.{e}.law.stiffness"
                                          for e in model.element_names]
    assert len(model.element_names) == 13


def test_a_groups_factor_multiplies_the_strength_factor():
    model = ligsim.load_model("ankle-ser")
    spec = SweepSpec.parse(S.sweep_document(2, "protocol.yaml"), "test")
    params = [p.parameter(model) for p in spec.parameters]
    values = [np.ones(1)] * len(params)
    values[2], values[3] = np.array([1.5]), np.array([0.8])  # strength, deep deltoid
    si = path_values(model, params, values)
    own = float(model.si_value("elements.dPTTL.law.stiffness"))
    assert si["elements.dPTTL.law.stiffness"][0] == pytest.approx(own * 1.5 * 0.8, rel=1e-15)
    atfl = float(model.si_value("elements.ATFL.law.stiffness"))
    assert si["elements.ATFL.law.stiffness"][0] == pytest.approx(atfl * 1.5, rel=1e-15)


def test_reproduce_writes_indices_with_their_convergence(tmp_path):
    out = tmp_path / "sobol"
    assert main(["reproduce", "ankle-ser-sobol", "--n", "2", "--out", str(out), "--quiet"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["samples"] == 2 * (7 + 2) and summary["n_base"] == 2
    assert summary["converged"] is False   # no N = 2 sweep meets the 0.05 rule
    table = pd.read_csv(out / "tables" / "sobol_indices.csv")
    np.testing.assert_allclose(table.ST_change, np.abs(table.ST - table.ST_half))
    assert summary["max_ST_change_half_to_full"] == pytest.approx(table.ST_change.max())
    report = (out / "report.md").read_text()
    assert report.splitlines()[2].startswith("No measured data enter this analysis")
    assert "so the indices are not converged" in report
    assert (out / "view.html").exists()
