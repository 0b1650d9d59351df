"""Seed 001: post-TKA knee in a virtual knee simulator; squat, sensitivity and fitting.

The bundled models ``knee-tka-balanced`` and ``knee-tka-lax`` (built by
``scripts/build_knee_tka_model.py``) are a *generic* knee (lenhart2015 attachments, an
assumed posterior-stabilised implant), not the paper's two specimens. The squat is a
quasi-static sweep of the prescribed knee flexion from 35 deg at a constant 90 N vertical
ankle load, the quadriceps tension solved as the actuator that holds each flexion (the
rig's PID at equilibrium), the hamstrings constant 50 N each.

Every solve of a squat — nominal, perturbed, fitted — runs through one compiled function
(:func:`_core`) that returns the equilibria of all frames *and* their implicit derivatives
with respect to a fixed set of parameters (:func:`parameter_set`): perturbations are
parameter offsets ``theta``, never new geometry, so nothing recompiles.

References
----------
.. [S1] Seed 001: "Sensitivity of Model-Based Predictions of Post-TKA Kinematic Behavior to
   Residual Errors in Ultrasound-Based Knee Collateral Ligament Strain Assessment".
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq, least_squares, root_scalar

from ligsim._errors import ConvergenceError, LigError
from ligsim.contact import contact_forces
from ligsim.io.yaml_model import load_model
from ligsim.model.kinematics import body_poses
from ligsim.model.model import Model
from ligsim.solvers.equilibrium import SolverOptions, solve_batch
from ligsim.solvers.newton import NewtonOptions, Status

__all__ = [
    "KINEMATICS",
    "LIGAMENTS",
    "VARIANTS",
    "Squat",
    "fit_stiffness",
    "load_variant",
    "parameter_set",
    "read_kinematics_csv",
    "squat",
    "squat_table",
    "stiffness_for_strain_change",
    "validation_table",
]

VARIANTS = {"balanced": "knee-tka-balanced", "lax": "knee-tka-lax"}
#: Ligament -> its bundles in the model.
LIGAMENTS = {"MCL": ("MCL_anterior", "MCL_posterior"), "LCL": ("LCL",), "MPFL": ("MPFL",),
             "LPFL": ("LPFL",), "PL": ("PL_medial", "PL_central", "PL_lateral")}
#: Table column -> (measure channel, SI -> table unit factor).
KINEMATICS = {"vv_deg": ("knee.valgus", 180 / np.pi), "ie_deg": ("knee.external", 180 / np.pi),
              "ap_mm": ("knee.anterior", 1e3), "ml_mm": ("knee.medial", 1e3),
              "is_mm": ("knee.superior", 1e3)}
CONTACTS = ("tf_medial", "tf_lateral", "post_cam", "patellofemoral")
#: US strain errors of seed 001 [S1] 2.3 (absolute strain) and the implant malrotation.
US_STRAIN_ERROR = {"MCL": 0.0027, "LCL": 0.0057}
IMPLANT_IE_DEG = 3.2
START_DEG = 35.0
QUAD_BUNDLES = 4.0   # the cable over the clamp: T + 2T + T
ANKLE_AP_STIFFNESS = 1.0e7   # N/m, bushings.ankle_ap (1e4 N/mm)
_OPTIONS_NEWTON = NewtonOptions(max_iter=100)


@dataclass(frozen=True)
class Param:
    """A scalar offset ``theta`` added to model parameters (SI).

    ``targets``: ``(params key, index, weight)``; key ``"q"`` offsets a locked coordinate's
    column of every frame. ``step``: the change used to scale the heat map.
    """

    name: str
    unit: str
    targets: tuple
    step: float
    label: str


def load_variant(variant: str) -> Model:
    """The bundled model of ``variant`` ('balanced' or 'lax')."""
    if variant not in VARIANTS:
        raise LigError(f"knee-tka: variant: must be one of {', '.join(VARIANTS)}; got {variant!r}")
    return load_model(VARIANTS[variant])


def parameter_set(model: Model) -> tuple[Param, ...]:
    """Ligament and implant parameters whose derivatives every squat solve carries."""
    s = model.structure
    ei = {n: i for i, n in enumerate(s.element_names)}
    out = []
    for lig, bundles in LIGAMENTS.items():
        k0 = sum(float(model.params["law_stiffness"][ei[b]]) for b in bundles)
        out.append(Param(f"k_{lig}", "N", tuple(("law_stiffness", (ei[b],), 1 / len(bundles))
                                                for b in bundles), 0.1 * k0,
                         f"{lig} k (+10 %)"))
    for lig, bundles in LIGAMENTS.items():
        out.append(Param(f"eps_r_{lig}", "1", tuple(("element_reference_strain", (ei[b],), 1.0)
                                                    for b in bundles), 0.01,
                         f"{lig} eps_r (+0.01)"))
    rot = s.coordinate_names.index("implant_rotation")
    out.append(Param("implant_rotation", "rad", (("q", (rot,), 1.0),), np.radians(1.0),
                     "implant IE (+1 deg)"))
    thick = [(f"contact.tf_{side}.b.{part}", (1,), 1.0) for side in ("medial", "lateral")
             for part in ("0.point", "1.center")]
    thick += [("contact.post_cam.a.centers", (i, 1), 1.0) for i in range(2)]
    out.append(Param("insert_thickness", "m", tuple(thick), 1e-3, "insert thickness (+1 mm)"))
    dish = [(f"contact.tf_{side}.b.1.{f}", idx, 1.0) for side in ("medial", "lateral")
            for f, idx in (("radius", ()), ("center", (1,)))]
    out.append(Param("dish_radius", "m", tuple(dish), 1e-3, "dish radius (+1 mm)"))
    out.append(Param("post_ap", "m", tuple(("contact.post_cam.a.centers", (i, 0), 1.0)
                                           for i in range(2)), 1e-3, "post AP (+1 mm)"))
    k_c = np.asarray(model.params["contact_stiffness"])
    out.append(Param("contact_stiffness", "1", tuple(("contact_stiffness", (i,), float(k_c[i]))
                                                    for i in range(k_c.size)), 0.1,
                     "contact k (+10 %)"))
    return tuple(out)


def _apply(params: dict, q_base: Any, theta: Any, targets: tuple) -> tuple[dict, Any]:
    p = dict(params)
    for i, tgt in enumerate(targets):
        for key, idx, w in tgt:
            if key == "q":
                q_base = q_base.at[:, idx[0]].add(w * theta[i])
            else:
                p[key] = p[key].at[idx].add(w * theta[i])
    return p, q_base


@partial(jax.jit, static_argnums=(0, 1, 2))
def _core(structure, options, targets, params, q_base, loads, x0, theta):
    """Equilibria of all frames and their derivatives in ``theta`` (implicit, forward mode)."""

    def outputs(th):
        p, qb = _apply(params, q_base, th, targets)
        out = solve_batch(structure, options, p, qb, loads, x0)
        keys = ("q", "lengths", "forces", "actuator_forces", "measures")
        poses = jax.vmap(lambda q: body_poses(structure, p, q))(out["q"])
        _, normal = jax.vmap(lambda r, o: contact_forces(structure.contacts, p, r, o))(*poses)
        return {k: out[k] for k in keys}, {**out, "contact": normal}

    return jax.jacfwd(outputs, has_aux=True)(theta)


@dataclass
class Squat:
    """One squat: per frame (n) outputs in SI, and their derivatives in ``theta``.

    ``jac[key]`` has shape ``output.shape + (n_theta,)``; ``params`` names the columns.
    """

    variant: str
    flexion: NDArray[np.float64]
    theta: NDArray[np.float64]
    params: tuple[Param, ...]
    out: dict[str, NDArray[np.float64]]
    jac: dict[str, NDArray[np.float64]]
    model: Model = field(repr=False)

    @property
    def strains(self) -> NDArray[np.float64]:
        """Element strains ``L/L0 - 1`` (n, n_elements); 0 for slack-free elements."""
        slack = self.out["slack"]
        return np.where(slack > 0, self.out["lengths"] / np.where(slack > 0, slack, 1) - 1, 0)

    def channel(self, name: str) -> NDArray[np.float64]:
        """A measure channel over the frames (SI)."""
        return self.out["measures"][:, self.model.structure.measure_channels.index(name)]

    def kinematics(self) -> dict[str, NDArray[np.float64]]:
        """Grood-Suntay VV, IE (deg), AP, ML, IS (mm) by table column."""
        return {c: self.channel(ch) * f for c, (ch, f) in KINEMATICS.items()}

    def ligament_strain(self, ligament: str) -> NDArray[np.float64]:
        """Mean strain of a ligament's bundles per frame, (n,)."""
        idx = [self.model.structure.element_names.index(b) for b in LIGAMENTS[ligament]]
        return self.strains[:, idx].mean(axis=1)

    def ligament_force(self, ligament: str) -> NDArray[np.float64]:
        """Total tension of a ligament's bundles per frame (N)."""
        idx = [self.model.structure.element_names.index(b) for b in LIGAMENTS[ligament]]
        return self.out["forces"][:, idx].sum(axis=1)

    def quadriceps(self) -> NDArray[np.float64]:
        """Quadriceps load (N): the sum of the three bundles' tensions (T + 2T + T)."""
        return QUAD_BUNDLES * self.out["actuator_forces"][:, 0]


