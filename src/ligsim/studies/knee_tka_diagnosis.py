"""Why the knee-TKA collaterals do (or do not) respond to their stiffness (seed 001, issue 14).

From one solved squat (:class:`ligsim.studies.knee_tka.Squat`), per frame:

* each collateral's strain, tension, taut/slack state and the change of its strain for a
  +10 % stiffness change (from the implicit derivatives of the squat, no extra solve);
* who carries and who resists the varus-valgus and internal-external moments: the
  generalized force ``Q_j`` of the tibiofemoral contacts, the post-cam, the collaterals and
  the other elements on ``knee_valgus`` / ``knee_external`` (N*m), and the diagonal tangent
  stiffness ``-dQ_j/dq_j`` (N*m/rad) each group adds.

A ligament whose line of action is resisted by a far stiffer contact behaves as a length
constraint: its strain is set by the implant's geometry, and a stiffness change changes its
tension, not its strain (``d eps = -0.1 F / ((k/L0 + K_joint) L0)`` for a +10 % change).
"""

from __future__ import annotations

from functools import partial

import jax
import jax.numpy as jnp
import numpy as np
import pandas as pd

from ligsim.contact.compile import _pair_terms
from ligsim.model.forces import element_forces
from ligsim.model.kinematics import (
    body_poses,
    element_lengths,
    measures,
    moment_arms,
    slack_lengths,
)

__all__ = [
    "diagnose",
    "implied_strain_change",
    "largest_changes",
    "moment_shares",
    "strain_response",
    "strain_vs_stiffness",
    "tf_clip_document",
]

#: Groups of the moment balance: contact pairs by name, elements by name.
GROUPS = {"tf_contact": ("tf_medial", "tf_lateral"), "post_cam": ("post_cam",),
          "MCL": ("MCL_anterior", "MCL_posterior"), "LCL": ("LCL",),
          "patellar_ligament": ("PL_medial", "PL_central", "PL_lateral"),
          "hamstrings": ("hamstring_medial", "hamstring_lateral")}
DOFS = {"VV": "knee_valgus", "IE": "knee_external"}
#: The bundled knees' gate blend width (mm).
GATE_BLEND_MM = 1.0
#: Width (mm of overlap) of the smooth maximum over a cap condyle's two arcs, fixed in
#: session 14 before any knee ran with it, by the rule that the smoothing changes no
#: contact force by more than 1 % at the passive knee's light overlaps (about 0.08 mm):
#: at most w/6 of extra overlap, a force error tau (w/6)/delta <= 1 % for w <= 0.002 mm.
CAP_BLEND_MM = 0.002


def largest_changes(a: pd.DataFrame, b: pd.DataFrame, keys: list[str]) -> dict:
    """Per Grood-Suntay kinematic, the largest ``|b - a|`` over the rows both tables hold.

    ``a`` and ``b`` are squat or passive tables (:func:`ligsim.studies.knee_tka.squat_table`)
    matched on ``keys``; each value is ``(change rounded to 1e-4, *the row's keys)``.
    """
    from ligsim.studies.knee_tka import KINEMATICS

    both = a.merge(b, on=keys, suffixes=("_a", "_b"))
    out = {}
    for col in KINEMATICS:
        d = (both[f"{col}_b"] - both[f"{col}_a"]).abs()
        out[col] = (round(float(d.max()), 4), *both.loc[d.idxmax(), keys].tolist())
    return out


def tf_clip_document(variant: str, clip: str) -> dict:
    """The bundled ``variant``'s document with its tibiofemoral condyle clips as ``clip``.

    ``gate`` (the bundled knees) weights each J-curve arc by its clip with a 1 mm blend,
    whose energy folds in the congruent dish (session 13); ``cap`` makes the two arcs one
    solid, with a smooth maximum of ``CAP_BLEND_MM`` (session 14). For diagnosis: build it
    with :meth:`ligsim.Model.from_spec`; the file is not changed.
    """
    from ligsim.studies.knee_tka import load_variant

    doc = load_variant(variant).spec.model_dump(mode="python")
    for side in GROUPS["tf_contact"]:
        surface = doc["contacts"][side]["surface_a"]
        surface.pop("blend", None)
        surface.pop("clip", None)
        surface.update({"clip": "cap", "blend": CAP_BLEND_MM} if clip == "cap"
                       else {"blend": GATE_BLEND_MM})
    return doc


