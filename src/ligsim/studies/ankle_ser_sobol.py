"""Seed 000 as a global analysis: stiffness and strength uncertainty to MCS and dPTTL.

The bundled ``ankle-ser`` model, [S0]'s lateral translation test at neutral flexion (45 N
axial preload, then 30 N lateral force on the talus), every injury stage of
:data:`ligsim.studies.ankle_ser.STAGES` as a condition axis (removed ligaments at zero
stiffness), and a Saltelli sweep over relative factors on the quantities [S0] identifies
("the joint stiffness of talocrural and subtalar joints as well as the ligament strength
coefficient", its supplementary caption), plus one factor per ligament group:

- ``talocrural_stiffness``, ``subtalar_stiffness``: every FDK stiffness of that joint
  (:data:`ligsim.studies.ankle_ser.JOINT_DOFS`) scaled together;
- ``ligament_strength``: the ligament strength coefficient, which scales every ligament's
  stiffness (the model's rule; it is not a rupture threshold: [S0]'s model, like this one,
  tears ligaments by removing them, not by a failure force);
- ``deep_deltoid`` ... ``syndesmosis``: the stiffness of one ligament group's bundles.

Sobol S1/ST of the medial clear space and of the dPTTL tension, per stage, and how far
they moved from N/2 to N (:func:`ligsim.sweeps.sobol.sobol_convergence`).

The factors' spread is an ASSUMPTION (log-normal, sigma 0.25: a coefficient of variation
of about 25 %, the order of the between-specimen scatter of ligament stiffness; no
published distribution of these quantities was transcribed).

References
----------
.. [S0] Seed 000 (``../shared/seeds/``): robotic cadaver SER ankle study.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from ligsim.injury import stage_axis
from ligsim.io.yaml_model import load_model
from ligsim.model.model import Model
from ligsim.studies.ankle_ser import JOINT_DOFS, STAGES
from ligsim.studies.result import StudyResult
from ligsim.sweeps import SweepSpec, sweep
from ligsim.sweeps.sobol import CONVERGED_WITHIN, is_converged, sobol_convergence

__all__ = ["DEFAULT_N", "GROUPS", "factor_paths", "protocol_document", "reproduce",
           "sweep_document"]

#: Saltelli base size N of ``ligsim reproduce`` (``--n`` grows it), by a rule fixed before
#: measuring: the largest power of two whose ``ligsim reproduce ankle-ser-sobol --n N``
#: takes at most 60 s on two cores with the compile cache warm (measured, session 6:
#: N = 512 in 39 s, N = 1024 in 66 s). The report says whether the indices converged.
DEFAULT_N = 512
#: Ligament groups whose stiffness share one factor.
GROUPS = {"deep_deltoid": ["dPTTL"], "superficial_deltoid": ["TNL", "TSL", "TCL", "sPTTL"],
          "lateral": ["ATFL", "CFL", "PTFL"], "syndesmosis": ["ATiFL", "PTiFL", "IoL"]}
SIGMA = 0.25  # ASSUMPTION: log-normal sigma of each factor


def factor_paths(model: Model) -> dict[str, list[str]]:
    """Factor name -> the model paths it scales (all relative, multiplying one another)."""
    joints = {f"{joint}_stiffness": [f"joints.{joint}.coordinates.{c}.stiffness.stiffness"
                                     for c in dofs] for joint, dofs in JOINT_DOFS.items()}
    strength = [f"elements.{e}.law.stiffness" for e, kind in
                zip(model.element_names, model.structure.element_kinds, strict=True)
                if kind == "ligament"]
    groups = {g: [f"elements.{e}.law.stiffness" for e in els] for g, els in GROUPS.items()}
    return {**joints, "ligament_strength": strength, **groups}


def protocol_document() -> dict[str, Any]:
    """The lateral translation test at neutral flexion, stages as a condition axis."""
    return {
        "name": "ankle-ser-lateral-stages",
        "units": {"angle": "deg", "length": "mm", "moment": "N*m"},
        "conditions": {"stage": stage_axis(STAGES)},
        "steps": [{"name": "preload", "prescribed": {"flexion": 0.0},
                   "loads": {"axial_preload": 45.0}, "increments": 2},
                  {"name": "lateral_translation", "loads": {"lateral_force": 30.0},
                   "increments": 8}],
        "metadata": {"source": "[S0] Experimental Setup (45 N preload, 30 N lateral force)"},
    }


def sweep_document(n: int, protocol: str, model: Model | None = None) -> dict[str, Any]:
    """The Saltelli sweep over :func:`factor_paths`, each a relative log-normal factor.

    ``model``: the ``ankle-ser`` model whose paths the factors scale (loaded when omitted).
    """
    model = model or load_model("ankle-ser")
    return {"name": "ankle-ser-sobol", "model": "ankle-ser", "protocol": protocol,
            "method": "saltelli", "n": n, "seed": 0, "chunk": 256,
            "parameters": [{"name": name, "group": paths, "relative": True,
                            "distribution": {"dist": "lognormal", "median": 1.0,
                                             "sigma": SIGMA}}
                           for name, paths in factor_paths(model).items()]}


def reproduce(out_dir: Path, stage, n: int = DEFAULT_N) -> StudyResult:
    """Run the sweep into ``out_dir/sweep.zarr`` (with its ``protocol.yaml``, ``sweep.yaml``).

    The sweep's store is the one output the study writes itself (it is filled chunk by
    chunk); tables, summary, report and figures come back in the ``StudyResult``.
    """
    out_dir = Path(out_dir)
    protocol = out_dir / "protocol.yaml"
    protocol.write_text(yaml.safe_dump(protocol_document(), sort_keys=False))
    model = load_model("ankle-ser")
    doc = sweep_document(n, str(protocol), model)
    spec = SweepSpec.parse(doc, "reproduce ankle-ser-sobol")
    (out_dir / "sweep.yaml").write_text(yaml.safe_dump(doc, sort_keys=False))
    stage(f"solving {spec.n_samples} samples x {len(STAGES)} stages")
    ds = sweep(spec, out_dir / "sweep.zarr",
               progress=lambda d, t, s: stage(f"chunk {d}/{t}, {s}"))
    stage("Sobol indices")
    mcs = sobol_convergence(ds, "measure", channels=["medial_clear_space"],
                            summaries=("peak", "range"))
    dpttl = sobol_convergence(ds.sel(stage=[s for s in STAGES if "dPTTL" not in STAGES[s]]),
                              "force", channels=["dPTTL"], summaries=("peak",))
    table = _combine(mcs, dpttl)
    last = list(STAGES)[-1]
    unconverged = int((~ds["converged"]).sum())
    summary = {"study": "ankle-ser-sobol", "n_base": n, "samples": int(ds.sizes["sample"]),
               "conditions": int(ds["converged"].size), "unconverged": unconverged,
               "max_ci_halfwidth_ST": float(table["ST_conf"].max()),
               "max_ST_change_half_to_full": float(table["ST_change"].max()),
               "converged": is_converged(table, CONVERGED_WITHIN),
               "top_factor_mcs_range": _top(mcs, "range")}
    return StudyResult(
        name="ankle-ser-sobol", summary=summary, tables={"sobol_indices": table},
        datasets={"sweep": ds},
        provenance={"ankle-ser": "bundled model", "factor spread": f"ASSUMPTION: "
                    f"log-normal factors, sigma {SIGMA}"},
        details={"medial_clear_space": mcs, "dPTTL": dpttl, "sigma": SIGMA,
                 "converged_within": CONVERGED_WITHIN},
        scene={"model": model, "sweep": ds,
               "score_name": f"peak medial clear space at {last}",
               "score": ds["measure"].sel(channel="medial_clear_space", stage=last)
                                     .max("frame").values})


def _combine(*tables):
    import pandas as pd

    return pd.concat(tables, ignore_index=True)


def _top(table, summary: str) -> dict[str, str]:
    t = table[table["summary"] == summary]
    return {stage: str(g.sort_values("ST").iloc[-1]["parameter"])
            for stage, g in t.groupby("stage")}
