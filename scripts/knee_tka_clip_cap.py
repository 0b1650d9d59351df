"""Issue 14: the knee-tka-passive protocol with each J-curve condyle as one solid (clip: cap).

The bundled knees gate each condyle arc by a smooth clip weight (``blend: 1.0``), whose
energy folds where the congruent dish slides the contact point across the blend, and
three manual load cases stall there (``scripts/knee_tka_passive_stall.py``). With
``clip: cap`` the two arcs are one solid with one contact at its deepest point
(:func:`ligsim.contact.pairs.cap_overlaps`): exact for a sphere clipped by a plane in a
dish, no clip weight. This script builds each variant in memory
(``knee_tka_diagnosis.tf_clip_document``; the bundled files are untouched) as

- ``gate``: the bundled knee;
- ``cap``: both tibiofemoral pairs with ``clip: cap`` and a 0.002 mm smooth maximum over
  the two arcs (``knee_tka_diagnosis.CAP_BLEND_MM``);
- ``cap_dish_only``: ``cap`` with the insert's flat top moved 1 m up, so that each
  condyle meets its dish sphere alone (added after ``cap`` had been run: its distal
  hemisphere's edge dug into the flat top beside the dish);

and prints for each the load cases that did not converge, the Table 1 laxities, and the
largest change of each passive kinematic from ``gate`` over the cases both solved, with
the squat's largest change.

Rule for adopting ``clip: cap`` in the bundled knees, stated in session 14 before this
script was first run: (1) every passive load case of both variants converges; (2) no squat
kinematic moves by more than 0.05 deg or 0.05 mm at any frame; (3) no passive kinematic
that converged with the gate model moves by more than 0.1 deg or 0.1 mm (the 1 mm blend is
crossed within tens of micrometres of bone travel, so the exact surface should move a
converged solution by far less; more means another branch).

Rerun: ``python scripts/knee_tka_clip_cap.py`` (about 6 min warm on 2 cores). Session
14's result is in the knee-tka report and the issue-14 note.
"""
import ligsim
from ligsim.model.model import Model
from ligsim.studies import knee_tka as K
from ligsim.studies.knee_tka_diagnosis import GROUPS, largest_changes, tf_clip_document

ligsim.configure()
CONFIGS = ("gate", "cap", "cap_dish_only")


def build(variant: str, config: str) -> Model:
    """``variant`` in one of the ``CONFIGS``."""
    doc = tf_clip_document(variant, "gate" if config == "gate" else "cap")
    if config == "cap_dish_only":
        for side in GROUPS["tf_contact"]:
            top = doc["contacts"][side]["surface_b"]["parts"][0]
            assert top["type"] == "plane", top
            top["point"][1] = 1000.0
    return Model.from_spec(doc, source=f"{K.VARIANTS[variant]} ({config})")


def passive(model, variant):
    """The passive protocol's table, or the message of its neutral case's stall."""
    try:
        return K.passive_flexion(model, variant)
    except ligsim.ConvergenceError as err:
        return str(err)


for variant in K.VARIANTS:
    grid = K.flexion_grid()
    gate = build(variant, "gate")
    gate_passive = passive(gate, variant)
    gate_squat = K.squat_table(K.squat(gate, grid, variant=variant))
    for config in CONFIGS:
        model = gate if config == "gate" else build(variant, config)
        table = gate_passive if config == "gate" else passive(model, variant)
        if isinstance(table, str):
            print(f"{variant} {config}: the neutral case did not converge: {table}")
        else:
            laxity = {k: round(v, 2) for k, v in K.laxity_ranges(table).items()}
            print(f"{variant} {config}: not converged {sorted(table.attrs['failed'])}, "
                  f"laxity {laxity}")
            if config != "gate":
                print(f"{variant} {config} passive, largest change from gate (value, case, "
                      "flexion deg):",
                      largest_changes(gate_passive, table, ["manual", "flexion_deg"]))
        if config != "gate":
            try:
                squat = K.squat_table(K.squat(model, grid, variant=variant))
                print(f"{variant} {config} squat, largest change from gate:",
                      largest_changes(gate_squat, squat, ["flexion_deg"]))
            except ligsim.ConvergenceError as err:
                print(f"{variant} {config} squat: {err}")
        print(flush=True)
