"""Seed 001 knee-TKA: model, squat equilibrium, implicit derivatives, inverse problem, fit.

Every solve goes through one compiled function
(``ligsim.analysis.sensitivity.batch_derivatives``) for one batch size, so the module
compiles once (~1-2 min on 2 cores) and then runs in seconds.
"""

from __future__ import annotations

import dataclasses

import jax.numpy as jnp
import numpy as np
import pandas as pd
import pytest

import ligsim
from ligsim._errors import LigError
from ligsim.contact import contact_reports
from ligsim.model.kinematics import body_poses, element_lengths, slack_lengths
from ligsim.studies import knee_tka as K

FLEX = np.array([35.0, 50.0, 65.0, 80.0, 95.0, 110.0])   # deg; small for runtime
#: Seed 001 Table 3 (shared/data/seed001_parameters.csv, rows T3): eps_r and k (N).
TABLE3 = {"balanced": {"MCL": (0.04, 400), "LCL": (0.08, 650), "MPFL": (0.08, 6000),
                       "LPFL": (0.06, 3000), "PL": (-0.25, 25000)},
          "lax": {"MCL": (0.04, 700), "LCL": (0.08, 650), "MPFL": (0.08, 6000),
                  "LPFL": (0.06, 3000), "PL": (-0.25, 20000)}}


@pytest.fixture(scope="module")
def models():
    return {v: K.load_variant(v) for v in K.VARIANTS}


@pytest.fixture(scope="module")
def nominal(models):
    return K.squat(models["balanced"], FLEX, variant="balanced")


@pytest.fixture(scope="module")
def study(nominal):
    """The reproduction on FLEX (what `ligsim reproduce knee-tka` runs, fewer frames),
    reusing the nominal balanced squat, without the synthetic fit (no test here reads it;
    test_fit_command_recovers_synthetic_stiffnesses runs the fit itself)."""
    return K.run_study(FLEX.size, squats={"balanced": nominal}, fit=False)


def _params(model):
    return {k: jnp.asarray(v) for k, v in model.params.items()}


@pytest.mark.parametrize("variant", list(K.VARIANTS))
def test_reference_pose_is_seated_with_table3_ligaments(models, variant):
    m = models[variant]
    s, p = m.structure, _params(m)
    q = jnp.zeros(len(s.coordinate_names))
    overlap = np.asarray(contact_reports(s.contacts, p, *body_poses(s, p, q)))
    # Femoral component seated in the insert and the dome on the groove: zero overlap.
    np.testing.assert_allclose(overlap[[0, 1, 3]], 0.0, atol=1e-9)
    assert overlap[2] < -5e-3   # post and cam far apart in extension
    lengths, slack = np.asarray(element_lengths(s, p, q)), np.asarray(slack_lengths(s, p))
    for lig, (eps_r, k) in TABLE3[variant].items():
        idx = [s.element_names.index(b) for b in K.LIGAMENTS[lig]]
        # L0 = L_r / (1 + eps_r) at the reference pose (seed 001 eq. 3).
        np.testing.assert_allclose(slack[idx], lengths[idx] / (1 + eps_r), rtol=1e-12)
        assert np.sum(m.params["law_stiffness"][idx]) == pytest.approx(k)


def test_squat_is_an_equilibrium_of_the_rig(models, nominal):
    assert np.all(nominal.out["status"] == 0)
    # The Grood-Suntay flexion channel is the prescribed knee flexion.
    np.testing.assert_allclose(nominal.channel("knee.flexion"), np.radians(FLEX), atol=1e-12)
    # Quadriceps and hamstrings act inside the leg (hip assembly = femur), the ankle load is
    # vertical through the hip line: moment balance about the hip leaves no AP reaction at
    # the ankle, so the ankle sits on the hip's vertical line.
    np.testing.assert_allclose(nominal.channel("ankle_ap"), 0.0, atol=1e-9)
    names = nominal.model.structure.element_names
    np.testing.assert_allclose(nominal.out["force"][:, names.index("hamstring_medial")], 50.0)
    assert np.all(np.abs(nominal.out["residual"]) < 1e-5)
    table = K.squat_table(nominal)
    assert list(table.columns[:7]) == ["variant", "flexion_deg", "vv_deg", "ie_deg", "ap_mm",
                                       "ml_mm", "is_mm"]
    # The PID share is what is left of the solved tension: the parts add up.
    np.testing.assert_allclose(table.quad_passive_N + table.quad_preload_N + table.quad_pid_N,
                               table.quad_N, rtol=1e-12)
    assert np.all(table.quad_N > 0)


