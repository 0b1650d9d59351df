"""Issue 14: the knee-tka-passive protocol with the J-curve clips read along a fixed axis.

The bundled knees read each condyle arc's clip at the dish's local normal, which turns
about 30 times faster than the bones in the congruent dish, and three manual load cases
stall at a fold this makes (``scripts/knee_tka_passive_stall.py``). This script builds
each variant again with ``clip_axis`` = the insert's up axis on both tibiofemoral pairs
(in memory; the bundled files are untouched) and prints, for the bundled and the
fixed-axis model: the load cases that did not converge, the Table 1 laxities, and the
largest change of each passive kinematic over the cases both solved, with the squat's
largest change for comparison. Rerun: ``python scripts/knee_tka_clip_axis.py`` (about
6 min warm on 2 cores). Session 13's result is in the knee-tka report and the issue-14
note.
"""
import tempfile
from pathlib import Path

import yaml

import ligsim
from ligsim.io.yaml_model import bundled_models, load_model
from ligsim.studies import knee_tka as K
from ligsim.studies.knee_tka_diagnosis import largest_changes

ligsim.configure()
INSERT_UP = [0, 1, 0]   # the insert's top-plane normal in the bundled files


def fixed_axis_model(variant: str, folder: Path):
    """The bundled ``variant`` with its tibiofemoral clips read along ``INSERT_UP``."""
    doc = yaml.safe_load(bundled_models()[K.VARIANTS[variant]].read_text())
    for side in ("tf_medial", "tf_lateral"):
        doc["contacts"][side]["surface_a"]["clip_axis"] = INSERT_UP
    path = folder / f"knee-tka-{variant}-clip-axis.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return load_model(path)


with tempfile.TemporaryDirectory() as tmp:
    for variant in K.VARIANTS:
        models = {"bundled": K.load_variant(variant),
                  "clip_axis": fixed_axis_model(variant, Path(tmp))}
        passive = {name: K.passive_flexion(m, variant) for name, m in models.items()}
        for name, table in passive.items():
            laxity = {k: round(v, 2) for k, v in K.laxity_ranges(table).items()}
            print(f"{variant} {name}: not converged {sorted(table.attrs['failed'])}, "
                  f"laxity {laxity}")
        print(f"{variant} passive, largest change (value, case, flexion deg):",
              largest_changes(passive["bundled"], passive["clip_axis"],
                              ["manual", "flexion_deg"]))
        grid = K.flexion_grid()
        squats = {name: K.squat_table(K.squat(m, grid, variant=variant))
                  for name, m in models.items()}
        print(f"{variant} squat, largest change:",
              largest_changes(squats["bundled"], squats["clip_axis"], ["flexion_deg"]))
        print(flush=True)
