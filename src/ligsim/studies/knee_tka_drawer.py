"""Anterior-posterior drawer of the knee-tka models against Markolf et al. 1984 (issue 14).

Markolf, Kochan and Amstutz (1984) measured the total AP displacement of relaxed native
knees between +200 N and -200 N on the tibia, at 0, 20 and 90 deg of flexion
(``data/markolf1984_ap_laxity.csv``, DERIVED from the abstract). The squat and passive
rigs hold the ankle in AP, so a force on the tibia would be carried by the rig; the drawer
needs its own rig, built here from a bundled knee (:func:`drawer_rig`):

- the femur fixed (``hip_flexion`` locked at 0) and the ankle free (the rig's AP bushing
  removed): the tibia is held by the knee alone, every knee coordinate free but flexion;
- the passive protocol's muscles (``knee_tka.PASSIVE_TENSIONS_N``: quadriceps tone 20 N
  per cable segment, hamstrings unloaded), and no ankle load (with the femur fixed, the
  passive protocol's vertical 30 N would pull along the tibia's AP axis as it flexes);
- a load ``drawer`` on the tibia at its Grood-Suntay origin, along the tibia's AP axis
  (body frame, anterior positive).

At each of the source's flexion angles the drawer force is ramped by
:data:`DRAWER_STEPS_N` each way from the neutral pose, a failed step halved down to
:data:`MIN_STEP_N`; the largest force reached each way is kept with its AP displacement.
Rules (session 14): laxity = ``ap_mm`` at +200 N minus at -200 N (the Grood-Suntay AP
translation of the tibia), held to a factor :data:`LAXITY_FACTOR` of Markolf's (the CSV's
stated tolerance, fixed before any run) with the Table 1 verdict words. Where a direction
stops short of 200 N the range between the forces reached is a lower bound of the laxity
(the displacement grows with the force), so it ``differs`` when that bound already
exceeds the tolerance's upper end, and is ``not computed`` otherwise: this rule was added
after a first exploratory run of the balanced knee (no comparison made) had shown ramps
stopping short of 200 N, and before the comparison was computed.
"""

from __future__ import annotations

from importlib import resources
from typing import Any

import numpy as np
import pandas as pd

from ligsim._errors import ConvergenceError
from ligsim.model.model import Model
from ligsim.studies.knee_tka_compare import verdict_ratio

__all__ = ["compare_markolf", "drawer_laxity", "drawer_rig", "markolf_laxity"]

#: Markolf 1984's drawer force (N), each way.
DRAWER_FORCE_N = 200.0
#: Forces (N) solved in turn each way, each from the last one's pose.
DRAWER_STEPS_N = (10.0, 25.0, 50.0, 100.0, 150.0, 200.0)
#: The smallest force step (N) a failed step is halved to before the ramp stops.
MIN_STEP_N = 1.0
#: The neutral pose's flexion grid step from full extension (deg).
FLEXION_STEP_DEG = 10.0
#: Tolerance on the laxity: within this factor of the source's (the CSV's stated rule), as
#: Table 1's "same kind and size"; "matches" within TABLE1_MATCH of it (Table 1's rule).
LAXITY_FACTOR = 2.0
TABLE1_MATCH = 0.25
#: The drawer rig's loads besides the drawer (N): no ankle load.
DRAWER_LOADS = {"ankle_load": 0.0}


def markolf_laxity() -> pd.DataFrame:
    """Markolf et al. 1984's native-knee AP laxity (mm) per flexion angle (deg)."""
    path = resources.files("ligsim.studies") / "data" / "markolf1984_ap_laxity.csv"
    with resources.as_file(path) as p:
        return pd.read_csv(p, comment="#")


def drawer_rig(model: Model) -> Model:
    """``model`` (a bundled knee-tka variant) rebuilt as the drawer rig (module docstring)."""
    doc = model.spec.model_dump(mode="python")
    hip = doc["joints"]["hip"]["coordinates"]["hip_flexion"]
    hip.update(mode="locked", value=0.0)
    doc.pop("bushings", None)
    doc["measures"].pop("ankle_ap", None)
    doc["loads"]["drawer"] = {"kind": "force", "body": "tibia", "direction": [1.0, 0.0, 0.0],
                              "point": [0.0, 0.0, 0.0], "frame": "body", "value": 0.0}
    return Model.from_spec(doc, source=f"{model.source} (drawer rig)", meshes=model.meshes)


def _ramp(solve, x: np.ndarray, targets) -> list:
    """Ramp the drawer force through ``targets`` (N) from the unknowns ``x`` (one frame).

    ``solve(force, x)`` returns the frame's :class:`~ligsim.studies.knee_tka.Squat` or
    raises ConvergenceError; a failed step is halved until it is shorter than
    :data:`MIN_STEP_N`, where the ramp stops. Returns ``(force, squat)`` of every force
    reached, in order.
    """
    reached, todo, out = 0.0, list(targets), []
    while todo:
        try:
            r = solve(todo[0], x)
        except ConvergenceError:
            half = 0.5 * (todo[0] - reached)
            if abs(half) < MIN_STEP_N:
                break
            todo.insert(0, reached + half)
            continue
        reached, x = todo.pop(0), _solution(r)[:1]
        out.append((reached, r))
    return out