def test_collaterals_taut_and_patellar_retinaculum_bounded(nominal):
    # Balanced knee (seed 001 specimen 1): MCL and LCL carry load all squat long; with the
    # Table 3 k (N per unit strain) a physiological strain (< 12 %) means tens of N. The
    # MPFL/LPFL (k 6000/3000 N) stay below 12 % strain, i.e. well under 1 kN.
    for lig in ("MCL", "LCL"):
        f, eps = nominal.ligament_force(lig), nominal.ligament_strain(lig)
        assert np.all(f > 0.0), lig
        assert np.all(eps < 0.12), lig
    for lig in ("MPFL", "LPFL"):
        assert np.all(nominal.ligament_strain(lig) < 0.12), lig
        assert np.all(nominal.ligament_force(lig) < 6000.0 * (0.12 - 0.03)), lig


def test_quadriceps_cable_factor_is_the_force_on_the_patella(models, nominal):
    # The cable medial -> clamp -> central -> clamp -> lateral carries T in each of its four
    # segments, so the pull on the patella is |u1 + 2 u2 + u3| T, close to QUAD_BUNDLES * T
    # for nearly parallel bundles.
    m = models["balanced"]
    s, p = m.structure, _params(m)
    path = m.spec.elements["quadriceps"].path   # positions in the file's mm
    tension = nominal.out["actuator_force"][:, 0]
    for q in nominal.out["q"]:
        rot, org = (np.asarray(a) for a in body_poses(s, p, jnp.asarray(q)))
        pts = [org[s.body_names.index(pt.body)] + rot[s.body_names.index(pt.body)]
               @ (np.asarray(pt.position) * 1e-3) for pt in path]
        segs = [(pts[j + 1] - pts[j]) / np.linalg.norm(pts[j + 1] - pts[j]) for j in range(4)]
        pull = segs[0] - segs[1] + segs[2] - segs[3]   # each segment's pull on its patella end
        assert np.linalg.norm(pull) == pytest.approx(K.QUAD_BUNDLES, rel=0.03)
    assert np.all(tension > 0)


def test_post_cam_engages_between_60_and_90_deg(nominal):
    force = nominal.out["contact"][:, K.CONTACTS.index("post_cam")]
    assert np.all(force[FLEX <= 65] == 0.0)
    assert np.all(force[FLEX >= 95] > 10.0)
    assert 60.0 <= K.post_cam_engagement_deg(nominal) <= 90.0


@pytest.mark.parametrize("name, h", [("k_MCL", 20.0), ("k_LCL", 30.0),
                                     ("implant_rotation", np.radians(0.2)),
                                     ("insert_thickness", 1e-4)])
def test_implicit_derivatives_match_central_differences(models, nominal, name, h):
    m = models["balanced"]
    col = [p.name for p in nominal.params].index(name)
    x0 = K._solution(nominal)
    theta = np.zeros(len(nominal.params))
    plus = K.squat(m, FLEX, theta=theta + h * np.eye(len(theta))[col], x0=x0)
    minus = K.squat(m, FLEX, theta=theta - h * np.eye(len(theta))[col], x0=x0)
    channels = [nominal.model.structure.measure_channels.index(ch)
                for ch, _ in K.KINEMATICS.values()]
    fd = (plus.out["measure"] - minus.out["measure"])[:, channels] / (2 * h)
    auto = nominal.jac["measure"][:, channels, col]
    # Per channel, relative to its largest derivative over the squat (floor: 1e-3 of the
    # largest of all, for channels the parameter barely moves).
    scale = np.maximum(np.max(np.abs(auto), axis=0), 1e-3 * np.max(np.abs(auto)))
    np.testing.assert_allclose(auto / scale, fd / scale, atol=2e-3)


