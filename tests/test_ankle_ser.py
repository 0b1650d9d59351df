"""Ankle SER study (seed 000, issue 4): model, protocol, stages, identification, rupture.

One compiled solver is shared by every test (stages zero removed ligaments' stiffness, so
the structure never changes); the persistent JAX cache makes reruns fast.
"""

from __future__ import annotations

import itertools

import jax.numpy as jnp
import numpy as np
import pandas as pd
import pytest

import ligsim
from ligsim.model.evaluate import evaluate_poses
from ligsim.studies import ankle_ser as a
from ligsim.studies.ankle_ser_outputs import qualitative_checks
from ligsim.studies.ankle_ser_validation import agreement

LIMITED = {"external_rotation": 40.0, "internal_rotation": 40.0, "valgus": 25.0}


@pytest.fixture(scope="module")
def model():
    return a.load()


@pytest.fixture(scope="module")
def stages(model):
    return a.stage_definitions(custom={"all_cut": model.element_names})


@pytest.fixture(scope="module")
def results(model, stages):
    return a.run_stages(model, stages)


@pytest.fixture(scope="module")
def table(results):
    return a.outcomes(results)


def test_neutral_lengths_match_targets(model):
    meta = model.spec.metadata["ligament_strength"]["base_stiffness"]
    out = evaluate_poses(model, np.asarray(model.params["coordinate_value"])[None])
    for name, length in zip(model.element_names, out["length"].values[0], strict=True):
        assert length * 1e3 == pytest.approx(meta[name]["target_length_mm"], abs=0.05)
    # slack length from the 2 % reference strain at the neutral pose
    strain = np.asarray(model.params["element_reference_strain"])
    np.testing.assert_allclose(out["slack_length"].values, out["length"].values[0] / (1 + strain))


def test_stiffness_scales_by_length_from_atfl(model):
    meta = model.spec.metadata["ligament_strength"]
    c = meta["coefficient"]
    base = meta["base_stiffness"]
    l_atfl = base["ATFL"]["target_length_mm"]
    k_atfl = base["ATFL"]["k_N_per_mm_unit_coefficient"]
    for i, name in enumerate(model.element_names):
        k_mm = k_atfl * l_atfl / base[name]["target_length_mm"]  # A_i = A_ATFL
        assert base[name]["k_N_per_mm_unit_coefficient"] == pytest.approx(k_mm)
        # Blankevoort stiffness (N per strain) = c * k_i * L_i
        assert model.params["law_stiffness"][i] == pytest.approx(
            c * k_mm * base[name]["target_length_mm"])


def test_stage_definitions(model):
    st = a.stage_definitions()
    assert st["uninjured"] == ()
    assert set(st["SER2"]) == {"ATiFL"}
    assert set(st["SER4a"]) - set(st["SER2"]) == {"TNL", "TSL", "TCL", "sPTTL", "dATTL"}
    assert set(st["SER4b"]) - set(st["SER4a"]) == {"dPTTL"}
    assert "dPTTL" not in st["SER4a"] and "PTiFL" not in st["SER4a"]
    with_ptifl = a.stage_definitions(ptifl_at_ser4a=True)
    assert "PTiFL" in with_ptifl["SER4a"] and "PTiFL" in with_ptifl["SER4b"]
    assert a.stage_definitions(custom={"lateral": ["ATFL"]})["lateral"] == ("ATFL",)
    removed = a.stage_model(model, st["SER4b"], method="remove")
    assert set(model.element_names) - set(removed.element_names) == set(st["SER4b"])
    zeroed = a.stage_model(model, st["SER4b"])
    k = dict(zip(model.element_names, zeroed.params["law_stiffness"], strict=True))
    assert all((k[n] == 0) == (n in st["SER4b"]) for n in model.element_names)


def test_protocol_positions_switch():
    exp = a.protocol_spec()["conditions"]["position"]
    ident = a.protocol_spec("identification")["conditions"]["position"]
    assert exp["dorsiflexion"]["prescribed"]["flexion"] == 10.0
    assert exp["plantarflexion"]["prescribed"]["flexion"] == -20.0
    assert ident["dorsiflexion"]["prescribed"]["flexion"] == 20.0
    assert ident["plantarflexion"]["prescribed"]["flexion"] == -10.0


