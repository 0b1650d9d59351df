"""Per-face elastic layers (Smith 2018's variable thickness) in functions, pairs and files.

Physics checks: the linear two-layer law against its closed form; a per-face target layer
read at the face each ray hits (a target of two halves of different thickness); the
per-face paths reduce exactly to the constant-thickness ones (independent code paths) for
all three layer models; ``thickness_from`` in a model file measures the distance to a bone
mesh as ``Smith2018ContactMesh`` does (min for thinner and for a miss). Exact error texts.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np
import pytest
import yaml

from ligsim._errors import ModelError
from ligsim.contact.ef_pairs import compile_ef_pair, ef_pair_energy, ef_pair_outputs
from ligsim.contact.elastic_foundation import energy_density, foundation_modulus, pressure

trimesh = pytest.importorskip("trimesh")

E_A, NU_A, E_B, NU_B = 5e6, 0.45, 8e6, 0.3  # Pa, -: two different layers
K_A, K_B = foundation_modulus(E_A, NU_A), foundation_modulus(E_B, NU_B)
I3 = jnp.eye(3)


def grid(half: float, n: int, z: float = 0.0, up: bool = True):
    """A flat square ``n`` x ``n`` grid at height z, normals +z (``up``) or -z."""
    xs = np.linspace(-half, half, n + 1)
    x, y = np.meshgrid(xs, xs, indexing="ij")
    v = np.stack([x.ravel(), y.ravel(), np.full(x.size, z)], 1)
    i = np.arange(len(v)).reshape(n + 1, n + 1)
    a, b, c, d = i[:-1, :-1].ravel(), i[1:, :-1].ravel(), i[1:, 1:].ravel(), i[:-1, 1:].ravel()
    f = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    return v, (f if up else f[:, ::-1])


def slab(half: float, bottom: float, top: float):
    """A closed box |x|,|y| <= half, bottom <= z <= top, outward normals (the target)."""
    box = trimesh.creation.box(extents=[2 * half, 2 * half, top - bottom])
    box.apply_translation([0, 0, 0.5 * (top + bottom)])
    box = box.subdivide_to_size(max_edge=0.2 * half, max_iter=10)  # x = 0 is a grid line
    return np.asarray(box.vertices), np.asarray(box.faces)


def test_linear_series_law_is_two_springs_in_series():
    """p = d / (h_a/K_a + h_b/K_b); W = p d / 2; equal to the folded constant law."""
    ha, hb = 1.5e-3, 2.5e-3
    d = jnp.linspace(0.0, 1e-3, 11)
    p = np.asarray(pressure(d, (K_A, K_B), (ha, hb), "linear_series"))
    np.testing.assert_allclose(p, np.asarray(d) / (ha / K_A + hb / K_B), rtol=1e-14)
    w = np.asarray(energy_density(d, (K_A, K_B), (ha, hb), "linear_series"))
    np.testing.assert_allclose(w, 0.5 * p * np.asarray(d), rtol=1e-14)


def _pair(layers: str, law: str, h_a=None, h_b=None, depth=1e-3):
    """Layer z = 0 (A, normal +z) under a slab target reaching ``depth`` below it: each
    face's inward ray (-z) leaves the slab through its bottom face, ``depth`` deep."""
    v, f = grid(0.004, 8)
    sv, sf = slab(0.005, -depth, 0.005)
    layer = {"elastic_modulus": E_A, "poissons_ratio": NU_A, "thickness": 2e-3}
    target = {"elastic_modulus": E_B, "poissons_ratio": NU_B, "thickness": 3e-3}
    return compile_ef_pair(
        "p", (0, 1), (v, f), {"type": "mesh", "vertices": sv, "faces": sf}, layer=layer,
        target_layer=target, options={"layers": layers, "law": law, "max_proximity": 5e-3},
        thickness_per_face=h_a, target_thickness_per_face=h_b)


@pytest.mark.parametrize("layers,law", [("lumped", "linear"), ("lumped", "nonlinear"),
                                        ("series", "linear"), ("series", "nonlinear")])
def test_constant_per_face_layers_reduce_to_the_constant_pair(layers, law):
    """Per-face thicknesses all equal to the layers' constants give the constant pair's
    energy and force: the per-face code (target read at the hit face) and the folded
    constant code are separate paths, so they check each other (rule: 1e-12 relative)."""
    pose = (I3, jnp.zeros(3))
    static, params = _pair(layers, law)
    n_a = len(params["contact.p.ef.a.areas"])
    n_b = len(params["contact.p.ef.b.normals"])
    static_v, params_v = _pair(layers, law, np.full(n_a, 2e-3), np.full(n_b, 3e-3))
    assert "contact.p.ef.target_thickness" in params_v
    want = float(ef_pair_energy(static, params, pose, pose))
    assert want > 0
    assert float(ef_pair_energy(static_v, params_v, pose, pose)) == pytest.approx(want,
                                                                                 rel=1e-12)
    np.testing.assert_allclose(ef_pair_outputs(static_v, params_v, pose, pose)["force"],
                               ef_pair_outputs(static, params, pose, pose)["force"],
                               rtol=1e-12)