def test_inverse_problem_recovers_the_stiffness_of_a_strain_change(models, nominal):
    # Closed loop: the mean LCL strain change produced by k = 500 N (forward solve) must be
    # met by the Newton inverse (implicit derivatives as g') at k = 500 N.
    m = models["balanced"]
    x0 = K._solution(nominal)
    forward = K.squat(m, FLEX, theta=K._k_theta(nominal.params, "LCL", 500.0, m), x0=x0)
    change = forward.ligament_strain("LCL").mean() - nominal.ligament_strain("LCL").mean()
    assert change > 0   # a softer LCL strains more
    k = K.stiffness_for_strain_change(m, nominal, "LCL", change)
    assert k == pytest.approx(500.0, rel=1e-4)
    # The US error itself is out of reach in this generic knee (kinematically driven LCL).
    assert K.stiffness_for_strain_change(m, nominal, "LCL", K.US_STRAIN_ERROR["LCL"]) is None


def test_slack_lcl_of_the_lax_knee_has_no_us_stiffness(models, study):
    lax = study["squats"]["lax"]
    assert np.all(lax.ligament_force("LCL") == 0.0)
    assert K.stiffness_for_strain_change(models["lax"], lax, "LCL", 0.0057) is None


def test_fit_command_recovers_synthetic_stiffnesses(models, tmp_path):
    # `ligsim fit knee-tka`: noise-free SYNTHETIC data from known k are fitted back.
    import json

    from ligsim.cli import main

    data = K.synthetic_measurements(models["balanced"], FLEX, noise=False)
    csv = tmp_path / "squat.csv"
    data.to_csv(csv, index=False)
    out = tmp_path / "fit"
    assert main(["fit", "knee-tka", "--data", str(csv), "--out", str(out), "--quiet"]) == 0
    summary = json.loads((out / "fit.json").read_text())
    for lig, k in K.SYNTHETIC_TRUE_K.items():
        assert summary["k_N"][lig] == pytest.approx(k, rel=1e-3)
        assert summary["k_nominal_N"][lig] == TABLE3["balanced"][lig][1]
    assert summary["data_synthetic"] is True
    fitted = {r["quantity"]: r for r in summary["validation_fitted"]}
    nominal = {r["quantity"]: r for r in summary["validation_nominal"]}
    assert fitted["ie_deg"]["rmse"] < 1e-3
    assert nominal["ie_deg"]["rmse"] > fitted["ie_deg"]["rmse"]
    assert (out / "validation.csv").read_text().startswith("# data: SYNTHETIC")
    assert (out / "fitted_squat.csv").read_text().startswith("# data: SYNTHETIC")
    # The fitted model is an ordinary model file with its provenance (issue 12).
    import hashlib

    fitted_model = ligsim.load_model(out / "fitted_model.yaml")
    assert summary["converged"] is True
    assert fitted_model.hash == summary["fitted_model_hash"] != models["balanced"].hash
    meta = fitted_model.spec.metadata["fit"]
    assert meta["nominal_model_hash"] == models["balanced"].hash
    assert meta["data_sha256"]["squat"] == hashlib.sha256(csv.read_bytes()).hexdigest()
    for lig in K.SYNTHETIC_TRUE_K:
        assert K.ligament_stiffness(fitted_model, lig) == pytest.approx(summary["k_N"][lig])


