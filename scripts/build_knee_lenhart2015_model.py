"""Build the bundled model ``knee-lenhart2015`` from the vendored Lenhart 2015 ``.osim``.

Run from the repository root: ``python scripts/build_knee_lenhart2015_model.py``.

Source: ``src/ligsim/model/library/vendor/jam-resources/lenhart2015.osim`` (opensim-jam-org/
jam-resources, Apache-2.0; see the NOTICE there) and its meshes (``vendor/jam-resources/
Geometry``, ``vendor/opensim-jam/Geometry``). The model keeps the pelvis, the right femur,
patella and tibia, their 76 Blankevoort1991Ligament strands, the wrap surfaces those strands
use (30 strands wrap) and the file's two cartilage contacts (``Smith2018ArticularContactForce``
tf_contact and pf_contact, imported as elastic-foundation pairs on the cartilage meshes).

Two meshes of the file are absent from every public snapshot found, and stand-ins are used
(both NOTICEs say where they come from):

* the femur cartilage: the femur part of JAM's figure mesh combined_tibia_femur_cartilage.stl
  (``scripts/extract_lenhart2015_femur_cartilage.py``);
* the femur bone, to which the femur cartilage's thickness is measured: the femur's
  subchondral bone mesh, the bone surface under the cartilage.

Coordinates, as JAM's passive-flexion example (jam-resources
``matlab/example/PassiveKneeFlexion/healthy/examplePassiveFlexion.m``) has them: knee
flexion prescribed; the other five tibiofemoral and all six patellofemoral coordinates
free; pelvis and hip locked at the file's defaults.

Ellipsoid wraps are ``discretization: smooth`` (exact tangent points and arc), a rule of
cost: the solver takes second derivatives through every wrap, and through OpenSim's
stopped iterations (``opensim``, what the importer maps, equal to OpenSim's lengths to 1e-6)
its first equilibrium solve needed more than 20 GB. ``smooth`` lengths differ from
OpenSim's by about 4e-7 relative (issue 17 note); the OpenSim comparisons switch back with
``ligsim.model.wrap_paths.with_ellipsoid_discretization``.

Muscle tone (the example's 2 % activation of every muscle), an ASSUMPTION stated before any
result: each Millard2012EquilibriumMuscle whose path points all lie on the kept bodies and
that spans the knee (its path reaches the patella or the tibia from the pelvis or the femur)
becomes a straight cable through the file's path points with constant tension 0.02 ×
max_isometric_force (active force at optimal fibre length; the force-length curve, the
passive force, the tendon and the muscles' own wrap surfaces are ignored). The gastrocnemii
end on the dropped foot and are left out; so is gravity (the example's supine leg has
it).
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from pathlib import Path

from ligsim.io.mesh import read_meshes
from ligsim.io.osim_contact import relative_mesh_files
from ligsim.io.osim_import import import_osim, keep_bodies
from ligsim.io.yaml_model import save_model
from ligsim.model import Model

ROOT = Path(__file__).resolve().parents[1]
LIBRARY = ROOT / "src/ligsim/model/library"
SOURCE = LIBRARY / "vendor/jam-resources/lenhart2015.osim"
OUT = LIBRARY / "knee-lenhart2015.yaml"
KNEE_BODIES = ("pelvis", "femur_r", "femur_distal_r", "patella_r", "tibia_proximal_r",
               "tibia_r")
STAND_INS = {"lenhart2015-R-femur-bone.stl": "lenhart2015-R-femur-subchondral-bone.stl"}
FREE = ("knee_add_r", "knee_rot_r", "knee_tx_r", "knee_ty_r", "knee_tz_r", "pf_flex_r",
        "pf_rot_r", "pf_tilt_r", "pf_tx_r", "pf_ty_r", "pf_tz_r")
TONE = 0.02  # activation of JAM's passive-flexion example
PROXIMAL, DISTAL = {"pelvis", "femur_r"}, {"patella_r", "tibia_r"}


def muscle_tone(osim: Path) -> dict[str, dict]:
    """Constant-tension cables standing for the knee-spanning muscles at 2 % activation."""
    cables = {}
    for muscle in ET.parse(osim).getroot().iter("Millard2012EquilibriumMuscle"):
        points = [p for p in muscle.iter("PathPoint")]
        bodies = [os.path.basename(p.findtext("socket_parent_frame", "")) for p in points]
        if not (set(bodies) <= set(KNEE_BODIES) and PROXIMAL & set(bodies)
                and DISTAL & set(bodies)):
            continue
        path = [{"body": b, "position": [float(v) for v in p.findtext("location").split()]}
                for b, p in zip(bodies, points, strict=True)]
        force = TONE * float(muscle.findtext("max_isometric_force"))
        cables[f"{muscle.get('name')}_tone"] = {
            "kind": "muscle", "path": path, "law": {"type": "ConstantForce", "force": force}}
    return cables


def build() -> dict:
    """The bundled document: the knee of the vendored file, its contacts and muscle tone."""
    doc, report = import_osim(SOURCE, geometry_dirs=(LIBRARY / "vendor/opensim-jam/Geometry",),
                              mesh_substitutes=STAND_INS)
    doc = keep_bodies(doc, KNEE_BODIES, report)
    for joint in doc["joints"].values():
        for name, c in joint["coordinates"].items():
            c["mode"] = ("prescribed" if name == "knee_flex_r" else
                         "free" if name in FREE else "locked")
    for surface in doc["wraps"].values():
        if surface["type"] == "ellipsoid":
            surface["discretization"] = "smooth"
    report.assume("ellipsoid wraps: discretization smooth (exact tangent points), not "
                  "OpenSim's polyline: the solver differentiates twice through them")
    tone = muscle_tone(SOURCE)
    doc["elements"].update(tone)
    report.assume(f"muscle tone: {len(tone)} knee-spanning muscles as straight constant-"
                  f"tension cables at {TONE:.0%} of max_isometric_force ("
                  + ", ".join(f"{n} {e['law']['force']:.1f} N" for n, e in tone.items())
                  + "); gastrocnemii (on the dropped foot) and gravity left out")
    doc["name"] = "knee-lenhart2015"
    doc["description"] = (
        "Lenhart et al. 2015 right knee (opensim-jam-org/jam-resources lenhart2015.osim, "
        "Apache-2.0): 76 Blankevoort1991 ligament strands, 30 of them wrapping over "
        "ellipsoids and a cylinder as in OpenSim; tibiofemoral and patellofemoral cartilage "
        "contact as elastic foundations on the file's meshes (the femur cartilage and the "
        "femur bone it is measured to are stand-ins, see vendor/opensim-jam/NOTICE); knee "
        "flexion prescribed, the 11 other knee coordinates free, the knee-spanning muscles "
        "at 2 % tone. Built by scripts/build_knee_lenhart2015_model.py.")
    doc["metadata"] = {"source": "vendor/jam-resources/lenhart2015.osim",
                       "import_report": {"unmapped": report.unmapped, "lossy": report.lossy,
                                         "assumptions": report.assumptions}}
    return doc


if __name__ == "__main__":
    document = relative_mesh_files(build(), LIBRARY)  # meshes named beside the YAML
    save_model(Model.from_spec(document, meshes=read_meshes(document, base_dir=LIBRARY),
                               source=str(SOURCE)), OUT, overwrite=True)
    print(f"wrote {OUT}")