def strain_response(result, ligaments=("MCL", "LCL")) -> pd.DataFrame:
    """Per frame and collateral: strain, tension, taut flag and d(strain) for k +10 %.

    ``d_strain_10pct`` is ``0.1 k * d(mean bundle strain)/dk`` (absolute strain) from the
    squat's implicit derivatives.
    """
    from ligsim.studies.knee_tka import LIGAMENTS, ligament_stiffness

    s, model = result.model.structure, result.model
    names = [p.name for p in result.params]
    rows = []
    for lig in ligaments:
        idx = [s.element_names.index(b) for b in LIGAMENTS[lig]]
        col = names.index(f"k_{lig}")
        k = ligament_stiffness(model, lig)
        d = (result.jac["length"][:, idx, col] / result.out["slack_length"][idx]).mean(axis=1)
        strain, force = result.ligament_strain(lig), result.ligament_force(lig)
        for i, flex in enumerate(np.degrees(result.flexion)):
            rows.append({"variant": result.variant, "ligament": lig, "flexion_deg": flex,
                         "strain": strain[i], "force_N": force[i], "taut": bool(force[i] > 0),
                         "k_N": k, "d_strain_10pct": 0.1 * k * d[i]})
    return pd.DataFrame(rows)


def _group_q(structure, params, slack):
    """Function q -> generalized forces (n_groups, n_coords) of each group in GROUPS."""
    pairs = [entry[0] for entry in structure.contacts]
    elements = structure.element_names

    def group_forces(q):
        arms = moment_arms(structure, params, q)
        tension = element_forces(structure, params, element_lengths(structure, params, q),
                                 slack)
        out = []
        for members in GROUPS.values():
            total = jnp.zeros_like(q)
            for name in members:
                if name in pairs:
                    i = pairs.index(name)

                    def energy(x, i=i):
                        r, o = body_poses(structure, params, x)
                        e, _, a, kw = _pair_terms(structure.contacts[i], i, params, r, o)
                        return e(*a, **kw)

                    total = total - jax.grad(energy)(q)
                else:
                    e = elements.index(name)
                    total = total + tension[e] * arms[e]
            out.append(total)
        return jnp.stack(out)

    return group_forces


@partial(jax.jit, static_argnums=0)
def _group_forces_and_stiffness(structure, params, slack, q):
    """Each group's generalized forces (n, n_groups, n_coords) and their q-derivatives.

    Params are arguments, not constants of the program, so variants of one structure share
    one compile.
    """

    def both(x):
        fun = _group_q(structure, params, slack)
        return fun(x), jax.jacfwd(fun)(x)

    return jax.vmap(both)(q)


def moment_shares(result) -> pd.DataFrame:
    """Per frame, group and DOF (VV, IE): generalized force (N*m) and stiffness (N*m/rad)."""
    model = result.model
    s = model.structure
    params = {k: jnp.asarray(v) for k, v in model.params.items()}
    slack = slack_lengths(s, params)
    forces, stiffness = (np.asarray(a) for a in _group_forces_and_stiffness(
        s, params, slack, jnp.asarray(result.out["q"])))
    cols = {d: s.coordinate_names.index(c) for d, c in DOFS.items()}
    rows = []
    for i in range(len(result.flexion)):
        qg, kg = forces[i], stiffness[i]
        for g, name in enumerate(GROUPS):
            for dof, c in cols.items():
                rows.append({"variant": result.variant,
                             "flexion_deg": float(np.degrees(result.flexion[i])),
                             "group": name, "dof": dof, "moment_Nm": qg[g, c],
                             "stiffness_Nm_per_rad": -kg[g, c, c]})
    return pd.DataFrame(rows)