def test_fit_command_keeps_earlier_outputs(tmp_path, capsys):
    from ligsim.cli import main

    (tmp_path / "fit.json").write_text("mine")
    csv = tmp_path / "squat.csv"
    _squat_csv(csv)
    for force in ([], ["--force"]):
        assert main(["fit", "knee-tka", "--data", str(csv), "--out", str(tmp_path),
                     *force]) == 4
        assert capsys.readouterr().err.strip() == (
            f"ligsim: error: {tmp_path}: exists, is not empty and was not written by ligsim "
            "(no .ligsim-output.json); choose another --out (--force never replaces it)")
    assert (tmp_path / "fit.json").read_text() == "mine"
    assert main(["fit", "knee-tka", "--data", str(csv), "--out", str(tmp_path / "o"),
                 "--ligaments", "MCL,ACL"]) == 2
    assert capsys.readouterr().err.strip() == (
        "ligsim: error: --ligaments: must name ligaments among MCL, LCL, MPFL, LPFL, PL; "
        "got 'MCL,ACL'")


def test_fit_refuses_a_ligament_slack_all_squat(models):
    data = pd.DataFrame({c: np.zeros(FLEX.size) for c in K.CSV_COLUMNS} | {"flexion_deg": FLEX})
    with pytest.raises(LigError) as err:
        K.fit_stiffness(models["lax"], data, ("MCL", "LCL"), variant="lax")
    assert str(err.value) == ("ligaments: must carry load somewhere in the squat to be fitted; "
                              "got LCL slack in every frame (variant 'lax')")


def _squat_csv(path, **changes):
    rows = {c: [0.0, 0.0] for c in K.CSV_COLUMNS} | {"flexion_deg": [35.0, 50.0],
                                                     "synthetic": [False, False]}
    pd.DataFrame(rows | changes).to_csv(path, index=False)
    return path


def test_kinematics_csv_needs_its_columns(tmp_path):
    path = tmp_path / "bad.csv"
    pd.DataFrame({"flexion_deg": [35.0], "vv_deg": [0.0]}).to_csv(path, index=False)
    with pytest.raises(LigError, match="columns: must include"):
        K.read_kinematics_csv(path)
    good = K.read_kinematics_csv(_squat_csv(tmp_path / "good.csv"))
    assert len(good) == 2 and not good["synthetic"].any()


@pytest.mark.parametrize(("changes", "message"), [
    ({"ie_deg": [0.0, float("nan")]},
     "ie_deg: must be a finite number; got an empty field (row 2)"),
    ({"ap_mm": ["1.0", "x"]}, "ap_mm: must be a finite number; got 'x' (row 2)"),
    ({"flexion_deg": [20.0, 50.0]},
     "flexion_deg: must be within the simulator's squat range 35-110 deg; got 20 (row 1)"),
    ({"flexion_deg": [50.0, 40.0]},
     "flexion_deg: must increase from row to row; got 40 after 50 (row 2)"),
    ({"synthetic": [True, False]},
     "synthetic: must be one value for the file, true or false; got ['False', 'True']"),
])
def test_kinematics_csv_rules(tmp_path, changes, message):
    path = _squat_csv(tmp_path / "bad.csv", **changes)
    with pytest.raises(LigError) as err:
        K.read_kinematics_csv(path)
    assert str(err.value) == f"{path}: {message}"


def test_study_refuses_a_squat_it_would_not_solve(nominal):
    wrong = dataclasses.replace(nominal, flexion=nominal.flexion[:3])
    with pytest.raises(LigError) as err:
        K.run_study(FLEX.size, squats={"balanced": wrong})
    assert str(err.value) == ("knee-tka: squats: 'balanced' must be the nominal squat of a "
                              "variant in ['balanced', 'lax'] over flexion_grid(6)")


