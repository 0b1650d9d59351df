"""Build ``lenhart2015_knee_ligaments.osim``: the Lenhart 2015 knee ligament fibres in OpenSim.

Run from the repository root (needs the ``opensim`` package)::

    python tests/data/make_lenhart_fixture.py

Source of every ligament number: ``../shared/data/lenhart2015_knee_ligaments.csv``
(columns p1_*, p2_*, linear_stiffness, slack_length, transition_strain; its ``source``
column: clnsmith/opensim-jam ``models/lenhart2015/lenhart2015.osim`` @fb77705). The
patella's default position (tx, ty, tz = 0.053, 0.005, 0.004 m) is from
``../shared/data/README.md`` section 3.2 A (same source).

What the fixture leaves out or assumes, on purpose:

* Wrap objects: the CSV names them (``Med_Lig_r``, ``PatTen_r``, ...) but gives no
  geometry, so every fibre is a straight line here.
* ITB1 is left out: it spans pelvis, femur_r and tibia_r, bodies outside this fixture.
* The joints are ASSUMPTION: femur_distal_r is welded to ground; the tibiofemoral and
  patellofemoral joints are 6-coordinate CustomJoints (rotations about z, x, y, then
  translations along x, y, z) whose default pose puts the femur and tibia frames together
  and the patella at the position above. The CSV's straight-line lengths at the default
  pose (``straight_len_default_pose_m``) confirm that placement. Only the default pose is
  used by the tests.
* ``damping_coefficient`` keeps the class default (0.003); it adds no force at rest.
"""

from __future__ import annotations

import csv
from pathlib import Path

CSV = Path(__file__).resolve().parents[3] / "shared/data/lenhart2015_knee_ligaments.csv"
OUT = Path(__file__).with_name("lenhart2015_knee_ligaments.osim")
BODIES = ("femur_distal_r", "tibia_proximal_r", "patella_r")
PATELLA_DEFAULT_M = (0.053, 0.005, 0.004)
TRANSITION_STRAIN = 0.06  # the CSV's "0.06 (class default; not set in file)"


def _add_custom_joint(osim, model, name, parent, child, defaults):
    """Add a CustomJoint with rotations z, x, y and translations x, y, z (default values given)."""
    st = osim.SpatialTransform()
    axes = [(0, 0, 1), (1, 0, 0), (0, 1, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
    coords = [f"{name}_{c}" for c in ("rz", "rx", "ry", "tx", "ty", "tz")]
    for i, (axis, coord) in enumerate(zip(axes, coords, strict=True)):
        ta = st.getTransformAxis(i)
        ta.setAxis(osim.Vec3(*axis))
        ta.append_coordinates(coord)
        ta.set_function(osim.LinearFunction(1.0, 0.0))
    zero = osim.Vec3(0, 0, 0)
    joint = osim.CustomJoint(name, parent, zero, zero, child, zero, zero, st)
    model.addJoint(joint)
    for i in range(6):
        joint.upd_coordinates(i).setDefaultValue(defaults[i])


def build(osim):
    """The fixture model."""
    model = osim.Model()
    model.setName("lenhart2015_knee_ligaments")
    model.setGravity(osim.Vec3(0, 0, 0))
    bodies = {}
    for name in BODIES:
        bodies[name] = osim.Body(name, 1.0, osim.Vec3(0, 0, 0), osim.Inertia(1e-3))
        model.addBody(bodies[name])
    zero = osim.Vec3(0, 0, 0)
    model.addJoint(osim.WeldJoint("femur_weld", model.getGround(), zero, zero,
                                  bodies["femur_distal_r"], zero, zero))
    _add_custom_joint(osim, model, "knee_r", bodies["femur_distal_r"],
                      bodies["tibia_proximal_r"], [0.0] * 6)
    _add_custom_joint(osim, model, "pf_r", bodies["femur_distal_r"], bodies["patella_r"],
                      [0.0, 0.0, 0.0, *PATELLA_DEFAULT_M])
    with CSV.open() as f:
        for row in csv.DictReader(f):
            if row["p1_frame"] not in BODIES or row["p2_frame"] not in BODIES:
                continue  # ITB1
            lig = osim.Blankevoort1991Ligament()
            lig.setName(row["name"])
            lig.set_linear_stiffness(float(row["linear_stiffness"]))
            lig.set_slack_length(float(row["slack_length"]))
            lig.set_transition_strain(TRANSITION_STRAIN)
            path = lig.updGeometryPath()
            for k in ("p1", "p2"):
                loc = osim.Vec3(*(float(row[f"{k}_{c}"]) for c in "xyz"))
                path.appendNewPathPoint(f"{row['name']}-{k.upper()}", bodies[row[f"{k}_frame"]],
                                        loc)
            model.addForce(lig)
    model.finalizeConnections()
    model.initSystem()
    return model


def main() -> None:
    """Write the fixture next to this script."""
    import opensim as osim

    build(osim).printToXML(str(OUT))
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
