"""The study views that ``ligsim reproduce`` writes show the study's own numbers."""

import numpy as np
import pytest

pytest.importorskip("plotly")

import xarray as xr

import ligsim
from ligsim.viewer.frames import from_poses
from ligsim.viewer.studies import ADAPTERS, envelope_samples, write_study_view


def test_ankle_torque_view_shows_the_sweep_forces(tmp_path):
    from ligsim.studies.ankle_torque import load_base_model, torque_dataset

    model = load_base_model()
    sweeps = {"dp": torque_dataset(model, np.arange(-20.0, 21.0, 10.0)),
              "ie": torque_dataset(model, 0.0, [-10.0, 10.0])}
    _, frames, color_by = ADAPTERS["ankle-torque"]({"model": model, "sweeps": sweeps})
    assert color_by == "force" and frames.labels[0] == "dp sweep · dp -20 deg"
    assert len(frames.labels) == 3 + 1   # every second pose of each sweep
    np.testing.assert_array_equal(frames.force[1], sweeps["dp"]["force"].values[2])
    # The drawn paths have the lengths the study computed at those poses.
    np.testing.assert_allclose(frames.length[1], sweeps["dp"]["length"].values[2], atol=1e-12)
    path = write_study_view("ankle-torque", {"model": model, "sweeps": sweeps}, tmp_path)
    assert path == tmp_path / "view.html" and path.stat().st_size > 3_000_000


def test_stage_runs_become_one_view_with_the_stage_in_each_label():
    model = ligsim.load_model("hinge-demo")
    spec = ligsim.load_protocol("hinge-demo-sweep")
    runs = {"intact": ligsim.run_protocol(model, spec),
            "torn": ligsim.run_protocol(ligsim.remove_elements(model, []), spec)}
    _, frames, _ = ADAPTERS["ankle-ser"]({"model": model, "results": runs})
    n = runs["intact"].sizes["frame"]
    assert len(frames.labels) == 2 * n
    assert frames.labels[n].startswith("stage=torn")
    np.testing.assert_array_equal(frames.strain[:n, 0], runs["intact"]["strain"].values[:, 0])


def test_a_study_without_results_or_adapter_gets_no_view(tmp_path):
    assert write_study_view("ankle-ser", {"summary": {}}, tmp_path) is None
    assert write_study_view("ankle-ser-sobol", {}, tmp_path) is None
    assert write_study_view("no-such-study", {"model": None}, tmp_path) is None
    assert not (tmp_path / "view.html").exists()


def test_poses_without_forces_show_the_forces_at_those_lengths():
    model = ligsim.load_model("hinge-demo")
    f = from_poses(model, np.radians([[0.0], [10.0]]))
    out = ligsim.evaluate_poses(model, np.radians([[0.0], [10.0]]))
    np.testing.assert_allclose(f.strain, out["strain"].values, atol=1e-12)
    np.testing.assert_allclose(f.force, out["force"].values, atol=1e-12)
    assert f.force[1, 0] > 0


def test_a_sweep_view_shows_its_middle_and_the_two_ends_of_the_score():
    model = ligsim.load_model("hinge-demo")
    factor = np.array([[0.0, 10.0], [1.0, 11.0], [2.0, 12.0], [3.0, 13.0], [4.0, 14.0]])
    q = np.radians(np.arange(15.0).reshape(5, 3, 1))   # (sample, frame, coordinate)
    force = np.arange(15.0).reshape(5, 3, 1)
    ds = xr.Dataset({"factor": (("sample", "parameter"), factor),
                     "q": (("sample", "frame", "coordinate"), q),
                     "force": (("sample", "frame", "element"), force)},
                    coords={"parameter": ["a", "b"], "coordinate": list(model.coordinate_names),
                            "element": list(model.element_names)})
    score = np.array([5.0, -1.0, 0.0, 7.0, 2.0])
    assert envelope_samples(factor, score, "s") == {"middle of the factors": 2,
                                                    "lowest s": 1, "highest s": 3}
    _, frames, color_by = ADAPTERS["knee-tka-sobol"](
        {"model": model, "sweep": ds, "score": score, "score_name": "s"})
    assert color_by == "strain" and len(frames.labels) == 9
    assert frames.labels[3] == "sample=1 (lowest s: a 1, b 11) · frame=0"
    np.testing.assert_array_equal(frames.q[3:6], q[1])
    np.testing.assert_array_equal(frames.force[6:], force[3])
    # Strains are those of the drawn paths at the model's slack lengths.
    out = ligsim.evaluate_poses(model, q[3])
    np.testing.assert_allclose(frames.strain[6:], out["strain"].values, atol=1e-12)