def _initial_guess(model: Model, flexion: NDArray[np.float64]) -> NDArray[np.float64]:
    """Crude unknowns per frame: hip angle from the rig geometry, patella at 0.6 x flexion."""
    s = model.structure
    marks = dict(zip(s.landmark_names, model.params["landmark_position"], strict=True))
    thigh, shank = -marks["hip_centre"][1], marks["ankle_centre"][1]
    thigh, shank = abs(thigh), abs(shank)
    q = np.tile(model.params["coordinate_value"], (flexion.size, 1))
    names = s.coordinate_names
    for i, phi in enumerate(flexion):
        q[i, names.index("hip_flexion")] = brentq(
            lambda psi, phi=phi: thigh * np.sin(psi) - shank * np.sin(phi - psi), -1.0, 2.5)
    q[:, names.index("knee_flexion")] = flexion
    q[:, names.index("pf_flexion")] = 0.6 * flexion
    x = q[:, list(s.free)]
    return np.hstack([x, np.full((flexion.size, 1), 100.0)])


def squat(
    model: Model,
    flexion_deg: ArrayLike,
    *,
    theta: ArrayLike | None = None,
    x0: NDArray[np.float64] | None = None,
    variant: str = "",
    passes: int = 4,
) -> Squat:
    """Solve the squat at every flexion (deg), with parameter offsets ``theta`` (SI).

    Frames are solved as one batch; frames that do not converge restart from the nearest
    converged frame's solution (continuation), until all converge.

    Raises
    ------
    ConvergenceError
        When some frame still fails after ``passes`` restarts.
    """
    s = model.structure
    flexion = np.radians(np.asarray(flexion_deg, float))
    plist = parameter_set(model)
    theta = np.zeros(len(plist)) if theta is None else np.asarray(theta, float)
    options = SolverOptions(1e-6, 1e-6, _OPTIONS_NEWTON,
                            ((s.element_names.index("quadriceps"),
                              s.coordinate_names.index("knee_flexion")),))
    targets = tuple(p.targets for p in plist)
    params = {k: jnp.asarray(v) for k, v in model.params.items()}
    q_base = np.tile(model.params["coordinate_value"], (flexion.size, 1))
    q_base[:, s.coordinate_names.index("knee_flexion")] = flexion
    loads = np.tile(model.params["load_value"], (flexion.size, 1))
    warm = x0 is not None
    x = np.array(x0, float) if warm else _initial_guess(model, flexion)
    accepted = np.zeros(flexion.size, bool)
    for _ in range(passes if warm else flexion.size + passes):
        jac, out = _core(s, options, targets, params, q_base, loads, x, jnp.asarray(theta))
        out = {k: np.asarray(v) for k, v in out.items()}
        solution = np.hstack([out["q"][:, list(s.free)], out["actuator_forces"]])
        ok = out["status"] == int(Status.CONVERGED)
        accepted = ok if warm else _march(accepted, ok, solution, s)
        if accepted.all():
            return Squat(variant, flexion, theta, plist, out,
                         {k: np.asarray(v) for k, v in jac.items()}, model)
        if not accepted.any():
            raise ConvergenceError(f"knee-tka squat: the first frame did not converge "
                                   f"(variant {variant!r})")
        # Continuation: every open frame restarts from the nearest accepted frame below it
        # (or, warm, from the nearest converged one).
        good = np.flatnonzero(accepted)
        nearest = good[np.argmin(np.abs(flexion[:, None] - flexion[good][None, :]), axis=1)]
        x = np.where(accepted[:, None], solution, solution[nearest])
    raise ConvergenceError(f"knee-tka squat: {int((~accepted).sum())} frame(s) failed to "
                           f"converge by continuation (variant {variant!r})")


