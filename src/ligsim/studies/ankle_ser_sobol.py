"""Seed 000 as a global analysis: stiffness uncertainty to medial clear space and dPTTL.

The bundled ``ankle-ser`` model, [S0]'s lateral translation test at neutral flexion (45 N
axial preload, then 30 N lateral force on the talus), every injury stage of
:data:`ligsim.studies.ankle_ser.STAGES` as a condition axis (removed ligaments at zero
stiffness), and a Saltelli sweep over four relative stiffness factors, one per ligament
group. Sobol S1/ST of the medial clear space and of the dPTTL tension, per stage.

The factors' spread is an ASSUMPTION (log-normal, sigma 0.25: a coefficient of variation
of about 25 %, the order of the between-specimen scatter of ligament stiffness; no
published distribution for these groups was transcribed). The ligament-strength part of
the issue (rupture thresholds) is not sampled: the model has no strength parameter that
acts in a single protocol run.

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
from ligsim.studies.ankle_ser import STAGES
from ligsim.studies.result import StudyResult
from ligsim.sweeps import SweepSpec, sweep
from ligsim.sweeps.sobol import sobol_indices

__all__ = ["DEFAULT_N", "GROUPS", "protocol_document", "reproduce", "sweep_document"]

#: Saltelli base size N of ``ligsim reproduce`` (``--n`` grows it): the smallest power of
#: two whose run stays within CI's budget; its indices are indicative only (see report).
DEFAULT_N = 8
#: Ligament groups whose stiffness share one factor.
GROUPS = {"deep_deltoid": ["dPTTL"], "superficial_deltoid": ["TNL", "TSL", "TCL", "sPTTL"],
          "lateral": ["ATFL", "CFL", "PTFL"], "syndesmosis": ["ATiFL", "PTiFL", "IoL"]}
SIGMA = 0.25  # ASSUMPTION: log-normal sigma of each stiffness factor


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


def sweep_document(n: int, protocol: str) -> dict[str, Any]:
    """The Saltelli sweep over the groups' relative stiffness."""
    return {"name": "ankle-ser-sobol", "model": "ankle-ser", "protocol": protocol,
            "method": "saltelli", "n": n, "seed": 0, "chunk": 64,
            "parameters": [{"name": g, "group": [f"elements.{e}.law.stiffness" for e in els],
                            "relative": True,
                            "distribution": {"dist": "lognormal", "median": 1.0,
                                             "sigma": SIGMA}}
                           for g, els in GROUPS.items()]}


def reproduce(out_dir: Path, stage, n: int = DEFAULT_N) -> StudyResult:
    """Run the sweep into ``out_dir/sweep.zarr`` (with its ``protocol.yaml``, ``sweep.yaml``).

    The sweep's store is the one output the study writes itself (it is filled chunk by
    chunk); tables, summary, report and figures come back in the ``StudyResult``.
    """
    out_dir = Path(out_dir)
    protocol = out_dir / "protocol.yaml"
    protocol.write_text(yaml.safe_dump(protocol_document(), sort_keys=False))
    doc = sweep_document(n, str(protocol))
    spec = SweepSpec.parse(doc, "reproduce ankle-ser-sobol")
    (out_dir / "sweep.yaml").write_text(yaml.safe_dump(doc, sort_keys=False))
    stage(f"solving {spec.n_samples} samples x {len(STAGES)} stages")
    ds = sweep(spec, out_dir / "sweep.zarr",
               progress=lambda d, t, s: stage(f"chunk {d}/{t}, {s}"))
    stage("Sobol indices")
    mcs = sobol_indices(ds, "measure", channels=["medial_clear_space"],
                        summaries=("peak", "range"))
    dpttl = sobol_indices(ds.sel(stage=[s for s in STAGES if "dPTTL" not in STAGES[s]]),
                          "force", channels=["dPTTL"], summaries=("peak",))
    table = _combine(mcs, dpttl)
    last = list(STAGES)[-1]
    unconverged = int((~ds["converged"]).sum())
    summary = {"study": "ankle-ser-sobol", "n_base": n, "samples": int(ds.sizes["sample"]),
               "conditions": int(ds["converged"].size), "unconverged": unconverged,
               "max_ci_halfwidth_ST": float(table["ST_conf"].max()),
               "top_factor_mcs_range": _top(mcs, "range")}
    return StudyResult(
        name="ankle-ser-sobol", summary=summary, tables={"sobol_indices": table},
        datasets={"sweep": ds},
        provenance={"ankle-ser": "bundled model", "stiffness spread": f"ASSUMPTION: "
                    f"log-normal factors, sigma {SIGMA}"},
        details={"medial_clear_space": mcs, "dPTTL": dpttl, "sigma": SIGMA},
        scene={"model": load_model("ankle-ser"), "sweep": ds,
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