def diagnose(result) -> dict[str, pd.DataFrame]:
    """Both diagnostics of one squat, and the squat-mean summary per DOF."""
    shares = moment_shares(result)
    summary = (shares.assign(abs_moment=shares.moment_Nm.abs())
               .groupby(["variant", "dof", "group"], sort=False)[["abs_moment",
                                                                  "stiffness_Nm_per_rad"]]
               .mean().reset_index())
    for dof in DOFS:
        m = summary.dof == dof
        summary.loc[m, "stiffness_share"] = (summary.loc[m, "stiffness_Nm_per_rad"]
                                             / summary.loc[m, "stiffness_Nm_per_rad"].abs().sum())
    return {"strain_response": strain_response(result), "moment_shares": shares,
            "summary": summary}


def strain_vs_stiffness(model, nominal, factors=(0.5, 0.9, 1.1, 2.0, 10.0),
                        ligaments=("MCL", "LCL")) -> pd.DataFrame:
    """Squat-mean strain of each collateral with its k scaled by ``factors`` (warm solves).

    The slope of this curve is what seed 001's Table 5 inverts; ``d_strain`` is the change
    from the nominal squat's mean strain (absolute strain).
    """
    from ligsim.studies.knee_tka import _k_theta, _solution, ligament_stiffness, squat

    x0, flex = _solution(nominal), np.degrees(nominal.flexion)
    rows = []
    for lig in ligaments:
        k0, base = ligament_stiffness(model, lig), nominal.ligament_strain(lig).mean()
        for f in (1.0, *factors):
            r = nominal if f == 1.0 else squat(model, flex, theta=_k_theta(
                nominal.params, lig, f * k0, model), x0=x0, variant=nominal.variant)
            rows.append({"variant": nominal.variant, "ligament": lig, "k_factor": f,
                         "k_N": f * k0, "mean_strain": r.ligament_strain(lig).mean(),
                         "d_strain": r.ligament_strain(lig).mean() - base,
                         "max_force_N": r.ligament_force(lig).max()})
    return pd.DataFrame(rows).sort_values(["ligament", "k_factor"], ignore_index=True)


#: Grood-Suntay channels of a Table 6 row, in its order, and the table unit -> SI factor.
_CHANNELS = (("knee.valgus", np.pi / 180), ("knee.external", np.pi / 180),
             ("knee.anterior", 1e-3), ("knee.medial", 1e-3), ("knee.superior", 1e-3))
_KNEE = ("knee_ap", "knee_si", "knee_ml", "knee_flexion", "knee_valgus", "knee_external")


def implied_strain_change(nominal, ligament: str, delta: tuple[float, ...]) -> float:
    """Squat-mean collateral strain change that Table 6 kinematic changes imply.

    ``delta``: the paper's (nominal - perturbed) means of VV, IE (deg), AP, ML, IS (mm).
    At every frame of ``nominal`` the six knee coordinates' change is the one that gives
    the perturbed minus nominal Grood-Suntay channels ``-delta`` at unchanged flexion
    (the measure Jacobian inverted), and the strain change is ``(dL/dq) dq / L0``,
    averaged over the bundles and frames. A check of consistency between a Table 5 strain
    change and the Table 6 kinematics it is said to cause, through ligsim's geometry.
    """
    from ligsim.studies.knee_tka import LIGAMENTS

    model = nominal.model
    s = model.structure
    params = {k: jnp.asarray(v) for k, v in model.params.items()}
    knee = [s.coordinate_names.index(c) for c in _KNEE]
    rows = [s.measure_channels.index(c) for c, _ in _CHANNELS]
    flex_row = s.measure_channels.index("knee.flexion")
    idx = [s.element_names.index(b) for b in LIGAMENTS[ligament]]
    jm = jax.jit(jax.jacfwd(lambda q: measures(s, params, q)))
    jl = jax.jit(jax.jacfwd(lambda q: element_lengths(s, params, q)))
    target = np.array([-d * f for d, (_, f) in zip(delta, _CHANNELS, strict=True)] + [0.0])
    slack = nominal.out["slack_length"][idx]
    out = []
    for q in nominal.out["q"]:
        a = np.asarray(jm(jnp.asarray(q)))[[*rows, flex_row]][:, knee]
        dq = np.linalg.solve(a, target)
        dl = np.asarray(jl(jnp.asarray(q)))[idx][:, knee] @ dq
        out.append(np.mean(dl / slack))
    return float(np.mean(out))