#: Largest change between neighbouring frames accepted as one continuous branch.
_JUMP = {"rotation": np.radians(8.0), "translation": 4e-3}


def _march(accepted, ok, solution, s) -> np.ndarray:
    """Accept converged frames in flexion order while each stays near the one before."""
    out = accepted.copy()
    kinds = [s.coordinate_types[i] for i in s.free]
    limit = np.array([_JUMP[k] for k in kinds] + [np.inf])
    for k in range(out.size):
        if out[k]:
            continue
        if not ok[k]:
            break
        if k > 0 and np.any(np.abs(solution[k] - solution[k - 1]) > limit):
            break
        out[k] = True
    return out


def squat_table(result: Squat) -> pd.DataFrame:
    """The per-frame table: variant, flexion, Grood-Suntay kinematics, loads, ligaments."""
    meta = result.model.spec.metadata
    quad = result.quadriceps()
    start = result.out["lengths"][0, result.model.structure.element_names.index("quadriceps")]
    lq = result.out["lengths"][:, result.model.structure.element_names.index("quadriceps")]
    excursion_mm = (lq - start) / QUAD_BUNDLES * 1e3
    passive = meta["alpha_N"] * np.exp(meta["beta_per_mm"] * excursion_mm)
    preload = quad[0] - passive[0]
    table = {"variant": result.variant, "flexion_deg": np.degrees(result.flexion),
             **result.kinematics(),
             "hip_ankle_mm": result.channel("hip_ankle_height") * 1e3,
             "quad_N": quad, "quad_passive_N": passive, "quad_preload_N": preload,
             "quad_pid_N": quad - passive - preload,
             "ankle_vertical_N": result.model.params["load_value"][0],
             "ankle_ap_N": -ANKLE_AP_STIFFNESS * result.channel("ankle_ap")}
    for i, c in enumerate(CONTACTS):
        table[f"{c}_N"] = result.out["contact"][:, i]
    for lig in LIGAMENTS:
        table[f"{lig}_N"] = result.ligament_force(lig)
    for lig in LIGAMENTS:
        table[f"{lig}_strain"] = result.ligament_strain(lig)
    return pd.DataFrame(table)