def test_reproduce_writes_tables_figures_report(study, tmp_path):
    # What `ligsim reproduce knee-tka` wires together, on fewer frames.
    from ligsim.plot.knee_tka import figures
    from ligsim.report.knee_tka import markdown
    from ligsim.report.study import write_study
    from ligsim.studies.knee_tka_outputs import from_run

    result = from_run(study)
    summary = write_study(result, tmp_path, report=markdown(result), figures=figures(result))
    for name in ("summary.json", "report.md", "tables/squat.csv", "tables/sensitivity.csv",
                 "tables/table3_ligaments.csv", "tables/table5_stiffness.csv",
                 "tables/compare_table6.csv", "tables/compare_table5.csv",
                 "tables/compare_table1.csv", "tables/compare_headline.csv",
                 "tables/passive_flexion.csv", "tables/diagnosis_moment_shares.csv",
                 "tables/diagnosis_strain_vs_stiffness.csv",
                 "figures/figure2_kinematics.png", "figures/figure3_sensitivity.png",
                 "figures/heat_map_balanced.png"):
        assert (tmp_path / name).is_file(), name
    sens = pd.read_csv(tmp_path / "tables/sensitivity.csv")
    assert list(sens.columns) == ["variant", "perturbation", "dof", "mean", "sd", "unit"]
    assert "implant IE +3.2 deg" in set(sens.perturbation)
    report = (tmp_path / "report.md").read_text()
    assert "generic" in report and "## Table 6 side by side" in report
    assert summary["balanced"]["k_for_us_error_N"]


# ── issue 14: strain sensitivity, Tables 1, 5, 6 side by side ──────────────────

#: Seed 001 Table 5: the US strain error (±0.27 % MCL) is reached by a ±10 % change of
#: k_MCL; issue 14 asks that a 10 % change move a collateral's squat-mean strain by at
#: least 0.05 % (absolute strain 5e-4).
MIN_STRAIN_PER_10PCT = 5e-4


@pytest.mark.xfail(strict=True, reason=(
    "NOT reproduced (issue 14 diagnosis): with Table 3 k (N per unit strain) the "
    "contact-loaded implant fixes the collaterals' lengths; +10 % k moves the squat-mean "
    "strain by ~0.004 % (MCL) and ~0.01 % (LCL)"))
@pytest.mark.parametrize("ligament", ["MCL", "LCL"])
def test_collateral_strain_moves_with_its_stiffness(nominal, ligament):
    from ligsim.studies.knee_tka_diagnosis import strain_response

    resp = strain_response(nominal)
    d = resp[resp.ligament == ligament].d_strain_10pct.mean()
    assert abs(d) >= MIN_STRAIN_PER_10PCT


def test_strain_response_is_the_implicit_derivative(models, nominal):
    # d(strain) for +10 % k from the implicit derivatives equals a central difference.
    from ligsim.studies.knee_tka_diagnosis import strain_response

    m, x0 = models["balanced"], K._solution(nominal)
    k0 = K.ligament_stiffness(m, "LCL")
    pair = [K.squat(m, FLEX, theta=K._k_theta(nominal.params, "LCL", k0 * (1 + s * 0.01), m),
                    x0=x0).ligament_strain("LCL") for s in (1, -1)]
    fd = (pair[0] - pair[1]) / 0.02 * 0.1
    resp = strain_response(nominal)
    auto = resp[resp.ligament == "LCL"].d_strain_10pct.to_numpy()
    np.testing.assert_allclose(auto, fd, rtol=2e-3, atol=1e-9)


def test_moment_shares_are_tension_times_moment_arm(models, nominal):
    # The collateral groups' generalized forces are f_e * (-dL/dq) summed over bundles.
    from ligsim.model.kinematics import moment_arms
    from ligsim.studies.knee_tka_diagnosis import moment_shares

    m = models["balanced"]
    s = m.structure
    shares = moment_shares(nominal)
    arms = np.asarray(moment_arms(s, _params(m), jnp.asarray(nominal.out["q"][2])))
    idx = [s.element_names.index(b) for b in K.LIGAMENTS["MCL"]]
    col = s.coordinate_names.index("knee_valgus")
    expect = float(nominal.out["force"][2, idx] @ arms[idx, col])
    got = shares[(shares.flexion_deg == FLEX[2]) & (shares.group == "MCL")
                 & (shares.dof == "VV")].moment_Nm.iloc[0]
    assert got == pytest.approx(expect, rel=1e-9, abs=1e-12)


