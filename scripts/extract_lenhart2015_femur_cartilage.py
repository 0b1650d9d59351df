"""Extract the Lenhart 2015 femur cartilage mesh from OpenSim JAM's combined figure mesh.

Run from the repository root with the combined mesh of ``clnsmith/opensim-jam`` (commit
dd483ab5917b92ce184520f7b2720ed85323eb96, Apache-2.0) as the argument::

    git -C opensim-jam show \
        dd483ab:documentation/figures/contact/combined_tibia_femur_cartilage.stl > combined.stl
    python scripts/extract_lenhart2015_femur_cartilage.py combined.stl

The femur cartilage file ``lenhart2015-R-femur-cartilage.stl`` of the Lenhart 2015 model is
absent from every public snapshot found (its blob is missing from opensim-jam-org/
jam-resources and clnsmith/opensim-jam). JAM's documentation figure
``combined_tibia_femur_cartilage.stl`` holds the femur and tibia cartilage together, in
their own body frames (which coincide at the knee's default pose). Its connected parts are
one femur cartilage and the two tibial plateaus. The script checks that the plateaus are
the vendored tibia cartilage (every vertex within 1e-8 m of one of it, both ways) and writes
the rest, the femur cartilage, as binary STL; vertices are copied, never computed.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import trimesh
from scipy.spatial import cKDTree

ROOT = Path(__file__).resolve().parents[1]
VENDOR = ROOT / "src/ligsim/model/library/vendor"
TIBIA = VENDOR / "jam-resources/Geometry/lenhart2015-R-tibia-cartilage.stl"
OUT = VENDOR / "opensim-jam/Geometry/lenhart2015-R-femur-cartilage.stl"
TOLERANCE = 1e-8  # m: float32 rounding of coordinates near 0.03 m is about 2e-9


def extract(combined: Path) -> trimesh.Trimesh:
    """The femur cartilage part of the combined mesh, after checking the other parts."""
    parts = sorted(trimesh.load(combined, force="mesh").split(only_watertight=False),
                   key=lambda m: -len(m.faces))
    femur, plateaus = parts[0], trimesh.util.concatenate(parts[1:])
    tibia = trimesh.load(TIBIA, force="mesh")
    there = cKDTree(tibia.vertices).query(plateaus.vertices)[0].max()
    back = cKDTree(plateaus.vertices).query(tibia.vertices)[0].max()
    if len(parts) != 3 or max(there, back) > TOLERANCE or len(plateaus.faces) != len(
            tibia.faces):
        raise SystemExit(f"{combined}: expected femur cartilage + the tibia cartilage of "
                         f"{TIBIA.name}; got {len(parts)} parts, vertex distance "
                         f"{max(there, back):.3g} m")
    print(f"tibia plateaus match {TIBIA.name}: max vertex distance {max(there, back):.2e} m, "
          f"{len(tibia.faces)} faces")
    return femur


if __name__ == "__main__":
    femur = extract(Path(sys.argv[1]))
    femur.export(OUT)
    print(f"wrote {OUT}: {len(femur.faces)} faces, area {femur.area * 1e4:.2f} cm^2, "
          f"bounds {np.round(femur.bounds, 4).tolist()} m")
