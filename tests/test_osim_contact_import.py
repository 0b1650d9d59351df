"""Import of OpenSim JAM's Smith 2018 cartilage contact (the vendored Lenhart 2015 knee).

Checks: the two ``Smith2018ArticularContactForce`` pairs map field by field from the XML;
a mesh file that is absent is reported by name, not dropped silently; a substituted file is
reported as an assumption; the imported pairs compile, with the per-face thicknesses that
``Smith2018ContactMesh``'s rule gives (min_thickness ≤ h ≤ max_thickness, min where the bone
is missed); the bundled model's contact presses the tibia and the patella away from the
femur at the default pose (force along the tibia's long axis, patella pushed anteriorly).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import jax.numpy as jnp
import numpy as np
import pytest

import ligsim
from ligsim.io.osim_import import import_osim

pytest.importorskip("trimesh")

VENDOR = Path(ligsim.__file__).parent / "model/library/vendor"
OSIM = VENDOR / "jam-resources/lenhart2015.osim"
STAND_INS = {"lenhart2015-R-femur-bone.stl": "lenhart2015-R-femur-subchondral-bone.stl"}


def _import(**kw):
    return import_osim(OSIM, **kw)


def test_missing_femur_meshes_are_reported_by_name():
    """Without the stand-ins folder the femur cartilage is not found: both pairs are
    reported as not mapped, naming the file, and no contact is made up."""
    doc, report = _import()
    assert doc["contacts"] == {}
    lines = [u for u in report.unmapped if "contact mesh femur_cartilage" in u]
    assert len(lines) == 1 and "mesh file lenhart2015-R-femur-cartilage.stl not found" in lines[0]
    for force in ("tf_contact", "pf_contact"):
        assert any(u.startswith(f"force {force}: Smith2018ArticularContactForce not mapped: "
                                f"its mesh femur_cartilage did not map") for u in report.unmapped)


def test_contact_pairs_map_field_by_field():
    doc, report = _import(geometry_dirs=(VENDOR / "opensim-jam/Geometry",),
                          mesh_substitutes=STAND_INS)
    assert set(doc["contacts"]) == {"tf_contact", "pf_contact"}
    assert report.mapped["contact pairs"] == 2
    assert not [u for u in report.unmapped if "contact" in u or "Smith2018" in u]
    assert any("femur_cartilage: mesh_back_file lenhart2015-R-femur-bone.stl replaced by "
               "lenhart2015-R-femur-subchondral-bone.stl" in a for a in report.assumptions)
    root = ET.parse(OSIM).getroot()
    meshes = {m.get("name"): m for m in root.iter("Smith2018ContactMesh")}
    for force in root.iter("Smith2018ArticularContactForce"):
        pair = doc["contacts"][force.get("name")]
        cast = meshes[force.findtext("socket_casting_mesh").split("/")[-1]]
        target = meshes[force.findtext("socket_target_mesh").split("/")[-1]]
        assert pair["body_a"] == cast.findtext("socket_frame").split("/")[-1]
        assert pair["body_b"] == target.findtext("socket_frame").split("/")[-1]
        assert Path(pair["surface_a"]["file"]).name == cast.findtext("mesh_file")
        assert pair["options"] == {
            "layers": "series", "law": force.findtext("elastic_foundation_formulation"),
            "proximity": "ray", "min_proximity": float(force.findtext("min_proximity")),
            "max_proximity": float(force.findtext("max_proximity"))}
        for side, node in (("layer", cast), ("target_layer", target)):
            layer = pair[side]
            assert layer["elastic_modulus"] == float(node.findtext("elastic_modulus"))
            assert layer["poissons_ratio"] == float(node.findtext("poissons_ratio"))
            back = layer["thickness_from"]
            assert back["min_thickness"] == float(node.findtext("min_thickness"))
            assert back["max_thickness"] == float(node.findtext("max_thickness"))
            assert Path(back["file"]).name == STAND_INS.get(
                node.findtext("mesh_back_file"), node.findtext("mesh_back_file"))


@pytest.fixture(scope="module")
def knee():
    return ligsim.load_model("knee-lenhart2015")


def test_per_face_thicknesses_follow_the_smith2018_rule(knee):
    """Every face's thickness lies in [min, max]; most articular faces are measured (not
    min) and physiological (median 1-4 mm); faces facing away from the bone read as min."""
    for name, n_a, n_b in (("tf_contact", 8602, 29782), ("pf_contact", 6052, 29782)):
        h_a = np.asarray(knee.params[f"contact.{name}.ef.thickness"])
        h_b = np.asarray(knee.params[f"contact.{name}.ef.target_thickness"])
        assert h_a.shape == (n_a,) and h_b.shape == (n_b,)
        for h in (h_a, h_b):
            assert h.min() >= 1e-3 - 1e-15 and h.max() <= 1e-2
            measured = h[h > 1e-3 + 1e-12]
            assert 0.3 < measured.size / h.size < 0.9  # the articular side, not the back
            assert 1e-3 < np.median(measured) < 4e-3


def test_bundled_contact_pushes_the_bones_apart_at_the_default_pose(knee):
    """At the file's default pose the cartilage overlaps slightly: the femur pushes the
    tibia distally (along -y of the tibia frame) and the patella anteriorly (+x)."""
    from ligsim.contact.ef_pairs import ef_pair_outputs
    from ligsim.model.kinematics import body_poses

    st = knee.structure
    params = {k: jnp.asarray(v) for k, v in knee.params.items()}
    rot, org = body_poses(st, params, jnp.asarray(knee.params["coordinate_value"]))
    force = {}
    for entry in st.contacts:  # force on body A (tibia, patella) in ground
        a, b = entry[1], entry[2]
        out = ef_pair_outputs(entry, params, (rot[a], org[a]), (rot[b], org[b]))
        force[entry[0]] = np.asarray(rot[a]).T @ np.asarray(out["force"])
    f_tibia, f_patella = force["tf_contact"], force["pf_contact"]
    assert f_tibia[1] < -10 and abs(f_tibia[1]) > np.abs(f_tibia[[0, 2]]).max()
    assert f_patella[0] > 1


def test_cli_import_writes_a_model_that_loads_with_its_contacts(tmp_path, capsys):
    """``ligsim model import --geometry --substitute --out``: the written model names its
    meshes relative to itself and loads with both contact pairs."""
    from ligsim.cli import main

    out = tmp_path / "sub" / "knee.yaml"
    out.parent.mkdir()
    argv = ["model", "import", str(OSIM), "--keep-bodies",
            "pelvis,femur_r,femur_distal_r,patella_r,tibia_proximal_r,tibia_r",
            "--geometry", str(VENDOR / "opensim-jam/Geometry"), "--substitute",
            "lenhart2015-R-femur-bone.stl=lenhart2015-R-femur-subchondral-bone.stl",
            "--out", str(out)]
    assert main(argv) == 0
    assert "2 contact pairs" in capsys.readouterr().out
    import yaml

    pairs = yaml.safe_load(out.read_text())["contacts"].values()
    files = [p[s]["file"] for p in pairs for s in ("surface_a", "surface_b")]
    assert files and not any(Path(f).is_absolute() for f in files)  # relative to the file
    model = ligsim.load_model(out)
    assert [c[0] for c in model.structure.contacts] == ["tf_contact", "pf_contact"]


def test_cli_bad_substitute_gets_one_clear_line(capsys):
    from ligsim.cli import main

    assert main(["model", "import", str(OSIM), "--substitute", "bone.stl"]) != 0
    assert capsys.readouterr().err == (
        "ligsim: error: --substitute: must be NAME=FILE (a mesh file name of the .osim and "
        "the file to read instead); got 'bone.stl'\n")