# ── inverse problem: stiffness for a given change of mean strain ───────────────


def stiffness_for_strain_change(
    model: Model, nominal: Squat, ligament: str, change: float, *, k_max_factor: float = 20.0,
) -> float | None:
    """Whole-ligament k (N) at which the squat-mean strain differs from nominal by ``change``.

    Newton on ``g(k) = mean strain(k) - mean strain(k0) - change`` with ``g'`` from the
    implicit derivatives of every frame; each evaluation warm-starts from the last
    solution. ``None`` ("/") when the ligament is slack all squat long or no k in
    ``(0, k_max_factor k0]`` reaches the change.
    """
    names = [p.name for p in nominal.params]
    col = names.index(f"k_{ligament}")
    k0 = sum(float(model.params["law_stiffness"][model.structure.element_names.index(b)])
             for b in LIGAMENTS[ligament])
    if np.all(nominal.ligament_force(ligament) <= 0.0):
        return None
    base = nominal.ligament_strain(ligament).mean()
    idx = [model.structure.element_names.index(b) for b in LIGAMENTS[ligament]]
    slack = nominal.out["slack"][idx]
    state = {"x": _solution(nominal)}

    def g_and_dg(k):
        theta = nominal.theta.copy()
        theta[col] = k - k0
        r = squat(model, np.degrees(nominal.flexion), theta=theta, x0=state["x"],
                  variant=nominal.variant)
        state["x"] = _solution(r)
        dstrain = (r.jac["lengths"][:, idx, col] / slack).mean()
        return r.ligament_strain(ligament).mean() - base - change, dstrain

    try:
        sol = root_scalar(lambda k: g_and_dg(k)[0], fprime=lambda k: g_and_dg(k)[1],
                          x0=k0 * (1.0 - np.sign(change) * 0.2), method="newton", xtol=1e-3,
                          maxiter=30)
    except (ConvergenceError, ZeroDivisionError, RuntimeError):
        return None
    if not sol.converged or not 0 < sol.root <= k_max_factor * k0:
        return None
    return float(sol.root)


