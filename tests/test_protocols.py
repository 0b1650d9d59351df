"""Protocols: continuation, load-to-limit, condition grids, actuators, transforms, CLI run."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pandas as pd
import pytest

import ligsim
import ligsim.protocols
from ligsim.cli import main
from ligsim.io.yaml_protocol import load_protocol
from ligsim.protocols import run_protocol
from ligsim.transforms import remove_elements, scale_stiffness

K_SPRING = 2.0  # N*m/rad
LEVER = 0.05  # m, moment arm of the actuator


def _hinge(k_spring: float = K_SPRING, mode: str = "free") -> dict:
    """A hinge about z with a linear torsional spring, a moment load and an actuator."""
    return {
        "name": "hinge",
        "units": {"length": "m", "angle": "rad"},
        "bodies": ["arm"],
        "joints": {"pin": {"parent": "ground", "child": "arm", "coordinates": {
            "theta": {"type": "rotation", "axis": "z", "mode": mode,
                      "stiffness": {"law": "linear", "stiffness": k_spring}}}}},
        "elements": {"act": {"kind": "muscle", "law": {"type": "ConstantForce", "force": 0.0},
                             "path": [{"body": "ground", "position": [LEVER, -1.0, 0.0]},
                                      {"body": "arm", "position": [LEVER, 0.0, 0.0]}]}},
        "loads": {"torque": {"kind": "moment", "body": "arm", "direction": [0, 0, 1]}},
    }


@pytest.fixture(scope="module")
def hinge() -> ligsim.Model:
    return ligsim.Model.from_spec(_hinge(), source="hinge")


def test_linear_ramp_follows_closed_form(hinge):
    protocol = {"name": "ramp", "steps": [{"name": "load", "loads": {"torque": 1.0},
                                          "increments": 4}]}
    ds = run_protocol(hinge, protocol)
    expected = np.array([0.25, 0.5, 0.75, 1.0]) / K_SPRING
    np.testing.assert_allclose(ds["q"].sel(coordinate="theta"), expected, rtol=1e-9)
    assert list(ds["step"].values) == ["load"] * 4
    assert ds.attrs["model_hash"] == hinge.hash


def test_limit_stops_the_ramp_exactly_where_the_angle_reaches_it(hinge):
    # 2 N*m would turn the hinge 1 rad; the 30 deg limit comes first.
    protocol = {"name": "limit", "units": {"angle": "deg"}, "steps": [
        {"name": "ramp", "loads": {"torque": 2.0}, "increments": 10,
         "limit": {"channel": "theta", "max": 30.0}},
        {"name": "after", "loads": {"torque": 0.0}, "increments": 2}]}
    ds = run_protocol(hinge, protocol)
    theta = ds["q"].sel(coordinate="theta").values
    ramp = ds["step"].values == "ramp"
    assert np.max(np.abs(theta[ramp])) == pytest.approx(math.radians(30.0), abs=1e-8)
    torque = ds["load_value"].sel(load="torque").values
    assert torque[ramp].max() == pytest.approx(K_SPRING * math.radians(30.0), rel=1e-7)
    stopped = np.flatnonzero(~ds["active"].values)
    assert stopped.size and np.all(ds["step"].values[stopped] == "ramp")
    # The next step ramps down from where the limit stopped, not from 2 N*m.
    assert torque[~ramp][0] == pytest.approx(torque[ramp].max() / 2, rel=1e-7)


def test_condition_grid_is_solved_as_one_batch(hinge):
    stiff = ligsim.Model.from_spec(_hinge(k_spring=4.0))
    protocol = {"name": "grid", "conditions": {"level": {
        "small": {"loads": {"torque": 0.5}}, "large": {"loads": {"torque": 1.5}}}},
        "steps": [{"name": "hold", "increments": 1}]}
    for model, k in ((hinge, K_SPRING), (stiff, 4.0)):
        ds = run_protocol(model, protocol)
        theta = ds["q"].sel(coordinate="theta", frame=0)
        np.testing.assert_allclose(theta.sel(level=["small", "large"]), [0.5 / k, 1.5 / k])


def test_condition_parameters_vary_the_model_within_one_batch(hinge):
    # theta = T / k per condition; the spring stiffness is a per-condition parameter.
    path = "joints.pin.coordinates.theta.stiffness.stiffness"
    protocol = {"name": "stiffness", "conditions": {
        "spring": {"soft": {"parameters": {path: 1.0}}, "nominal": {},
                   "stiff": {"parameters": {path: 8.0}}},
        "level": {"small": {"loads": {"torque": 0.5}}, "large": {"loads": {"torque": 1.5}}}},
        "steps": [{"name": "hold", "increments": 1}]}
    theta = run_protocol(hinge, protocol)["q"].sel(coordinate="theta", frame=0)
    for name, k in (("soft", 1.0), ("nominal", K_SPRING), ("stiff", 8.0)):
        np.testing.assert_allclose(theta.sel(spring=name), [0.5 / k, 1.5 / k], rtol=1e-9)


def test_condition_parameters_are_checked(hinge):
    base = {"name": "p", "steps": [{"name": "s"}]}
    unknown = {**base, "conditions": {"c": {"a": {"parameters": {"elements.nope.law.force": 1}}}}}
    with pytest.raises(ligsim.ProtocolError, match=re.escape(
            "protocol p: conditions: parameters.elements.nope.law.force: must be a numeric "
            "parameter of model hinge; got 'elements.nope.law.force'")):
        run_protocol(hinge, unknown)
    path = "elements.act.law.force"
    clash = {**base, "conditions": {"x": {"a": {"parameters": {path: 1.0}}},
                                    "y": {"b": {"parameters": {path: 2.0}}}}}
    with pytest.raises(ligsim.ProtocolError, match=re.escape(
            f"protocol p: conditions.y.b.parameters.{path}: set to different values by two "
            "axes; got 1.0 and 2.0")):
        run_protocol(hinge, clash)


def test_actuator_tension_holds_the_prescribed_coordinate():
    model = ligsim.Model.from_spec(_hinge(mode="prescribed"))
    eq = ligsim.solve_equilibrium(model, prescribed={"theta": [0.0, 0.3]}, loads={"torque": 1.0},
                                  actuators={"act": "theta"})
    # At theta = 0 the actuator pulls along -y at x = LEVER: its moment is -LEVER * T.
    assert eq.actuator_force.values[0, 0] == pytest.approx(1.0 / LEVER, rel=1e-8)
    np.testing.assert_allclose(eq.reaction, 0.0, atol=1e-6)
    free = ligsim.solve_equilibrium(model, prescribed={"theta": 0.0}, loads={"torque": 1.0})
    assert free.reaction.values[0, 0] == pytest.approx(-1.0, rel=1e-9)


def test_condition_axes_cannot_shadow_result_dimensions():
    with pytest.raises(ValueError, match="condition axis names must not be one of"):
        ligsim.protocols.ProtocolSpec.model_validate(
            {"name": "p", "conditions": {"load": {}}, "steps": [{"name": "s"}]})


def test_protocol_names_are_checked(hinge):
    protocol = {"name": "bad", "steps": [{"name": "s", "loads": {"twist": 1.0}}]}
    message = ("protocol bad: steps.0.loads.twist: must name a load of model hinge (torque); "
               "got 'twist'")
    with pytest.raises(ligsim.ProtocolError, match=re.escape(message)):
        run_protocol(hinge, protocol)
    limited = {"name": "bad", "steps": [{"name": "s", "limit": {"channel": "phi", "max": 1}}]}
    with pytest.raises(ligsim.ProtocolError, match=r"limit\.channel: must name a coordinate"):
        run_protocol(hinge, limited)


def test_unconverged_increment_raises_or_is_flagged():
    loose = ligsim.Model.from_spec(_hinge(k_spring=0.0))  # nothing restrains the hinge
    protocol = {"name": "p", "steps": [{"name": "push", "loads": {"torque": 1.0}}]}
    with pytest.raises(ligsim.ConvergenceError, match=re.escape("step 'push', increment 1")):
        run_protocol(loose, protocol)
    ds = run_protocol(loose, protocol, on_fail="flag")
    assert (ds["status"] != 0).all()


def test_transforms_return_new_models(hinge):
    assert remove_elements(hinge, ["act"]).element_names == ()
    assert hinge.element_names == ("act",)
    with pytest.raises(ligsim.ModelError, match="remove_elements: must name line elements"):
        remove_elements(hinge, ["ACL"])
    demo = ligsim.load_model("hinge-demo")
    doubled = scale_stiffness(demo, 2.0)
    assert doubled.si_value("elements.lig.law.stiffness") == 2 * demo.si_value(
        "elements.lig.law.stiffness")
    with pytest.raises(ligsim.ModelError, match=re.escape("scale_stiffness.factor: must be > 0")):
        scale_stiffness(demo, -1.0)


def test_cli_run_writes_tables_and_figure(tmp_path):
    out = tmp_path / "demo"
    assert main(["run", "hinge-demo", "hinge-demo-sweep", "--out", str(out), "--quiet"]) == 0
    table = pd.read_csv(out / "results.csv")
    assert {"q_flexion_deg", "force_lig_N", "load_value_flexion_moment_Nm"} <= set(table)
    assert table["q_flexion_deg"].max() == pytest.approx(15.0, abs=1e-6)  # the 15 deg limit
    summary = json.loads((out / "summary.json").read_text())
    assert summary["all_converged"] and (out / "results.png").stat().st_size > 0
    assert load_protocol("hinge-demo-sweep").name == "hinge-demo-sweep"


def test_limit_with_more_conditions_than_elements(hinge):
    # Regression: selecting per condition once a limit is reached must skip shared outputs.
    protocol = {"name": "grid-limit", "units": {"angle": "deg"},
                "conditions": {"trial": {"a": {}, "b": {}, "c": {}}},
                "steps": [{"name": "ramp", "loads": {"torque": 2.0}, "increments": 4,
                           "limit": {"channel": "theta", "max": 5.0}}]}
    ds = run_protocol(hinge, protocol)
    np.testing.assert_allclose(np.degrees(ds["q"].sel(coordinate="theta")[:, -1]), 5.0,
                               atol=1e-7)
    assert ds.sizes["element"] == 1 and ds.sizes["trial"] == 3


def test_protocol_tolerances_replace_the_default_unless_the_caller_gives_them():
    """A protocol states its tolerances with their rule; an explicit argument wins."""
    from ligsim.protocols.run import _tolerances
    from ligsim.protocols.spec import ProtocolSpec

    steps = [{"name": "load", "loads": {"torque": 1.0}}]
    plain = ProtocolSpec.model_validate({"name": "p", "steps": steps})
    loose = ProtocolSpec.model_validate({"name": "p", "steps": steps, "tolerances": {
        "force": 0.1, "moment": 1e-3, "rule": "mesh contact jumps"}})
    assert _tolerances(plain, None, None) == (1e-6, 1e-6)
    assert _tolerances(loose, None, None) == (0.1, 1e-3)
    assert _tolerances(loose, 1e-4, None) == (1e-4, 1e-3)
    bundled = load_protocol("knee-lenhart2015-passive")
    assert (bundled.tolerances.force, bundled.tolerances.moment) == (0.1, 1e-3)
    with pytest.raises(ValueError, match=r"tolerances\.force"):
        ProtocolSpec.model_validate({"name": "p", "steps": steps, "tolerances": {
            "force": 0.0, "moment": 1e-3, "rule": "r"}})
