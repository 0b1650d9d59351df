"""Seed 001: post-TKA knee in a virtual knee simulator; squat, sensitivity and fitting.

The bundled models ``knee-tka-balanced`` and ``knee-tka-lax`` (built by
``scripts/build_knee_tka_model.py``) are a *generic* knee (lenhart2015 attachments, an
assumed posterior-stabilised implant), not the paper's two specimens. The squat is a
quasi-static sweep of the prescribed knee flexion from 35 deg at a constant 90 N vertical
ankle load, the quadriceps tension solved as the actuator that holds each flexion (the
rig's PID at equilibrium), the hamstrings constant 50 N each.

The passive flexion-extension test of seed 001 Table 1 (protocol ``knee-tka-passive``,
0-110 deg, the flexion held by the hand) runs through the same solver
(:func:`passive_flexion`); :func:`collateral_diagnosis` and :func:`comparisons` add the
issue-14 diagnosis and Tables 1, 5, 6 beside the paper's with computed verdicts
(:mod:`ligsim.studies.knee_tka_diagnosis`, :mod:`ligsim.studies.knee_tka_compare`), and
an anterior-posterior drawer on a rig of its own against independent native-knee data
(Markolf et al. 1984; :mod:`ligsim.studies.knee_tka_drawer`).

Every solve of a squat — nominal, perturbed, fitted — runs through one compiled function
(:func:`ligsim.analysis.sensitivity.batch_derivatives`) that returns the equilibria of all
frames *and* their implicit derivatives with respect to a fixed set of
:class:`ligsim.Parameter` offsets (:func:`parameter_set`): perturbations are parameter
values ``theta``, never new geometry, so nothing recompiles.

References
----------
.. [S1] Seed 001: "Sensitivity of Model-Based Predictions of Post-TKA Kinematic Behavior to
   Residual Errors in Ultrasound-Based Knee Collateral Ligament Strain Assessment".
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq, root_scalar

from ligsim._errors import ConvergenceError, LigError
from ligsim.analysis.sensitivity import batch_derivatives, parameter_applier
from ligsim.calibration import FunctionExperiment, covariance
from ligsim.contact import contact_forces
from ligsim.io.tables import read_csv_table
from ligsim.io.yaml_model import load_model
from ligsim.model.kinematics import body_poses, element_strains
from ligsim.model.model import Model
from ligsim.parameters import Parameter
from ligsim.solvers.newton import Status
from ligsim.studies.knee_tka_drawer import compare_markolf, drawer_laxity

__all__ = [
    "KINEMATICS",
    "LIGAMENTS",
    "VARIANTS",
    "Squat",
    "collateral_diagnosis",
    "comparisons",
    "fit_stiffness",
    "laxity_missing",
    "laxity_ranges",
    "load_variant",
    "parameter_set",
    "parameter_steps",
    "passive_flexion",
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
#: Seed 001 Table 5 (shared/data/seed001_parameters.csv rows T5): k (N) at the US error,
#: used for Table 6 where ligsim's generic knee has no such k.
PAPER_US_K = {"balanced": {"MCL": (360.0, 440.0), "LCL": (280.0, 1250.0)},
              "lax": {"MCL": (650.0, 745.0)}}
START_DEG = 35.0   # the squat's range (deg): the simulator's, after seed 001's protocol
FLEXION_END_DEG = 110.0
QUAD_BUNDLES = 4.0   # the cable over the clamp: T + 2T + T
ANKLE_AP_STIFFNESS = 1.0e7   # N/m, bushings.ankle_ap (1e4 N/mm)
#: Near-singular frames (slack LCL, patellar spin) converge slowly once damping grows:
#: Newton iterations per solve.
_MAX_ITER = 200
#: Newton iterations of a continuation step's trial solves: ligsim's default limit
#: (:class:`ligsim.solvers.newton.NewtonOptions`). A step that needs more is treated as too
#: long, and a shorter one is taken; the frames' own solves keep :data:`_MAX_ITER`. A
#: trial batch runs until its slowest lane is done, so with 200 one failing step length
#: made nearly every trial cost 200 iterations. The limit is traced: no second program.
_STEP_ITER = 60


def load_variant(variant: str) -> Model:
    """The bundled model of ``variant`` ('balanced' or 'lax')."""
    if variant not in VARIANTS:
        raise LigError(f"knee-tka: variant: must be one of {', '.join(VARIANTS)}; got {variant!r}")
    return load_model(VARIANTS[variant])


def ligament_stiffness(model: Model, ligament: str) -> float:
    """Whole-ligament stiffness (N per unit strain): the sum over its bundles."""
    ei = model.structure.element_names
    return float(sum(float(model.params["law_stiffness"][ei.index(b)])
                     for b in LIGAMENTS[ligament]))


#: Parameter name -> (heat-map step in SI, label); ``k_`` steps are 10 % of the model's k.
_STEPS = {"eps_r": (0.01, "{lig} eps_r (+0.01)"),
          "implant_rotation": (np.radians(1.0), "implant IE (+1 deg)"),
          "insert_thickness": (1e-3, "insert thickness (+1 mm)"),
          "dish_radius": (1e-3, "dish sagittal radius (+1 mm)"),
          "post_ap": (1e-3, "post AP (+1 mm)"),
          "contact_stiffness": (0.1, "contact k (+10 %)")}
#: Bounds of the offsets (SI; stated ranges, not used by the squat): eps_r, implant
#: rotation (rad), geometry (m), contact stiffness factor - 1; a k offset lies in
#: (-k0, 20 k0].
_OFFSET_BOUNDS = {"eps_r": (-0.5, 0.5), "implant_rotation": (-np.radians(30), np.radians(30)),
                  "geometry": (-0.01, 0.01), "contact_stiffness": (-0.99, 10.0)}


def _offset(paths: tuple[str, ...], name: str, bounds: tuple[float, float],
            weights: tuple[float, ...] | None = None) -> Parameter:
    return Parameter(paths, *bounds, name=name, reference=0.0, combine="offset",
                     weights=weights or (1.0,) * len(paths))


def parameter_set(model: Model) -> tuple[Parameter, ...]:
    """Ligament and implant parameters whose derivatives every squat solve carries.

    Each is an offset group (:class:`ligsim.Parameter`, ``combine="offset"``,
    ``reference=0``): its value ``theta`` is added to the model's values of its paths
    (times the path's weight), so ``theta = 0`` is the model as loaded. ``k_<lig>`` shares
    a whole-ligament change equally among the bundles; ``implant_rotation`` offsets the
    locked coordinate's value; the insert thickness, dish radius and post AP offset the
    compiled contact geometry's components (``params:`` paths); ``contact_stiffness`` is a
    relative change of every pair's stiffness. Heat-map steps: :func:`parameter_steps`.
    """
    out = []
    for lig, bundles in LIGAMENTS.items():
        k0 = ligament_stiffness(model, lig)
        out.append(_offset(tuple(f"elements.{b}.law.stiffness" for b in bundles), f"k_{lig}",
                           (-k0, 20.0 * k0), (1 / len(bundles),) * len(bundles)))
    for lig, bundles in LIGAMENTS.items():
        out.append(_offset(tuple(f"elements.{b}.reference_strain" for b in bundles),
                           f"eps_r_{lig}", _OFFSET_BOUNDS["eps_r"]))
    out.append(_offset(("joints.insert_fixation.coordinates.implant_rotation.value",),
                       "implant_rotation", _OFFSET_BOUNDS["implant_rotation"]))
    thick = [f"params:contact.tf_{side}.b.{part}[1]" for side in ("medial", "lateral")
             for part in ("0.point", "1.center")]
    thick += [f"params:contact.post_cam.a.centers[{i}, 1]" for i in range(2)]
    out.append(_offset(tuple(thick), "insert_thickness", _OFFSET_BOUNDS["geometry"]))
    # The dish's sagittal radius: a sphere's radius, or a torus's major radius (its minor
    # radius is the coronal one); the centre rises with it so the lowest point stays put.
    radius = ("major_radius" if "contact.tf_medial.b.1.major_radius" in model.params
              else "radius")
    dish = [f"params:contact.tf_{side}.b.1.{f}" for side in ("medial", "lateral")
            for f in (radius, "center[1]")]
    out.append(_offset(tuple(dish), "dish_radius", _OFFSET_BOUNDS["geometry"]))
    out.append(_offset(tuple(f"params:contact.post_cam.a.centers[{i}, 0]" for i in range(2)),
                       "post_ap", _OFFSET_BOUNDS["geometry"]))
    k_c = np.asarray(model.params["contact_stiffness"])
    out.append(_offset(tuple(f"contacts.{c}.stiffness" for c in model.spec.contacts),
                       "contact_stiffness", _OFFSET_BOUNDS["contact_stiffness"],
                       tuple(float(k) for k in k_c)))
    return tuple(out)


def parameter_steps(model: Model, plist: tuple[Parameter, ...]) -> tuple[list[float],
                                                                          list[str]]:
    """Heat-map step (SI) and row label of each parameter of :func:`parameter_set`."""
    steps, labels = [], []
    for p in plist:
        name = str(p.name)
        kind, _, lig = name.rpartition("_") if name.startswith(("k_", "eps_r_")) \
            else (name, "", "")
        if kind == "k":
            steps.append(0.1 * ligament_stiffness(model, lig))
            labels.append(f"{lig} k (+10 %)")
        else:
            step, label = _STEPS[kind]
            steps.append(step)
            labels.append(label.format(lig=lig))
    return steps, labels


@partial(jax.jit, static_argnums=(0, 1))
def _contact_normals(structure, apply, params: dict, theta: Any, q: Any) -> Any:
    """Normal force of each contact pair per frame (N), shape (n, n_contacts)."""
    params = apply(params, theta)
    poses = jax.vmap(lambda x: body_poses(structure, params, x))(q)
    _, normal = jax.vmap(lambda r, o: contact_forces(structure.contacts, params, r, o))(*poses)
    return normal


@dataclass
class Squat:
    """One squat: per frame (n) outputs in SI, and their derivatives in ``theta``.

    ``jac[key]`` has shape ``output.shape + (n_theta,)``; ``params`` names the columns.
    """

    variant: str
    flexion: NDArray[np.float64]
    theta: NDArray[np.float64]
    params: tuple[Parameter, ...]
    out: dict[str, NDArray[np.float64]]
    jac: dict[str, NDArray[np.float64]]
    model: Model = field(repr=False)

    @property
    def strains(self) -> NDArray[np.float64]:
        """Element strains ``L/L0 - 1`` (n, n_elements); 0 for slack-free elements."""
        return np.asarray(element_strains(np.asarray(self.out["length"]),
                                          np.asarray(self.out["slack_length"])))

    def channel(self, name: str) -> NDArray[np.float64]:
        """A measure channel over the frames (SI)."""
        return self.out["measure"][:, self.model.structure.measure_channels.index(name)]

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
        return self.out["force"][:, idx].sum(axis=1)

    def quadriceps(self) -> NDArray[np.float64]:
        """Quadriceps load (N): the sum of the three bundles' tensions (T + 2T + T)."""
        quad = self.model.structure.element_names.index("quadriceps")
        return QUAD_BUNDLES * self.out["force"][:, quad]


#: Patellar flexion of the initial guess: PATELLA_FLEXION_RATIO x knee flexion - offset
#: (rad), a rough fit to solved squats (14 deg at 35, 55-64 deg at 110 deg of flexion).
PATELLA_FLEXION_RATIO, PATELLA_FLEXION_OFFSET = 0.55, np.radians(5.0)


def _initial_guess(model: Model, flexion: NDArray[np.float64], *, patella_scale: float = 1.0,
                   tension: float | None = 100.0) -> NDArray[np.float64]:
    """Crude unknowns per frame: hip angle from the rig geometry, patella on the groove.

    The patella origin is turned about the trochlear groove's axis (the patellofemoral
    contact's torus centre) by its guessed flexion (times ``patella_scale``), so the button
    starts on the groove; ``tension`` (N) is the quadriceps cable's guess.
    """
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
    theta = patella_scale * np.maximum(PATELLA_FLEXION_RATIO * flexion
                                       - PATELLA_FLEXION_OFFSET, 0.0)
    q[:, names.index("pf_flexion")] = theta
    groove = model.params.get("contact.patellofemoral.b.center")
    if groove is not None:
        rel = (np.asarray(model.params["joint_parent_p"][s.joint_names.index("patellofemoral")])
               - np.asarray(groove))[:2]
        c, sn = np.cos(theta), np.sin(theta)   # the patella moves distally: about -z
        q[:, names.index("pf_ap")] = c * rel[0] + sn * rel[1] - rel[0]
        q[:, names.index("pf_si")] = -sn * rel[0] + c * rel[1] - rel[1]
    x = q[:, list(s.free)]
    if tension is None:   # the hand holds the flexion: no actuator unknown
        return x
    return np.hstack([x, np.full((flexion.size, 1), tension)])


def _first_frame(solve, model: Model, flexion: NDArray[np.float64],
                 hand: bool = False) -> NDArray[np.float64] | None:
    """The first frame solved from several initial guesses at once (one per batch lane).

    Lanes vary the quadriceps tension guess (50-400 N) and the patellar flexion guess
    (x 0.8-1.2); returns the first converged solution, or None.
    """
    n = flexion.size
    guesses = np.vstack([
        _initial_guess(model, flexion[:1], patella_scale=(1.0, 0.8, 1.2)[(j // 4) % 3],
                       tension=None if hand else 50.0 * 2 ** (j % 4)) for j in range(n)])
    _, _, sol, ok = solve(np.full(n, flexion[0]), guesses)
    return sol[int(np.flatnonzero(ok)[0])] if ok.any() else None


def squat(
    model: Model,
    flexion_deg: ArrayLike,
    *,
    theta: ArrayLike | None = None,
    x0: NDArray[np.float64] | None = None,
    variant: str = "",
    passes: int = 4,
    loads: dict[str, float] | None = None,
    hand: dict[str, float] | None = None,
    globalization: str = "residual",
) -> Squat:
    """Solve the squat at every flexion (deg), with parameter offsets ``theta`` (SI).

    ``loads`` overrides the model's load values by name (N, N*m), e.g. the passive
    protocol's small ankle load and manual moments. ``hand``: the flexion is held by the
    hand (its reaction), not by the quadriceps; the constant-force elements named in it
    (quadriceps, hamstrings) then pull with these fixed tensions (N). ``globalization``:
    Newton's step test (:class:`ligsim.solvers.newton.NewtonOptions`).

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
    params = {k: jnp.asarray(v) for k, v in model.params.items()}
    for name, tension in (hand or {}).items():
        params["law_force"] = params["law_force"].at[s.element_names.index(name)].set(tension)
    apply = parameter_applier(model, plist)
    actuators = None if hand is not None else {"quadriceps": "knee_flexion"}

    def solve(flex_rad, x, max_iter=_MAX_ITER):
        out, jac = batch_derivatives(model, plist, theta, start=x, params=params,
                                     prescribed={"knee_flexion": flex_rad}, loads=loads,
                                     actuators=actuators, max_iter=max_iter,
                                     globalization=globalization)
        out["contact"] = np.asarray(_contact_normals(s, apply, params, jnp.asarray(theta),
                                                     jnp.asarray(out["q"])))
        sol = np.hstack([out["q"][:, list(s.free)], out["actuator_force"]])
        return jac, out, sol, out["status"] == int(Status.CONVERGED)

    if x0 is None:
        guess = _initial_guess(model, flexion, tension=None if hand is not None else 100.0)
        _, _, sol, ok = solve(flexion, guess)
        first = sol[0] if ok[0] else _first_frame(solve, model, flexion, hand is not None)
        if first is None:
            raise ConvergenceError(f"knee-tka squat: the first frame did not converge "
                                   f"(variant {variant!r})")
        x, ok = np.tile(first, (flexion.size, 1)), np.zeros(flexion.size, bool)
        ok[0] = True
    else:
        x = np.array(x0, float)
        _, _, sol, ok = solve(flexion, x)
        x = np.where(ok[:, None], sol, x)
    for k in np.flatnonzero(~ok):
        # From the nearest converged frame below; the first frames, from the one above.
        done = np.flatnonzero(ok)
        if done.size == 0:
            raise ConvergenceError(f"knee-tka squat: frame {k} failed with no converged "
                                   f"frame to continue from (variant {variant!r})")
        below = done[done < k]
        j = below[-1] if below.size else done[0]
        x[k] = _continue(solve, flexion[j], x[j], flexion[k], s, flexion.size, passes)
        ok[k] = True
    jac, out, _, ok = solve(flexion, x)
    if not ok.all():
        raise ConvergenceError(f"knee-tka squat: {int((~ok).sum())} frame(s) failed to "
                               f"converge (variant {variant!r})")
    return Squat(variant, flexion, theta, plist, out, {k: np.asarray(v) for k, v in jac.items()},
                 model)


#: Largest change between neighbouring solutions accepted as one continuous branch.
_JUMP = {"rotation": np.radians(8.0), "translation": 4e-3}


def _continue(solve, start: float, x: NDArray[np.float64], target: float, s, lanes: int,
              passes: int) -> NDArray[np.float64]:
    """Continuation in flexion from ``start`` (solution ``x``) to ``target`` (rad).

    Each call tries n step sizes at once (one per batch lane) and keeps the longest that
    converged on the same branch (no coordinate jumping by more than ``_JUMP``).
    """
    kinds = [s.coordinate_types[i] for i in s.free]
    limit = np.array([_JUMP[k] for k in kinds] + [np.inf] * (x.size - len(kinds)))
    cur = start
    for _ in range(64 * passes):
        trial = cur + (target - cur) * (np.arange(1, lanes + 1) / lanes) ** 2
        _, _, sol, ok = solve(trial, np.tile(x, (lanes, 1)), _STEP_ITER)
        good = ok & np.all(np.abs(sol - x[None, :]) <= limit[None, :], axis=1)
        if not good.any():
            raise ConvergenceError(f"knee-tka squat: continuation stalled at "
                                   f"{np.degrees(cur):.2f} deg on the way to "
                                   f"{np.degrees(target):.2f} deg")
        j = int(np.flatnonzero(good)[-1])
        cur, x = trial[j], sol[j]
        if j == lanes - 1:
            return x
    raise ConvergenceError("knee-tka squat: continuation did not reach its target")


def squat_table(result: Squat) -> pd.DataFrame:
    """The per-frame table: variant, flexion, Grood-Suntay kinematics, loads, ligaments."""
    meta = result.model.spec.metadata
    quad = result.quadriceps()
    start = result.out["length"][0, result.model.structure.element_names.index("quadriceps")]
    lq = result.out["length"][:, result.model.structure.element_names.index("quadriceps")]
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
    k0 = ligament_stiffness(model, ligament)
    if np.all(nominal.ligament_force(ligament) <= 0.0):
        return None
    base = nominal.ligament_strain(ligament).mean()
    idx = [model.structure.element_names.index(b) for b in LIGAMENTS[ligament]]
    slack = nominal.out["slack_length"][idx]
    state = {"x": _solution(nominal)}

    cache: dict[float, tuple[float, float]] = {}

    def g_and_dg(k):
        if k in cache:
            return cache[k]
        theta = nominal.theta.copy()
        theta[col] = max(k, 1e-3 * k0) - k0
        r = squat(model, np.degrees(nominal.flexion), theta=theta, x0=state["x"],
                  variant=nominal.variant)
        state["x"] = _solution(r)
        dstrain = (r.jac["length"][:, idx, col] / slack).mean()
        cache[k] = (r.ligament_strain(ligament).mean() - base - change, dstrain)
        return cache[k]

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
    return np.hstack([r.out["q"][:, list(s.free)], r.out["actuator_force"]])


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
    from ligsim.analysis.sensitivity import local_sensitivity

    channels = result.model.structure.measure_channels
    rows = [channels.index(ch) for ch, _ in KINEMATICS.values()]
    steps, labels = parameter_steps(result.model, result.params)
    return local_sensitivity(result.jac["measure"][:, rows, :], steps,
                             outputs=list(KINEMATICS), parameters=labels,
                             scale=[f for _, f in KINEMATICS.values()])


# ── fitting ligament stiffnesses to kinematics and loads ───────────────────────

#: Columns of a kinematics CSV (real or synthetic): flexion and Grood-Suntay outputs, with
#: optional loads. Units in the names; a ``synthetic`` column (true/false) is required.
CSV_COLUMNS = ("flexion_deg", "vv_deg", "ie_deg", "ap_mm", "ml_mm", "is_mm")
CSV_OPTIONAL = ("quad_N",)
LOAD_WEIGHT = 0.1   # residual weight of a load in N: 10 N count as 1 deg or 1 mm


def read_kinematics_csv(path: str | Path) -> pd.DataFrame:
    """Read measured squat kinematics, checking every value.

    Format: one row per frame, flexion increasing within the simulator's squat range
    (35-110 deg); columns ``flexion_deg, vv_deg, ie_deg, ap_mm, ml_mm, is_mm`` (Grood-Suntay,
    seed 001 signs: valgus, external, medial, anterior, proximal positive), optional
    ``quad_N``, and ``synthetic`` (true for generated data, false for measurements; one
    value for the whole file). ``#`` lines are comments.

    Raises
    ------
    LigError
        ``file: column: rule; got value (row n)`` for a missing column, a value that is not
        a finite number, flexion outside the range or not increasing, or a mixed
        ``synthetic`` column.
    """
    df = read_csv_table(path)
    missing = [c for c in (*CSV_COLUMNS, "synthetic") if c not in df.columns]
    if missing:
        raise LigError(f"{path}: columns: must include {', '.join(CSV_COLUMNS)}, synthetic; "
                       f"missing {missing}")
    if df.empty:
        raise LigError(f"{path}: rows: must hold at least one frame; got none")
    for col in (*CSV_COLUMNS, *[c for c in CSV_OPTIONAL if c in df.columns]):
        values = pd.to_numeric(df[col], errors="coerce").to_numpy(float)
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            raw = df[col].iloc[bad[0]]
            shown = repr(raw) if raw else "an empty field"
            raise LigError(f"{path}: {col}: must be a finite number; got {shown} "
                           f"(row {bad[0] + 1})")
        df[col] = values
    flex = df["flexion_deg"].to_numpy()
    out = np.flatnonzero((flex < START_DEG) | (flex > FLEXION_END_DEG))
    if out.size:
        raise LigError(f"{path}: flexion_deg: must be within the simulator's squat range "
                       f"{START_DEG:g}-{FLEXION_END_DEG:g} deg; got {flex[out[0]]:g} "
                       f"(row {out[0] + 1})")
    back = np.flatnonzero(np.diff(flex) <= 0)
    if back.size:
        raise LigError(f"{path}: flexion_deg: must increase from row to row; got "
                       f"{flex[back[0] + 1]:g} after {flex[back[0]]:g} (row {back[0] + 2})")
    flags = df["synthetic"].astype(str).str.strip().str.lower()
    if not flags.isin(("true", "false")).all() or flags.nunique() != 1:
        raise LigError(f"{path}: synthetic: must be one value for the file, true or false; "
                       f"got {sorted(set(df['synthetic'].astype(str)))}")
    df["synthetic"] = flags == "true"
    return df


def _predictions(result: Squat, cols: list[int], quad: bool) -> tuple:
    """Fitted channels (kinematics, then the quadriceps load if ``quad``), their Jacobian."""
    kin = result.kinematics()
    channels = result.model.structure.measure_channels
    p, j = [], []
    for col, (ch, f) in KINEMATICS.items():
        p.append(kin[col])
        j.append(result.jac["measure"][:, channels.index(ch), :][:, cols] * f)
    if quad:
        p.append(result.quadriceps())
        j.append(QUAD_BUNDLES * result.jac["actuator_force"][:, 0, :][:, cols])
    return np.concatenate(p), np.concatenate(j)


def _observations(data: pd.DataFrame) -> tuple:
    """Measured channels in :func:`_predictions`' order, weights (load: LOAD_WEIGHT), labels."""
    n = len(data)
    cols = [*KINEMATICS, *(["quad_N"] if "quad_N" in data else [])]
    weight = np.concatenate([np.full(n, LOAD_WEIGHT if c == "quad_N" else 1.0) for c in cols])
    return (np.concatenate([data[c].to_numpy(float) for c in cols]), weight,
            [c for c in cols for _ in range(n)])


def _residuals(result: Squat, data: pd.DataFrame, cols: list[int]) -> tuple:
    kin = result.kinematics()
    channels = result.model.structure.measure_channels
    r, j = [], []
    for col, (ch, f) in KINEMATICS.items():
        r.append(kin[col] - data[col].to_numpy())
        j.append(result.jac["measure"][:, channels.index(ch), :][:, cols] * f)
    if "quad_N" in data:
        r.append(LOAD_WEIGHT * (result.quadriceps() - data["quad_N"].to_numpy()))
        j.append(LOAD_WEIGHT * QUAD_BUNDLES * result.jac["actuator_force"][:, 0, :][:, cols])
    return np.concatenate(r), np.concatenate(j)


def stiffness_parameters(model: Model, ligaments: tuple[str, ...],
                         bounds_factor: tuple[float, float] = (0.2, 5.0)) -> list[Parameter]:
    """Whole-ligament stiffnesses (N) as offset groups of their bundles' stiffnesses.

    A ligament's value ``k`` shifts each of its ``n`` bundles by ``(k - k0) / n`` (``k0``
    the model's whole-ligament stiffness), as :func:`parameter_set`'s ``k_`` offsets do;
    bounds ``bounds_factor`` times ``k0``.
    """
    out = []
    for g in ligaments:
        k0 = ligament_stiffness(model, g)
        bundles = LIGAMENTS[g]
        out.append(Parameter(tuple(f"elements.{b}.law.stiffness" for b in bundles),
                             k0 * bounds_factor[0], k0 * bounds_factor[1], name=f"k_{g}",
                             reference=k0, combine="offset",
                             weights=(1 / len(bundles),) * len(bundles)))
    return out


def fit_stiffness(
    model: Model, data: pd.DataFrame, ligaments: tuple[str, ...] = ("MCL", "LCL"),
    *, bounds_factor: tuple[float, float] = (0.2, 5.0), variant: str = "",
) -> dict[str, Any]:
    """Fit whole-ligament stiffnesses (N) to measured kinematics (and quadriceps load).

    A call of :func:`ligsim.calibrate` (bounded trust-region least squares, sum of squares)
    on the residuals (deg, mm, 0.1 x N) with their exact Jacobian from the implicit
    derivatives of every frame: a Jacobian :class:`~ligsim.calibration.FunctionExperiment`,
    since the squat's solve sequence (frame continuation and restarts) is not a protocol;
    each evaluation warm-starts from the last. Returns the fitted k and their standard
    errors, the fitted squat, the fitted model (``model``, with provenance), the
    calibration result (``calibration``), and RMSE / Pearson per channel for the fitted and
    the nominal k.

    Raises
    ------
    LigError
        When a ligament to fit is slack in every frame (its k cannot change the squat).
    """
    from ligsim.calibration import calibrate

    flex = data["flexion_deg"].to_numpy()
    plist = parameter_set(model)
    names = [p.name for p in plist]
    cols = [names.index(f"k_{lig}") for lig in ligaments]
    k0 = np.array([ligament_stiffness(model, g) for g in ligaments])
    state: dict[str, Any] = {"x": None, "result": None}

    def solve(k):
        theta = np.zeros(len(plist))
        theta[cols] = k - k0
        res = squat(model, flex, theta=theta, x0=state["x"], variant=variant)
        state["x"], state["result"] = _solution(res), res
        return _predictions(res, cols, "quad_N" in data)

    cache: dict[tuple, tuple] = {}

    def predict(k):
        key = tuple(np.round(k, 12))
        if key not in cache:
            cache[key] = solve(k)
        return cache[key]

    inert = [g for g, column in zip(ligaments, predict(k0)[1].T, strict=True)
             if not column.any()]
    start = state["result"]  # the squat at the nominal k
    if inert:  # slack all squat long: its k moves nothing, the fit cannot see it
        raise LigError(f"ligaments: must carry load somewhere in the squat to be fitted; got "
                       f"{', '.join(inert)} slack in every frame (variant {variant!r})")
    y, weight, channels = _observations(data)
    experiment = FunctionExperiment(predict, y, weight=weight, channels=channels,
                                    jacobian=True, name="squat",
                                    source=data.attrs.get("source"))
    fit = calibrate(model, stiffness_parameters(model, ligaments, bounds_factor),
                    [experiment], average=False, max_iter=None,
                    options={"x_scale": k0, "xtol": 1e-9, "ftol": 1e-10, "gtol": 1e-10},
                    metadata={"study": "knee-tka fit_stiffness", "variant": variant})
    fitted = squat(model, flex, theta=_theta(plist, cols, fit.values - k0), x0=state["x"],
                   variant=variant)
    r, jac = _residuals(fitted, data, cols)
    cov = covariance(r, jac)   # Gauss-Newton covariance, N^2
    return {"k": {g: float(v) for g, v in zip(ligaments, fit.values, strict=True)},
            "k_se": {g: float(np.sqrt(cov[i, i])) for i, g in enumerate(ligaments)},
            "squat": fitted, "validation": validation_table(fitted, data),
            "nominal_validation": validation_table(start, data), "result": fit.result,
            "calibration": fit, "model": fit.model}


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


# ── the whole study (seed 001 Tables 3-6, Figs. 2-3) ───────────────────────────

FRAMES = 16
#: Synthetic "measured" squat for the fitting demo (SYNTHETIC: generated by ligsim from the
#: balanced model with these whole-ligament stiffnesses, plus Gaussian noise).
SYNTHETIC_TRUE_K = {"MCL": 480.0, "LCL": 560.0}
SYNTHETIC_NOISE = {"vv_deg": 0.05, "ie_deg": 0.1, "ap_mm": 0.1, "ml_mm": 0.05, "is_mm": 0.05,
                   "quad_N": 5.0}


def flexion_grid(frames: int = FRAMES) -> NDArray[np.float64]:
    """Squat frames (deg): from 35 deg to 110 deg."""
    return np.linspace(START_DEG, FLEXION_END_DEG, frames)


def synthetic_measurements(model: Model, flexion_deg: ArrayLike, *, noise: bool = True,
                           seed: int = 0) -> pd.DataFrame:
    """A SYNTHETIC measured squat: the model with :data:`SYNTHETIC_TRUE_K`, plus noise."""
    plist = parameter_set(model)
    names = [p.name for p in plist]
    theta = np.zeros(len(plist))
    for lig, k in SYNTHETIC_TRUE_K.items():
        theta[names.index(f"k_{lig}")] = k - ligament_stiffness(model, lig)
    table = squat_table(squat(model, flexion_deg, theta=theta, variant="synthetic"))
    cols = [*CSV_COLUMNS, "quad_N"]
    data = table[cols].copy()
    if noise:
        rng = np.random.default_rng(seed)
        for c, sd in SYNTHETIC_NOISE.items():
            data[c] = data[c] + rng.normal(0.0, sd, len(data))
    data["synthetic"] = True
    return data


def _k_theta(plist, ligament: str, k: float, model: Model) -> NDArray[np.float64]:
    theta = np.zeros(len(plist))
    theta[[p.name for p in plist].index(f"k_{ligament}")] = k - ligament_stiffness(model,
                                                                                  ligament)
    return theta


def sensitivity(model: Model, nominal: Squat, *, inverse: bool = True) -> dict[str, Any]:
    """Seed 001 2.3 for one variant: US-error stiffnesses and the implant malrotation.

    Returns Table 5 (k per ligament and sign; ``None`` everywhere when ``inverse`` is
    false, which skips the inverse problem), Table 6 rows (mean, SD of nominal -
    perturbed) and the kinematic curves (Fig. 3).
    """
    plist, flex = nominal.params, np.degrees(nominal.flexion)
    x0 = _solution(nominal)
    t5, rows, curves = [], [], {"nominal": nominal.kinematics()}
    for lig, err in US_STRAIN_ERROR.items():
        ks = {sign: stiffness_for_strain_change(model, nominal, lig, sign * err)
              if inverse else None for sign in (+1, -1)}
        t5.append({"variant": nominal.variant, "ligament": lig, "strain_change": err,
                   "k_nominal_N": ligament_stiffness(model, lig),
                   "k_for_plus_N": ks[+1], "k_for_minus_N": ks[-1]})
        # Table 6's US columns run the paper's Table 5 stiffnesses (issue 14 rule: every
        # paper cell is compared with the same perturbation, whatever k ligsim's own
        # inverse problem finds; a ligament slack all squat long is still run).
        for k in PAPER_US_K.get(nominal.variant, {}).get(lig, ()):
            pert = squat(model, flex, theta=_k_theta(plist, lig, k, model), x0=x0,
                         variant=nominal.variant)
            label = f"{lig} k={k:.0f} N"
            curves[label] = pert.kinematics()
            rows += _rows(nominal, pert, label)
    col = [p.name for p in plist].index("implant_rotation")
    for sign in (-1, +1):
        theta = np.zeros(len(plist))
        theta[col] = sign * np.radians(IMPLANT_IE_DEG)
        pert = squat(model, flex, theta=theta, x0=x0, variant=nominal.variant)
        label = f"implant IE {sign * IMPLANT_IE_DEG:+.1f} deg"
        curves[label] = pert.kinematics()
        rows += _rows(nominal, pert, label)
    return {"table5": pd.DataFrame(t5), "table6": pd.DataFrame(rows), "curves": curves}


def _rows(nominal: Squat, pert: Squat, label: str) -> list[dict]:
    d = kinematic_differences(nominal, pert)
    return [{"variant": nominal.variant, "perturbation": label, **r} for r in
            d.to_dict("records")]


def table3(models: dict[str, Model], squats: dict[str, Squat]) -> pd.DataFrame:
    """Ligament parameters per variant (seed 001 Table 3) with the generic slack lengths."""
    rows = []
    for variant, model in models.items():
        s = model.structure
        for lig, bundles in LIGAMENTS.items():
            idx = [s.element_names.index(b) for b in bundles]
            rows.append({
                "variant": variant, "ligament": lig, "bundles": len(bundles),
                "eps_r": float(model.params["element_reference_strain"][idx[0]]),
                "k_N": float(np.sum(model.params["law_stiffness"][idx])),
                "slack_length_mm": float(np.mean(squats[variant].out["slack_length"][idx]) * 1e3),
                "max_force_N": float(squats[variant].ligament_force(lig).max()),
                "slack_all_squat": bool(np.all(squats[variant].ligament_force(lig) <= 0))})
    return pd.DataFrame(rows)


def post_cam_engagement_deg(result: Squat) -> float | None:
    """First flexion (deg, linear between frames) where the post-cam force exceeds 1 N."""
    f = result.out["contact"][:, CONTACTS.index("post_cam")]
    on = np.flatnonzero(f > 1.0)
    if on.size == 0:
        return None
    k = int(on[0])
    if k == 0:
        return float(np.degrees(result.flexion[0]))
    a, b = np.degrees(result.flexion[k - 1:k + 1])
    return float(a + (b - a) * (1.0 - f[k - 1]) / (f[k] - f[k - 1]))


def run_study(frames: int = FRAMES, variants: tuple[str, ...] = tuple(VARIANTS),
              fit: bool = True, squats: Mapping[str, Squat] | None = None) -> dict[str, Any]:
    """Every result of the reproduction, in memory (``ligsim reproduce knee-tka`` writes it).

    ``squats``: nominal squats already solved (variant -> :func:`squat` of that variant's
    bundled model over ``flexion_grid(frames)``), reused instead of solved again.
    """
    import time

    t0 = time.perf_counter()
    flex = flexion_grid(frames)
    given = dict(squats or {})
    for v, s in given.items():
        if (v not in variants or s.variant != v or s.theta.any()
                or not np.array_equal(s.flexion, np.radians(flex))):
            raise LigError(f"knee-tka: squats: {v!r} must be the nominal squat of a variant "
                           f"in {list(variants)} over flexion_grid({frames})")
    models = {v: given[v].model if v in given else load_variant(v) for v in variants}
    squats = {v: given.get(v) or squat(models[v], flex, variant=v) for v in variants}
    t_squat = time.perf_counter()
    sens = {v: sensitivity(models[v], squats[v]) for v in variants}
    t_sens = time.perf_counter()
    out = {"flexion_deg": flex, "models": models, "squats": squats, "sensitivity": sens,
           "heat_maps": {v: heat_map(squats[v]) for v in variants},
           "table3": table3(models, squats),
           "timing_s": {"squats_incl_compile": t_squat - t0, "sensitivity": t_sens - t_squat}}
    out["diagnosis"] = {v: collateral_diagnosis(models[v], squats[v]) for v in variants}
    t_diag = time.perf_counter()
    out["passive"], out["passive_errors"] = {}, {}
    for v in variants:
        try:
            out["passive"][v] = passive_flexion(models[v], v)
        except ConvergenceError as err:   # reported, not hidden: Table 1 then lacks v
            out["passive_errors"][v] = str(err)
            continue
        for case, message in out["passive"][v].attrs["failed"].items():
            out["passive_errors"][f"{v} {case}"] = message
    out["laxity"] = {v: laxity_ranges(p) for v, p in out["passive"].items()}
    out["laxity_missing"] = {v: laxity_missing(p) for v, p in out["passive"].items()}
    t_passive = time.perf_counter()
    out["drawer"], out["drawer_errors"] = {}, {}
    for v in variants:
        try:
            out["drawer"][v] = drawer_laxity(models[v], v)
        except ConvergenceError as err:   # reported, not hidden: the comparison lacks v
            out["drawer_errors"][v] = str(err)
    out["compare"] = comparisons(out)
    out["timing_s"] |= {"diagnosis": t_diag - t_sens, "passive": t_passive - t_diag,
                        "drawer": time.perf_counter() - t_passive}
    t_sens = time.perf_counter()
    if fit and "balanced" in models:
        data = synthetic_measurements(models["balanced"], flex)
        fitted = fit_stiffness(models["balanced"], data, variant="balanced-fit")
        out["fit"] = {"data": data, **fitted}
        out["timing_s"]["fit"] = time.perf_counter() - t_sens
    out["timing_s"]["total"] = time.perf_counter() - t0
    return out


# ── passive flexion-extension laxity (seed 001 Table 1) ─────────────────────────

PASSIVE_PROTOCOL = "knee-tka-passive"
#: Muscle tensions in the passive test (N; the quadriceps per cable segment, 4x on the
#: patella): a quadriceps tone that keeps the patella in its groove, hamstrings unloaded
#: (ASSUMPTIONS, stated in the protocol file).
PASSIVE_TENSIONS_N = {"quadriceps": 20.0, "hamstring_medial": 0.0, "hamstring_lateral": 0.0}


#: Loads of a passive load case that are manual moments: each is applied at once from the
#: neutral case's solved poses, else ramped up from them (continuation in load).
MANUAL_MOMENTS = ("vv_moment", "ie_moment")
#: Fractions of a manual moment solved in turn, each from the last one's poses, where the
#: whole moment at once does not converge.
MANUAL_RAMP = (0.25, 0.5, 0.75, 1.0)
#: Newton's step test in the passive protocol: under its small loads the knee's
#: stiffnesses span about 10^6 (a soft manual-moment mode beside stiff contacts), where the
#: residual norm's line search stalls and the natural monotonicity test does not
#: (issue 14, session 5; :class:`ligsim.solvers.newton.NewtonOptions`).
PASSIVE_GLOBALIZATION = "natural"


def passive_flexion(model: Model, variant: str = "") -> pd.DataFrame:
    """The ``knee-tka-passive`` protocol on ``model``: one row per load case and frame.

    The protocol file gives the flexion range and increments and the load cases; each case
    is solved with the squat's solver and continuation in flexion, the flexion held by the
    hand (a prescribed coordinate), the muscles at :data:`PASSIVE_TENSIONS_N`, Newton
    globalized by :data:`PASSIVE_GLOBALIZATION`. The neutral case (no manual moment)
    starts from the squat's crude guess; a case with a manual moment
    (:data:`MANUAL_MOMENTS`) starts from the neutral case's solved poses, the whole moment
    at once, else ramped up by :data:`MANUAL_RAMP`. The moments are set as model values,
    so every case shares the neutral case's compiled batch. Columns: ``variant, manual``
    (load case), ``flexion_deg``, the Grood-Suntay ``vv_deg, ie_deg, ap_mm, ml_mm,
    is_mm``, ``quad_N`` and the collateral strains. A case that does not converge is left
    out and named, with the solver's message, in ``attrs["failed"]``.

    Raises
    ------
    ConvergenceError
        When a frame of the neutral case does not converge.
    """
    from ligsim.io.yaml_protocol import load_protocol

    spec = load_protocol(PASSIVE_PROTOCOL)
    step = spec.steps[0]
    scale = 1.0 if spec.units.angle == "deg" else 180.0 / np.pi
    flex = np.linspace(0.0, step.prescribed["knee_flexion"] * scale, step.increments + 1)
    cases = {case: dict(cond.loads) for case, cond in spec.conditions["manual"].items()}
    shared = {k: v for k, v in cases["neutral"].items() if k not in MANUAL_MOMENTS}
    neutral = squat(model, flex, loads=shared, variant=variant, hand=PASSIVE_TENSIONS_N,
                    globalization=PASSIVE_GLOBALIZATION)
    rows, failed = [], {}
    for case, loads in cases.items():
        moments = {k: v for k, v in loads.items() if k in MANUAL_MOMENTS}
        if {k: v for k, v in loads.items() if k not in MANUAL_MOMENTS} != shared:
            raise LigError(f"{PASSIVE_PROTOCOL}: conditions.manual.{case}.loads: must give "
                           f"the neutral case's other loads {shared}; got {loads}")
        try:
            r = _apply_moments(model, flex, shared, moments, neutral, variant)
        except ConvergenceError as err:
            failed[case] = str(err)
            continue
        table = {"variant": variant, "manual": case, "flexion_deg": flex, **r.kinematics(),
                 "quad_N": r.quadriceps()}
        for lig in ("MCL", "LCL"):
            table[f"{lig}_strain"] = r.ligament_strain(lig)
        rows.append(pd.DataFrame(table))
    out = pd.concat(rows, ignore_index=True)
    out.attrs["failed"] = failed
    return out


def _apply_moments(model: Model, flex: NDArray[np.float64], shared: dict[str, float],
                   moments: dict[str, float], neutral: Squat, variant: str) -> Squat:
    """The passive poses under ``moments`` (N*m) from ``neutral``'s: at once, else ramped."""
    if not moments:
        return neutral

    def solve(fraction: float, x: NDArray[np.float64]) -> Squat:
        loaded = model.with_values({f"loads.{k}.value": fraction * v
                                    for k, v in moments.items()}, si=True)
        return squat(loaded, flex, loads=shared, x0=x, variant=variant,
                     hand=PASSIVE_TENSIONS_N, globalization=PASSIVE_GLOBALIZATION)

    x = _solution(neutral)
    try:
        return solve(1.0, x)
    except ConvergenceError as err:
        at_once = str(err)
    try:
        for fraction in MANUAL_RAMP:
            r = solve(fraction, x)
            x = _solution(r)
    except ConvergenceError as err:
        raise ConvergenceError(f"at once: {at_once}; ramped {fraction:.0%}: {err}") from None
    return r


#: The DOF whose laxity each manual load case of the passive protocol opens.
MANUAL_DOF = {"valgus": "VV", "varus": "VV", "external": "IE", "internal": "IE"}


def laxity_missing(passive: pd.DataFrame) -> dict[str, list[str]]:
    """Per DOF, its manual load cases that did not converge (its range is then a bound)."""
    out: dict[str, list[str]] = {}
    for case in passive.attrs.get("failed", {}):
        if case in MANUAL_DOF:
            out.setdefault(MANUAL_DOF[case], []).append(case)
    return out


def laxity_ranges(passive: pd.DataFrame) -> dict[str, float]:
    """Table 1 laxity: max - min of each DOF over the flexion range and the load cases."""
    return {col.split("_")[0].upper(): float(passive[col].max() - passive[col].min())
            for col in KINEMATICS}


def collateral_diagnosis(model: Model, nominal: Squat) -> dict[str, Any]:
    """Issue 14's diagnosis of one variant (:mod:`ligsim.studies.knee_tka_diagnosis`).

    Strain response, moment and stiffness shares, strain vs stiffness, and the strain
    change the paper's Table 6 kinematics imply through this knee's geometry.
    """
    from ligsim.studies import knee_tka_diagnosis as D
    from ligsim.studies.knee_tka_compare import PAPER_TABLE6

    out = D.diagnose(nominal)
    out["strain_vs_stiffness"] = D.strain_vs_stiffness(model, nominal)
    spec = "S1" if nominal.variant == "balanced" else "S2"
    rows = []
    for col, cells in PAPER_TABLE6.items():
        if not col.startswith(spec) or "implant" in col:
            continue
        lig = col.split()[1].removeprefix("k_")
        delta = tuple(float(c.replace("−", "-").split("±")[0]) for c in cells)
        rows.append({"variant": nominal.variant, "column": col, "ligament": lig,
                     "paper_strain_change": US_STRAIN_ERROR[lig],
                     "implied_strain_change": D.implied_strain_change(nominal, lig, delta)})
    out["implied"] = pd.DataFrame(rows)
    return out


def comparisons(result: dict[str, Any]) -> dict[str, pd.DataFrame]:
    """Tables 1, 5, 6 beside the paper's with verdicts, and the headline ordering."""
    from ligsim.studies import knee_tka_compare as C

    t6 = pd.concat([v["table6"] for v in result["sensitivity"].values()], ignore_index=True)
    t5 = pd.concat([v["table5"] for v in result["sensitivity"].values()], ignore_index=True)
    side = C.table6_side_by_side(t6)
    out = {"table6": side, "headline": C.headline(side), "table5": C.table5_side_by_side(t5)}
    if result.get("laxity"):
        out["table1"] = C.table1_side_by_side(result["laxity"], result.get("laxity_missing"))
    if result.get("drawer"):
        out["markolf1984"] = compare_markolf(pd.concat(result["drawer"].values(),
                                                       ignore_index=True))
    return out
