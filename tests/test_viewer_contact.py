"""The viewer's contact layer: markers where pairs touch, valued as the contact law says."""

import math

import numpy as np
import pytest

pytest.importorskip("plotly")

from ligsim import Model
from ligsim.viewer.contact import contact_layers
from ligsim.viewer.frames import from_poses
from ligsim.viewer.page import CONTACT_UNITS, build_figure, colors

K, TAU, R = 2.0e4, 1.5, 10.0  # N/mm^τ, -, mm


def _ball(method: str) -> dict:
    """A ball (radius R mm) on a vertical slider, pressed onto the ground plane y = 0."""
    surface_a = {"type": "sphere", "center": [0, 0, 0], "radius": R}
    if method == "pressure":
        surface_a["sample_spacing"] = 0.5
    return {
        "name": f"ball-{method}", "units": {"length": "mm", "angle": "deg"}, "bodies": ["ball"],
        "joints": {"slide": {"parent": "ground", "child": "ball", "coordinates": {
            "height": {"type": "translation", "axis": [0, 1, 0], "value": R}}}},
        "contacts": {"floor": {"body_a": "ball", "body_b": "ground", "surface_a": surface_a,
                               "surface_b": {"type": "plane", "point": [0, 0, 0],
                                             "normal": [0, 1, 0]},
                               "stiffness": K, "exponent": TAU, "method": method}},
    }


def test_point_contact_marker_is_the_touch_point_with_the_law_force():
    model = Model.from_spec(_ball("point"))
    overlap_mm = np.array([0.0, 0.5, 1.0])
    q = 1e-3 * (R - overlap_mm)[:, None]
    (layer,) = contact_layers(model, q)
    assert (layer.name, layer.method, layer.unit) == ("floor", "point", "N")
    # The contact point of the ball on the floor: straight below its centre, on y = 0.
    np.testing.assert_allclose(layer.points[:, 0], [[0, 0, 0]] * 3, atol=1e-15)
    np.testing.assert_allclose(layer.values[:, 0], K * overlap_mm**TAU, rtol=1e-12)


def test_cap_pair_markers_carry_its_one_contact_at_the_deepest_point():
    # A J-curve-like solid (clip: cap): the half-ball x <= 0 of radius R and the half-ball
    # x >= 0 of radius R/2 tangent inside it at its bottom, pressed into the floor. One
    # contact: its force K δ^τ sits on one marker, at the solid's deepest point (0, -δ, 0)
    # in ground, and the markers sum to the pair's normal force.
    from ligsim.contact import contact_forces
    from ligsim.model.kinematics import body_poses

    doc = _ball("point")
    doc["contacts"]["floor"]["surface_a"] = {"type": "union", "clip": "cap", "parts": [
        {"type": "intersection", "parts": [
            {"type": "sphere", "center": [0, 0, 0], "radius": R},
            {"type": "plane", "point": [0, 0, 0], "normal": [1, 0, 0]}]},
        {"type": "intersection", "parts": [
            {"type": "sphere", "center": [0, -R / 2, 0], "radius": R / 2},
            {"type": "plane", "point": [0, 0, 0], "normal": [-1, 0, 0]}]}]}
    model = Model.from_spec(doc)
    overlap_mm = np.array([0.0, 0.5, 1.0])
    q = 1e-3 * (R - overlap_mm)[:, None]
    (layer,) = contact_layers(model, q)
    np.testing.assert_allclose(layer.values.sum(axis=1), K * overlap_mm**TAU, rtol=1e-12)
    assert np.all(np.count_nonzero(layer.values[1:], axis=1) == 1)
    hit = layer.points[2, np.argmax(layer.values[2])]
    np.testing.assert_allclose(hit, [0.0, -1e-3, 0.0], atol=1e-12)
    body_r, body_p = body_poses(model.structure, model.params, q[2])
    _, normal = contact_forces(model.structure.contacts, model.params, body_r, body_p)
    assert float(normal[0]) == pytest.approx(K * 1.0**TAU, rel=1e-12)