@pytest.mark.xfail(strict=True, reason=(
    "NOT reproduced (issue 14): with the baseplate turning about the inlay's centre (the "
    "rule of session 12) ligsim's dML for +3.2 deg is +0.53 mm (16-frame squat) against the "
    "paper's -0.70 mm: the paper's size, the opposite sign. The paper states neither its "
    "pivot nor its ML direction; ligsim keeps Grood-Suntay's tibia-relative-to-femur, "
    "medial positive"))
def test_implant_rotation_ml_sign_matches_paper(nominal):
    # Seed 001 Table 6: implant IE +3.2 deg gives dML = nominal - perturbed = -0.70 mm
    # (specimen 1) and -0.61 mm (specimen 2). From the implicit derivative.
    col = [p.name for p in nominal.params].index("implant_rotation")
    ch = nominal.model.structure.measure_channels.index("knee.medial")
    d_ml = -(nominal.jac["measure"][:, ch, col]).mean() * np.radians(3.2) * 1e3
    assert d_ml < 0


def test_every_table6_cell_is_computed_with_a_computed_verdict(study):
    from ligsim.studies.knee_tka_compare import PAPER_TABLE6, verdict_table6

    side = study["compare"]["table6"]
    assert len(side) == len(PAPER_TABLE6) * 5 == 50
    assert side.ligsim_mean.notna().all() and (side.verdict != "missing").all()
    for r in side.itertuples():
        assert r.verdict == verdict_table6(r.ligsim_mean, r.paper_mean, r.paper_sd)
    head = study["compare"]["headline"]
    assert len(head) == 10 and set(head.dof) == {"VV", "IE", "AP", "ML", "IS"}


@pytest.mark.parametrize(("model", "paper", "sd", "verdict"), [
    (0.30, 0.26, 0.22, "matches"), (-0.03, -0.03, 0.0, "matches"),
    (1.00, 0.50, 0.10, "same kind and size"), (0.01, -0.015, 0.0, "same kind and size"),
    (-0.50, 0.50, 0.10, "differs"), (2.00, 0.50, 0.10, "differs"),
])
def test_table6_verdict_rule(model, paper, sd, verdict):
    from ligsim.studies.knee_tka_compare import verdict_table6

    assert verdict_table6(model, paper, sd) == verdict


def test_table6_side_by_side_flags_missing_cells():
    from ligsim.studies.knee_tka_compare import table6_side_by_side

    one = pd.DataFrame([{"variant": "balanced", "perturbation": "implant IE +3.2 deg",
                         "dof": d, "mean": 0.0, "sd": 0.0} for d in ("VV", "IE", "AP", "ML",
                                                                     "IS")])
    side = table6_side_by_side(one)
    assert (side.verdict != "missing").sum() == 5
    assert (side.verdict == "missing").sum() == 45


#: Stated tolerance of the passive laxity (issue 14, fixed before the model was run): the
#: paper's manual loads are unknown, so a rotation range within a factor 2 of Table 1.
LAXITY_FACTOR = 2.0


def _known_miss(variant, dof, why):
    return pytest.param(variant, dof, marks=pytest.mark.xfail(strict=True, reason=why))


@pytest.mark.parametrize(("variant", "dof"), [
    _known_miss("balanced", "VV", "NOT computed (issue 14, session 5): the valgus case does "
                "not converge, so S1's VV range (5.23 vs 5.15 deg) lacks it"),
    _known_miss("balanced", "IE", "NOT reproduced (issue 14, session 5): S1 IE 27.92 vs 8.37 "
                "deg (3.3x): +/-1 N*m turns this knee 5-12 deg each way"),
    ("lax", "VV"),
    _known_miss("lax", "IE", "NOT computed (issue 14, session 5): the external and internal "
                "cases do not converge, so S2's IE range (13.87 vs 21.00 deg) lacks them")])