def test_protocol_runs_48_conditions_and_limits_end_curves(results, table):
    paper = table[table.stage.isin(a.STAGES)]
    assert len(paper) == 48
    assert paper.groupby(["stage", "position", "test"]).ngroups == 48
    for ds in results.values():
        assert (ds["status"].values == 0).all()
    hit = 0
    for stage, ds in results.items():
        for test, lim in LIMITED.items():
            ch, *_ = a.MEASURES[test]
            _, frames = a._frames(ds, test)
            m = np.rad2deg(np.abs(ds["measure"].sel(channel=ch).values[:, frames]))
            load = np.abs(ds["load_value"].sel(load=a.MEASURES[test][4]).values[:, frames[-1]])
            # The limit is met to what the 1e-6 N*m equilibrium tolerance resolves on the
            # softest mode (~1e-6 rad), not beyond.
            assert (m <= lim + 1e-4).all()
            at_limit = np.isclose(m[:, -1], lim, atol=1e-5)
            at_load = np.isclose(load, 2.0, atol=1e-9)
            assert (at_limit | at_load).all(), (stage, test)
            hit += int(at_limit.sum())
    assert hit > 0  # the all_cut stage reaches the 25 deg valgus limit


def test_qualitative_findings_report_a_verdict_per_finding(table, results):
    # the findings are results, not pass/fail gates: each gets a verdict by the margin rule
    checks = qualitative_checks(table[table.stage.isin(a.STAGES)], a.tensions(results))
    assert set(checks) == {"dpttl_unchanged_ser2", "dpttl_increase_ser4a", "rotation_rises",
                           "mcs_rises"}
    assert checks["rotation_rises"]["n_tests"] == 9 and checks["mcs_rises"]["n_tests"] == 3
    assert checks["dpttl_unchanged_ser2"]["n_tests"] == 12
    for c in checks.values():
        assert 0 <= c["n_reproduced"] <= c["n_tests"]


def _rotation_xyz(angles):
    """Body-fixed X-Y-Z rotation matrix (R = Rx Ry Rz)."""
    out = np.eye(3)
    for axis, t in zip(range(3), angles, strict=True):
        c, s = np.cos(t), np.sin(t)
        r = np.eye(3)
        i, j = [k for k in range(3) if k != axis]
        r[i, i], r[i, j], r[j, i], r[j, j] = c, -s, s, c
        out = out @ r
    return out


def test_robot_interface_deflects_by_load_over_stiffness(model, results):
    # The tool body is massless: its interface transmits the robot wrench exactly, so the
    # interface deflection is t = R(theta) f / k_t and theta = m / k_r (first order in theta).
    spec = model.spec
    j = spec.joints[a.INTERFACE_JOINT].coordinates
    kt = j["robot_tx"].stiffness.stiffness * 1e3  # N/mm -> N/m
    kr = j["robot_rx"].stiffness.stiffness  # N*m/rad
    names = list(model.structure.coordinate_names)
    ds = results["uninjured"]
    loads = spec.loads
    tcp = np.asarray(loads["lateral_force"].point) * 1e-3
    for test in a.TESTS:
        _, frames = a._frames(ds, test)
        for i in range(ds.sizes["position"]):
            q = ds["q"].values[i, frames[-1]]
            lv = dict(zip(ds["load"].values, ds["load_value"].values[i, frames[-1]],
                          strict=True))
            t = q[[names.index(f"robot_t{x}") for x in "xyz"]]
            th = q[[names.index(f"robot_r{x}") for x in "xyz"]]
            f = (lv["axial_preload"] * np.asarray(loads["axial_preload"].direction)
                 + lv["lateral_force"] * np.asarray(loads["lateral_force"].direction))
            m = (np.cross(tcp, lv["lateral_force"] * np.asarray(loads["lateral_force"].direction))
                 + lv["axial_moment"] * np.asarray(loads["axial_moment"].direction)
                 + lv["valgus_moment"] * np.asarray(loads["valgus_moment"].direction))
            np.testing.assert_allclose(t, _rotation_xyz(th) @ f / kt, rtol=1e-6, atol=1e-13)
            np.testing.assert_allclose(th, m / kr, rtol=2e-3, atol=1e-9)