def test_pressure_markers_integrate_to_the_closed_form_force():
    model = Model.from_spec(_ball("pressure"))
    overlap_mm = 0.8
    (layer,) = contact_layers(model, np.array([[1e-3 * (R - overlap_mm)]]))
    weights = np.asarray(model.params["contact.floor.a.weights"])
    k_si = float(model.params["contact_stiffness"][0])
    touched = layer.values[0] > 0
    # Only samples below the floor press, with p = k_p d^τ; Σ p·w is Archimedes' closed form.
    assert np.all(layer.points[0, touched, 1] < 0)
    np.testing.assert_allclose(layer.values[0, touched], k_si * (-layer.points[0, touched, 1])
                               ** TAU, rtol=1e-9)
    d = 1e-3 * overlap_mm
    closed = 2 * math.pi * 1e-3 * R * k_si * d ** (TAU + 1) / (TAU + 1)
    assert float(layer.values[0] @ weights) == pytest.approx(closed, rel=0.02)


def test_figure_colours_contact_markers_on_their_own_scale():
    model = Model.from_spec(_ball("point"))
    q = 1e-3 * np.array([[R], [R - 0.5], [R - 1.0]])
    fig = build_figure(model, from_poses(model, q, force=np.zeros((3, 0))))
    meta = fig["layout"]["meta"]["ligsim"]
    index = meta["contact_traces"]["floor"]
    cmin, cmax = meta["contact_ranges"][CONTACT_UNITS["N"][0]]
    assert (cmin, cmax) == (0.0, pytest.approx(K * 1.0**TAU))
    for k in range(3):
        drawn = fig["frames"][k]["data"][index]["marker"]["color"]
        expected = colors(np.array([K * (1e3 * (R * 1e-3 - q[k, 0])) ** TAU]), cmin, cmax,
                          meta["contact_colorscale"])
        assert drawn == expected
    assert fig["frames"][2]["data"][index]["hovertext"][0] == \
        "<b>floor</b> (contact)<br>contact force 2e+04 N"
    titles = [d["marker"]["colorbar"]["title"]["text"] for d in fig["data"]
              if d.get("name") == "colour bar"]
    assert titles == ["strain (%)", "contact force (N)"]


def _plate_model(tmp_path, mesh):
    """A ball on a slider above a plate (welded to ground) whose contact surface is ``mesh``."""
    import yaml

    import ligsim

    mesh.export(tmp_path / "plate.stl")
    doc = {
        "name": "ball-on-plate", "units": {"length": "mm", "angle": "deg"},
        "bodies": ["plate", "ball"],
        "joints": {"weld": {"parent": "ground", "child": "plate"},
                   "slide": {"parent": "plate", "child": "ball", "coordinates": {
                       "z": {"type": "translation", "axis": [0, 0, 1], "value": 9.5}}}},
        "contacts": {"c": {"body_a": "ball", "body_b": "plate",
                           "surface_a": {"type": "sphere", "center": [0, 0, 0], "radius": 5},
                           "surface_b": {"type": "mesh", "file": "plate.stl", "spacing": 1.0,
                                         "scale": 2.0},
                           "stiffness": K, "exponent": TAU}},
    }
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(doc, sort_keys=False))
    return ligsim.load_model(tmp_path / "m.yaml")


def test_a_body_with_a_mesh_surface_is_drawn_as_its_mesh(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    box = trimesh.creation.box(extents=[15.0, 10.0, 5.0])
    model = _plate_model(tmp_path, box)
    fig = build_figure(model, from_poses(model, np.array([[9.5e-3]]), force=np.zeros((1, 0))))
    meta = fig["layout"]["meta"]["ligsim"]
    plate = fig["data"][meta["bodies"].index("plate")]
    drawn = np.stack([plate["x"], plate["y"], plate["z"]], axis=1)
    # The file's vertices, times the surface's scale, in mm (the plate sits at the origin).
    np.testing.assert_allclose(np.unique(drawn.round(3), axis=0),
                               np.unique((2.0 * box.vertices).round(3), axis=0), atol=0.005)
    assert len(plate["i"]) == len(box.faces) == 12


def test_a_mesh_too_large_for_the_page_is_coarsened_and_said_so(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    model = _plate_model(tmp_path, trimesh.creation.icosphere(subdivisions=5, radius=5.0))
    fig = build_figure(model, from_poses(model, np.array([[0.03]]), force=np.zeros((1, 0))))
    plate = fig["data"][fig["layout"]["meta"]["ligsim"]["bodies"].index("plate")]
    assert 500 < len(plate["i"]) <= 4000
    # Still the sphere it was: every drawn vertex within a cell of its radius (5 mm × 2).
    radius = np.linalg.norm(np.stack([plate["x"], plate["y"], plate["z"]], axis=1), axis=1)
    np.testing.assert_allclose(radius, 10.0, atol=0.6)
    assert "meshes of plate coarsened to at most 4000 triangles" in fig["layout"]["title"]["text"]