def _solution(r: Squat) -> NDArray[np.float64]:
    s = r.model.structure
    return np.hstack([r.out["q"][:, list(s.free)], r.out["actuator_forces"]])


def kinematic_differences(nominal: Squat, perturbed: Squat) -> pd.DataFrame:
    """Mean and SD over the squat of (nominal - perturbed), as seed 001 Table 6."""
    a, b = nominal.kinematics(), perturbed.kinematics()
    rows = []
    for col in KINEMATICS:
        d = a[col] - b[col]
        unit = col.rsplit("_", 1)[1]
        rows.append({"dof": col.split("_")[0].upper(), "mean": d.mean(), "sd": d.std(ddof=1),
                     "unit": unit})
    return pd.DataFrame(rows)


def heat_map(result: Squat) -> pd.DataFrame:
    """Local sensitivity: squat-mean d(kinematic)/d(parameter) x the parameter's step.

    Rows: parameters (labels with their step); columns: the five kinematic outputs in deg
    or mm per step. From the implicit derivatives of every frame (autodiff), not FD.
    """
    channels = result.model.structure.measure_channels
    data = {}
    for col, (ch, f) in KINEMATICS.items():
        d = result.jac["measures"][:, channels.index(ch), :] * f   # (n, n_theta)
        data[col] = d.mean(axis=0) * np.asarray([p.step for p in result.params])
    return pd.DataFrame(data, index=[p.label for p in result.params])


# ── fitting ligament stiffnesses to kinematics and loads ───────────────────────

#: Columns of a kinematics CSV (real or synthetic): flexion and Grood-Suntay outputs, with
#: optional loads. Units in the names; a ``synthetic`` column (true/false) is required.
CSV_COLUMNS = ("flexion_deg", "vv_deg", "ie_deg", "ap_mm", "ml_mm", "is_mm")
CSV_OPTIONAL = ("quad_N",)
LOAD_WEIGHT = 0.1   # residual weight of a load in N: 10 N count as 1 deg or 1 mm