def test_interface_springs_equal_a_bushing(model):
    # the six interface springs are the energy of the seed's 6-DOF bushing between the
    # tibia and robot frames (translations in the tibia frame, XYZ Cardan angles)
    doc = model.spec.model_dump(mode="json", exclude_defaults=True)
    coords = doc["joints"][a.INTERFACE_JOINT]["coordinates"]
    kt = coords["robot_tx"]["stiffness"]["stiffness"]
    kr = coords["robot_rx"]["stiffness"]["stiffness"]
    for c in coords.values():
        c.pop("stiffness")
    doc["bushings"] = {"interface": {"body_a": "tibia", "body_b": "robot",
                                     "translational_stiffness": [kt] * 3,
                                     "rotational_stiffness": [kr] * 3}}
    bushed = type(model).from_spec(doc, source="test: bushing form")
    rng = np.random.default_rng(1)
    q = np.tile(np.asarray(model.params["coordinate_value"]), (4, 1))
    names = list(model.structure.coordinate_names)
    idx = [names.index(f"robot_{k}{x}") for k in "tr" for x in "xyz"]
    q[:, idx] = rng.normal(0, 1, (4, 6)) * np.r_[[1e-4] * 3, [0.05] * 3]
    loads = {"axial_preload": 45.0, "lateral_force": 30.0}
    g1 = evaluate_poses(model, q, loads=loads)["generalized_force"].values
    g2 = evaluate_poses(bushed, q, loads=loads)["generalized_force"].values
    np.testing.assert_allclose(g1, g2, rtol=1e-9, atol=1e-9)


def _noise_free(model, factors):
    names = a.identification_parameters(model)
    truth = a.parameter_values(model, names)
    for n, f in factors.items():
        truth[names.index(n)] *= f
    ev = a.EndOfRamp(model)
    y, status = ev(a.build_params(model, names, truth))
    assert int(status) == 0
    rows = [{"specimen": "noise-free", "stage": "uninjured", "position": p, "test": t,
             "measure": a.MEASURES[t][0], "value": float(v), "unit": u}
            for (t, p), v, u in zip(ev.labels, np.asarray(y), ev.units, strict=True)]
    return pd.DataFrame(rows), dict(zip(names, truth, strict=True))


def test_implicit_gradient_matches_finite_differences(model):
    # The Jacobian the identification uses (a._value_jacobian), in the optimiser's log
    # variable of the strength coefficient: d/dlog v = v d/dv, central step 1e-5 in log v.
    names = a.identification_parameters(model)
    ev = a.EndOfRamp(model)
    values = np.asarray(a.parameter_values(model, names), float)
    jac = np.asarray(a._value_jacobian(ev, model, names)(jnp.asarray(values))[0])
    i = names.index(a.STRENGTH)
    assert not names[i].endswith("reference_strain")   # log-scaled (a.to_internal)
    f = lambda v: np.asarray(ev(a.build_params(model, names, jnp.asarray(v)))[0])  # noqa: E731
    h = 1e-5
    up, down = values.copy(), values.copy()
    up[i], down[i] = values[i] * np.exp(h), values[i] * np.exp(-h)
    fd = (f(up) - f(down)) / (2 * h)
    np.testing.assert_allclose(jac[:, i] * values[i], fd, rtol=1e-4, atol=1e-8)


def test_identification_recovers_generating_parameters(model, tmp_path):
    data, truth = _noise_free(model, a.RECOVERY_FACTORS)
    res = a.identify(model, data, free=list(a.RECOVERY_FACTORS), prior_weight=0.0,
                     ftol=1e-14)
    got = dict(zip(res.names, res.values, strict=True))
    for n in a.RECOVERY_FACTORS:
        assert got[n] == pytest.approx(truth[n], rel=1e-4), n
    assert res.rmse < 1e-6 < res.rmse_initial
    assert min(res.resolution.values()) > 0.99  # all three determined by the data
    # identify -> save -> load: identical equilibria, its own hash, and replace() keeps
    # the identified values (issue 12: one source of truth).
    fitted = a.with_values(model, res.names, res.values)
    loaded = ligsim.load_model(ligsim.save_model(fitted, tmp_path / "identified.yaml"))
    assert loaded.hash == fitted.hash != model.hash
    ev = a.EndOfRamp(model)
    direct = ev(a.build_params(model, res.names, res.values))[0]
    reloaded = ev({k: jnp.asarray(v) for k, v in loaded.params.items()})[0]
    np.testing.assert_array_equal(np.asarray(direct), np.asarray(reloaded))
    kept = loaded.replace({"metadata.reading_rule": "changed"})
    np.testing.assert_array_equal(a.parameter_values(kept, res.names), res.values)