def test_passive_laxity_within_tolerance_of_table1(study, variant, dof):
    from ligsim.studies.knee_tka_compare import PAPER_TABLE1

    assert dof not in study["laxity_missing"][variant], study["laxity_missing"][variant]
    got, paper = study["laxity"][variant][dof], PAPER_TABLE1[variant][dof]
    assert 1 / LAXITY_FACTOR <= got / paper <= LAXITY_FACTOR


def test_passive_protocol_covers_0_to_110_deg_free_except_flexion(study):
    p = study["passive"]["balanced"]
    assert p.flexion_deg.min() == 0.0 and p.flexion_deg.max() == pytest.approx(110.0)
    # every load case of the protocol is either solved or named with the solver's message
    assert set(p.manual) | set(p.attrs["failed"]) == {"neutral", "valgus", "varus",
                                                       "external", "internal"}
    p = p[p.manual == "neutral"]
    # Full extension is the seated reference pose: under small loads the free DOFs stay
    # within a fraction of a degree / mm of it.
    first = p.iloc[0]
    assert abs(first.vv_deg) < 0.5 and abs(first.ie_deg) < 0.5
    assert abs(first.ap_mm) < 0.5 and abs(first.is_mm) < 0.5


def _stalls(variant, case):
    return pytest.param(variant, case, marks=pytest.mark.xfail(strict=True, reason=(
        f"NOT computed (issue 14, session 5): {variant} {case} does not converge, at once "
        "or ramped, even with the natural monotonicity test; session 13: the branch ends in "
        "a fold made by a condyle arc's clip blend (scripts/knee_tka_passive_stall.py); "
        "session 14: the arcs as one exact solid (clip: cap) stall the neutral case too "
        "(scripts/knee_tka_clip_cap.py)")))


@pytest.mark.parametrize(("variant", "case"), [
    _stalls("balanced", "valgus"), ("balanced", "varus"), ("balanced", "external"),
    ("balanced", "internal"), ("lax", "valgus"), ("lax", "varus"), _stalls("lax", "external"),
    _stalls("lax", "internal")])
def test_manual_moment_turns_the_knee_its_way(study, variant, case):
    # A valgus (external) moment on the tibia rotates it into valgus (external rotation) at
    # every angle of the passive range, relative to the neutral case (the loads' signs:
    # valgus and external positive, as the kinematics).
    column, sign = {"valgus": ("vv_deg", 1), "varus": ("vv_deg", -1),
                    "external": ("ie_deg", 1), "internal": ("ie_deg", -1)}[case]
    p = study["passive"][variant]
    assert case not in p.attrs["failed"], p.attrs["failed"][case]
    moved = p[p.manual == case][column].to_numpy() - p[p.manual == "neutral"][
        column].to_numpy()
    assert np.all(sign * moved > 0), moved


def test_laxity_of_a_dof_lacking_its_manual_case_is_incomplete():
    from ligsim.studies.knee_tka_compare import table1_side_by_side

    passive = pd.DataFrame({"manual": ["neutral"], "vv_deg": [0.0]})
    passive.attrs["failed"] = {"valgus": "stalled", "external": "stalled",
                               "internal": "stalled"}
    missing = K.laxity_missing(passive)
    assert missing == {"VV": ["valgus"], "IE": ["external", "internal"]}
    ranges = {"VV": 5.15, "IE": 8.37, "AP": 30.24, "ML": 3.6, "IS": 21.41}
    t = table1_side_by_side({"balanced": ranges}, {"balanced": missing}).set_index("dof")
    assert t.verdict["VV"] == "incomplete (valgus not computed)"
    assert t.verdict["IE"] == "incomplete (external, internal not computed)"
    assert t.verdict["AP"] == "matches"