def _end(ramp: list, neutral, i: int) -> tuple[float, float, float | None]:
    """Force reached (N), AP there (mm) and the post-cam's force there (N; None if none)."""
    from ligsim.studies import knee_tka as K

    if not ramp:
        return 0.0, float(neutral.kinematics()["ap_mm"][i]), None
    force, r = ramp[-1]
    return (force, float(r.kinematics()["ap_mm"][0]),
            float(r.out["contact"][0, K.CONTACTS.index("post_cam")]))


def drawer_laxity(model: Model, variant: str = "") -> pd.DataFrame:
    """The drawer at each of Markolf's flexion angles: one row per angle.

    The neutral pose (no drawer) is solved from full extension over a grid of
    :data:`FLEXION_STEP_DEG` (the squat's continuation), the drawer then ramped from it each
    way at each angle (module docstring). A ramp's frame is solved as many times as the
    grid has frames, so that every solve runs the neutral grid's compiled program.
    Columns ``variant, flexion_deg, ap_neutral_mm``, per direction ``anterior_N,
    anterior_mm, anterior_post_cam_N`` and the same for ``posterior`` (the largest force
    reached, signed, the AP translation and the post-cam's contact force there),
    ``laxity_mm`` (anterior minus posterior AP, NaN unless both reach
    :data:`DRAWER_FORCE_N`) and ``bound_mm`` (the same between the forces reached).

    Raises
    ------
    ConvergenceError
        When the neutral pose does not converge.
    """
    from ligsim.studies import knee_tka as K

    rig = drawer_rig(model)
    run: dict[str, Any] = {"loads": DRAWER_LOADS, "variant": variant,
                           "hand": K.PASSIVE_TENSIONS_N,
                           "globalization": K.PASSIVE_GLOBALIZATION}
    angles = markolf_laxity().flexion_deg.to_numpy(float)
    grid = np.arange(0.0, angles.max() + 0.5 * FLEXION_STEP_DEG, FLEXION_STEP_DEG)
    neutral = K.squat(rig, grid, **run)
    rows = []
    for angle in angles:
        i = int(np.argmin(np.abs(grid - angle)))
        frames = np.full(grid.size, grid[i])

        def solve(force, x, frames=frames):
            return K.squat(rig.with_values({"loads.drawer.value": force}), frames,
                           x0=np.repeat(x, frames.size, axis=0), **run)

        (front_n, front_mm, front_cam), (back_n, back_mm, back_cam) = [
            _end(_ramp(solve, _solution(neutral)[i:i + 1], [sign * f for f in DRAWER_STEPS_N]),
                 neutral, i) for sign in (1.0, -1.0)]
        both = front_n == DRAWER_FORCE_N and back_n == -DRAWER_FORCE_N
        rows.append({"variant": variant, "flexion_deg": float(grid[i]),
                     "ap_neutral_mm": float(neutral.kinematics()["ap_mm"][i]),
                     "anterior_N": front_n, "anterior_mm": front_mm,
                     "anterior_post_cam_N": front_cam,
                     "posterior_N": back_n, "posterior_mm": back_mm,
                     "posterior_post_cam_N": back_cam,
                     "laxity_mm": front_mm - back_mm if both else float("nan"),
                     "bound_mm": front_mm - back_mm})
    return pd.DataFrame(rows)


def _solution(r) -> np.ndarray:
    """The unknowns of a solved squat (:func:`ligsim.studies.knee_tka._solution`)."""
    from ligsim.studies import knee_tka as K

    return K._solution(r)


def _verdict(laxity: float, bound: float, source: float) -> str:
    """The module's rule: Table 1's words on a computed laxity, else on its lower bound."""
    if np.isfinite(laxity):
        return verdict_ratio(laxity, source, TABLE1_MATCH)
    return "differs (lower bound)" if bound > LAXITY_FACTOR * source else "not computed"


def compare_markolf(drawer: pd.DataFrame) -> pd.DataFrame:
    """The drawer laxities beside Markolf 1984's, with a computed verdict per angle."""
    src = markolf_laxity().set_index("flexion_deg")
    out = drawer.copy()
    out["markolf_mm"] = [float(src.laxity.loc[f]) for f in out.flexion_deg]
    out["ratio"] = out.laxity_mm / out.markolf_mm
    out["bound_ratio"] = out.bound_mm / out.markolf_mm
    out["verdict"] = [_verdict(r.laxity_mm, r.bound_mm, r.markolf_mm)
                      for r in out.itertuples()]
    return out