def read_kinematics_csv(path: str | Path) -> pd.DataFrame:
    """Read measured squat kinematics.

    Format: one row per frame; columns ``flexion_deg, vv_deg, ie_deg, ap_mm, ml_mm, is_mm``
    (Grood-Suntay, seed 001 signs: valgus, external, medial, anterior, proximal positive),
    optional ``quad_N``, and ``synthetic`` (true for generated data). ``#`` lines are
    comments.
    """
    df = pd.read_csv(path, comment="#")
    missing = [c for c in (*CSV_COLUMNS, "synthetic") if c not in df.columns]
    if missing:
        raise LigError(f"{path}: columns: must include {', '.join(CSV_COLUMNS)}, synthetic; "
                       f"missing {missing}")
    return df


def _residuals(result: Squat, data: pd.DataFrame, cols: list[int]) -> tuple:
    kin = result.kinematics()
    channels = result.model.structure.measure_channels
    r, j = [], []
    for col, (ch, f) in KINEMATICS.items():
        r.append(kin[col] - data[col].to_numpy())
        j.append(result.jac["measures"][:, channels.index(ch), :][:, cols] * f)
    if "quad_N" in data:
        r.append(LOAD_WEIGHT * (result.quadriceps() - data["quad_N"].to_numpy()))
        j.append(LOAD_WEIGHT * QUAD_BUNDLES * result.jac["actuator_forces"][:, 0, :][:, cols])
    return np.concatenate(r), np.concatenate(j)


def fit_stiffness(
    model: Model, data: pd.DataFrame, ligaments: tuple[str, ...] = ("MCL", "LCL"),
    *, bounds_factor: tuple[float, float] = (0.2, 5.0), variant: str = "",
) -> dict[str, Any]:
    """Fit whole-ligament stiffnesses (N) to measured kinematics (and quadriceps load).

    Bounded trust-region least squares on the residuals (deg, mm, 0.1 x N) with their exact
    Jacobian from the implicit derivatives of every frame; each evaluation warm-starts from
    the last. Returns the fitted k, the fitted squat and RMSE / Pearson per channel.
    """
    flex = data["flexion_deg"].to_numpy()
    plist = parameter_set(model)
    names = [p.name for p in plist]
    cols = [names.index(f"k_{lig}") for lig in ligaments]
    ei = model.structure.element_names
    k0 = np.array([sum(float(model.params["law_stiffness"][ei.index(b)]) for b in LIGAMENTS[g])
                   for g in ligaments])
    state = {"x": None, "result": None}

    def solve(k):
        theta = np.zeros(len(plist))
        theta[cols] = k - k0
        res = squat(model, flex, theta=theta, x0=state["x"], variant=variant)
        state["x"], state["result"] = _solution(res), res
        return _residuals(res, data, cols)

    cache = {}

    def fun(k):
        cache["rj"] = solve(k)
        return cache["rj"][0]

    sol = least_squares(fun, k0, jac=lambda k: solve(k)[1],
                        bounds=(k0 * bounds_factor[0], k0 * bounds_factor[1]),
                        x_scale=k0, xtol=1e-10, ftol=1e-12, gtol=1e-12)
    fitted = squat(model, flex, theta=_theta(plist, cols, sol.x - k0), x0=state["x"],
                   variant=variant)
    return {"k": dict(zip(ligaments, sol.x, strict=True)), "squat": fitted,
            "validation": validation_table(fitted, data), "result": sol}


def _theta(plist, cols, values):
    theta = np.zeros(len(plist))
    theta[cols] = values
    return theta


def validation_table(result: Squat, data: pd.DataFrame) -> pd.DataFrame:
    """RMSE and Pearson rho of simulated vs measured channels (seed 001 Table 4)."""
    sim = squat_table(result)
    rows = []
    for col in (*KINEMATICS, *[c for c in CSV_OPTIONAL if c in data]):
        a, b = sim[col].to_numpy(), data[col].to_numpy()
        rho = np.corrcoef(a, b)[0, 1] if np.std(a) > 0 and np.std(b) > 0 else np.nan
        rows.append({"quantity": col, "rmse": float(np.sqrt(np.mean((a - b) ** 2))),
                     "rho": float(rho)})
    return pd.DataFrame(rows)