def test_tables_have_the_paper_layout(results):
    data = a.load_data()
    assert list(data.columns[:7]) == ["specimen", "stage", "position", "test", "measure",
                                      "value", "unit"]
    paper = {k: v for k, v in results.items() if k in a.STAGES}
    out = a.outcomes(paper, data)
    assert list(out.columns) == ["stage", "position", "test", "measure", "model", "data",
                                 "unit"]
    assert out["data"].notna().all()
    val = agreement(out)
    pear = val[val.metric == "pearson_r"]
    assert len(pear) == 12 and set(pear.test) == set(a.TESTS)
    assert set(pear[pear.position == "plantarflexion"].split) == {"held-out test"}
    rm = val[val.metric == "rmse"]
    assert set(rm.split) == {"training", "held-out test", "held-out stage"}
    assert len(rm[rm.split == "training"]) == 4  # uninjured x 4 tests
    ten = a.tensions(paper)
    assert list(ten.columns) == ["stage", "position", "test", "ligament", "tension_N"]
    assert "ATiFL" not in set(ten[ten.stage == "SER2"].ligament)
    assert {"dPTTL"} <= set(ten[ten.stage == "SER4a"].ligament)


def test_progressive_rupture_follows_its_protocol(model):
    from ligsim.studies import ankle_ser_rupture as R

    # session 3's single failure strain, which ruptures ligaments in this model: the protocol's
    # mechanics (the bundled strains rupture none before the angle limit, see the report)
    res = a.progressive_rupture(model, failure_strain=0.12, sensitivity=False)
    order = [o["ligament"] for o in res["order"]]
    assert order and len(order) == len(set(order))
    # the margin table: a ruptured ligament peaked at or past its failure strain, an intact one
    # below it; closest to failing first
    margin = res["tables"]["rupture_strain_margin"]
    assert set(margin.ligament) == set(model.element_names)
    ratio = dict(zip(margin.ligament, margin.ratio, strict=True))
    assert all(ratio[n] >= 1.0 - 1e-6 for n in order)
    assert all(ratio[n] < 1.0 for n in res["intact"])
    assert list(margin.ratio) == sorted(margin.ratio, reverse=True)
    assert set(margin.tag) == {"given"}
    # each fails at its failure strain (bisection on the load), or beyond it in a cascade
    # at the load of the previous rupture
    assert not res["order"][0]["cascade"]
    for prev, o in zip([None, *res["order"]], res["order"], strict=False):
        if o["cascade"]:
            assert o["strain"] > o["failure_strain"] and o["load"] == pytest.approx(prev["load"])
        else:
            assert o["strain"] == pytest.approx(o["failure_strain"], rel=1e-6)
    assert set(order).isdisjoint(res["intact"])
    # the ramp rule: torque up to the published mean + 2 SD, stopped past the published
    # failure angle's mean + 2 SD; no rupture is recorded beyond that angle
    tq = R.published_value("external_rotation_failure_torque")
    ang = R.published_value("external_rotation_failure_angle")
    limit = ang["value"] + 2 * ang["sd"]
    assert all(o["er_deg"] <= limit for o in res["order"])
    assert all(o["axial_moment_Nm"] <= tq["value"] + 2 * tq["sd"] + 1e-9 for o in res["order"])
    end = res["ramp_end"]
    assert end["reason"] in {"angle limit", "equilibrium branch jump", "equilibrium lost",
                             "torque reached"}
    if end["reason"] == "angle limit":
        assert abs(end["er_deg"]) > limit
    ers = [o["er_deg"] for o in res["order"]]  # no fall: the guard against a branch jump
    assert all(b >= a - R.BRANCH_JUMP_DEG for a, b in itertools.pairwise(ers))
    assert res["lauge_hansen"]["matches"] is R.lauge_hansen_comparison(order)["matches"]


def test_quadratic_fdk_recipe(model):
    quad = a.quadratic_fdk(model, ratio=2.0)
    for jn, joint in model.spec.joints.items():
        for cn, c in joint.coordinates.items():
            if c.stiffness is None:
                continue
            q = quad.spec.joints[jn].coordinates[cn].stiffness
            if jn == a.INTERFACE_JOINT:  # the robot clamp is no FDK joint
                assert q == c.stiffness
                continue
            d_ref = 0.1 if c.type == "rotation" else 1.0  # rad, mm (file units)
            assert q.law == "quadratic" and q.stiffness == c.stiffness.stiffness
            # the quadratic term equals twice the linear one at d_ref
            assert q.quadratic * d_ref**2 == pytest.approx(2.0 * c.stiffness.stiffness * d_ref)