def test_lax_lcl_is_slack_from_its_geometry(models, study):
    # Specimen 2's LCL: Table 3's eps_r = 0.08 (not a forced one), slack over the squat.
    m = models["lax"]
    i = m.structure.element_names.index("LCL")
    assert float(m.params["element_reference_strain"][i]) == 0.08
    assert np.all(study["squats"]["lax"].ligament_force("LCL") == 0.0)


# ── issue 14 item 4: the drawer against Markolf et al. 1984 ────────────────────

def test_drawer_rig_holds_the_tibia_by_the_knee_alone(models):
    from ligsim.studies.knee_tka_drawer import drawer_rig

    rig = drawer_rig(models["balanced"])
    s = rig.structure
    assert "hip_flexion" not in [s.coordinate_names[i] for i in s.free]
    assert not s.bushing_names
    assert not [c for c in s.measure_channels if c.startswith("ankle_ap")]
    load = rig.spec.loads["drawer"]
    assert (load.body, load.frame, tuple(load.direction), load.value) == (
        "tibia", "body", (1.0, 0.0, 0.0), 0.0)
    # Everything else is the bundled knee's.
    assert s.element_names == models["balanced"].structure.element_names


@pytest.mark.parametrize(("laxity", "bound", "verdict"), [
    (7.0, 7.0, "matches"), (12.0, 12.0, "same kind and size"), (20.0, 20.0, "differs"),
    (float("nan"), 16.0, "differs (lower bound)"), (float("nan"), 15.0, "not computed")])
def test_drawer_verdict_rule(laxity, bound, verdict):
    from ligsim.studies.knee_tka_drawer import _verdict

    assert _verdict(laxity, bound, 7.95) == verdict


def test_drawer_moves_the_tibia_its_way_at_every_markolf_angle(study):
    # An anterior force on the tibia moves it anterior of its neutral pose, a posterior one
    # posterior; the comparison names every angle of the source, with computed verdicts.
    from ligsim.studies.knee_tka_drawer import _verdict, markolf_laxity

    side = study["compare"]["markolf1984"]
    assert len(side) == 2 * len(markolf_laxity())
    reached = side[(side.anterior_N > 0) & (side.posterior_N < 0)]
    assert len(reached) == len(side)
    assert (reached.anterior_mm > reached.ap_neutral_mm).all()
    assert (reached.posterior_mm < reached.ap_neutral_mm).all()
    for r in side.itertuples():
        assert r.verdict == _verdict(r.laxity_mm, r.bound_mm, r.markolf_mm)


def _drawer_miss(variant, flexion, why):
    return pytest.param(variant, flexion, marks=pytest.mark.xfail(strict=True, reason=(
        f"NOT reproduced (issue 14, session 14): {why}")))


@pytest.mark.parametrize(("variant", "flexion"), [
    _drawer_miss("balanced", 0.0, "the anterior drawer stops at 59 N (7.06 mm range to "
                 "there, against 7.95 mm at +/-200 N)"),
    _drawer_miss("balanced", 20.0, "the drawer stops at 37.5 N anterior and 1.25 N posterior"),
    _drawer_miss("balanced", 90.0, "37.5 mm between +/-200 N, 5.1x the native knee's 7.35 mm"),
    _drawer_miss("lax", 0.0, "the anterior drawer stops at 27 N"),
    _drawer_miss("lax", 20.0, "the drawer stops at 33 N anterior and 1.25 N posterior"),
    _drawer_miss("lax", 90.0, "the posterior drawer stops at 69 N, with already 22.1 mm "
                 "(3.0x) of range")])
def test_drawer_laxity_within_tolerance_of_markolf(study, variant, flexion):
    from ligsim.studies.knee_tka_drawer import LAXITY_FACTOR

    side = study["compare"]["markolf1984"].set_index(["variant", "flexion_deg"])
    row = side.loc[(variant, flexion)]
    assert np.isfinite(row.laxity_mm), row.to_dict()
    assert 1 / LAXITY_FACTOR <= row.ratio <= LAXITY_FACTOR