def test_target_layer_is_read_at_the_hit_face():
    """The target's faces carry two thicknesses (1 mm where x < 0, 4 mm where x > 0): each
    face of A is pressed with the series law of the half it hits (linear, depth 0.3 mm)."""
    pose = (I3, jnp.zeros(3))
    static, params = _pair("series", "linear", depth=0.3e-3)
    tri = np.asarray(params["contact.p.ef.b.triangles"])
    h_b = np.where(tri[:, :, 0].mean(axis=1) < 0, 1e-3, 4e-3)
    n_a = len(params["contact.p.ef.a.areas"])
    static, params = _pair("series", "linear", np.full(n_a, 2e-3), h_b, depth=0.3e-3)
    out = ef_pair_outputs(static, params, pose, pose)
    x = np.asarray(params["contact.p.ef.a.centroids"])[:, 0]
    p = np.asarray(out["pressure"])
    assert np.all(np.asarray(out["in_contact"]))
    for side, hb in ((x < -1e-4, 1e-3), (x > 1e-4, 4e-3)):
        np.testing.assert_allclose(p[side], 0.3e-3 / (2e-3 / K_A + hb / K_B), rtol=1e-9)


# ------------------------------------------------------------------ in a model file --


def _write_mesh(path, v, f):
    trimesh.Trimesh(v, f, process=False).export(path)


def _document(layer: dict) -> dict:
    return {
        "name": "layer-on-bone", "units": {"length": "mm", "angle": "deg", "force": "N"},
        "bodies": ["plate", "ball"],
        "joints": {"weld": {"parent": "ground", "child": "plate"},
                   "slide": {"parent": "plate", "child": "ball", "coordinates": {
                       "z": {"type": "translation", "axis": [0, 0, 1], "mode": "free",
                             "value": 9.9}}}},
        "contacts": {"layer": {
            "method": "elastic_foundation", "body_a": "plate", "body_b": "ball",
            "surface_a": {"type": "mesh", "file": "layer.stl"},
            "surface_b": {"type": "sphere", "center": [0, 0, 0], "radius": 10.0},
            "layer": {"elastic_modulus": 5.0, "poissons_ratio": 0.45, **layer},
            "options": {"max_proximity": 3.0}}},
    }


def _load(tmp_path, layer: dict):
    import ligsim

    _write_mesh(tmp_path / "layer.stl", *grid(6.0, 12))  # the cartilage surface z = 0
    # the bone: z = -2 mm where x < 0, z = -0.5 mm (thinner than min) for 0 < x < 3,
    # none beyond x = 3 mm (a miss)
    bv, bf = grid(6.0, 12, z=-2.0)
    bv[:, 2] = np.where(bv[:, 0] > 0, -0.5, -2.0)
    keep = bv[bf][:, :, 0].max(axis=1) <= 3.0
    _write_mesh(tmp_path / "bone.stl", bv, bf[keep])
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(_document(layer), sort_keys=False))
    return ligsim.load_model(str(tmp_path / "m.yaml"))


def test_thickness_from_a_bone_mesh_in_a_model_file(tmp_path):
    """Smith2018ContactMesh's rule, in file units (mm): the distance to the bone along each
    face's inward normal; thinner than min_thickness, or no bone within max_thickness,
    reads as min_thickness."""
    model = _load(tmp_path, {"thickness_from": {"file": "bone.stl", "min_thickness": 1.0,
                                                "max_thickness": 10.0}})
    h = np.asarray(model.params["contact.layer.ef.thickness"])
    x = np.asarray(model.params["contact.layer.ef.a.centroids"])[:, 0]
    np.testing.assert_allclose(h[x < -0.6], 2e-3, rtol=1e-12)  # over the 2 mm bone
    np.testing.assert_allclose(h[(x > 0.6) & (x < 2.4)], 1e-3, rtol=1e-12)  # 0.5 mm → min
    np.testing.assert_allclose(h[x > 3.6], 1e-3, rtol=1e-12)  # no bone → min


@pytest.mark.parametrize("layer,message", [
    ({"thickness": 2.0, "thickness_from": {"file": "bone.stl", "min_thickness": 1.0,
                                           "max_thickness": 10.0}},
     "contacts.layer.layer: give thickness or thickness_from, not both; got thickness 2.0"),
    ({"thickness_from": {"file": "bone.stl", "min_thickness": 1.0, "max_thickness": 10.0,
                         "mode": "ray"}},
     "contacts.layer.layer.thickness_from.mode: unknown field (one of file, min_thickness, "
     "max_thickness); got 'mode'"),
    ({"thickness_from": {"file": "bone.stl", "min_thickness": 2.0, "max_thickness": 1.0}},
     "contacts.layer.layer.thickness_from.max_thickness: must exceed min_thickness; got 1.0"),
    ({"thickness_from": {"file": "bone.stl", "min_thickness": 0, "max_thickness": 1.0}},
     "contacts.layer.layer.thickness_from.min_thickness: must be a length > 0; got 0"),
])
def test_bad_thickness_from_gets_one_clear_line(tmp_path, layer, message):
    with pytest.raises(ModelError) as info:
        _load(tmp_path, layer)
    assert str(info.value) == f"{tmp_path / 'm.yaml'}: {message}"
