"""The closed-form tangent stiffness equals the autodiff Jacobian of the generalized forces.

The model is a two-joint chain built to exercise every term: translations before and after
rotations (and in a child joint), tilted joint frames, a three-point (via point) path
spanning both joints, Blankevoort and linear springs, quadratic coordinate springs, forces
and moments fixed in ground and following the body, and a bushing (autodiff term).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from ligsim import Model
from ligsim.model import statics
from ligsim.model.forces import generalized_forces
from ligsim.model.kinematics import slack_lengths

_K = {"law": "quadratic", "stiffness": 40.0, "quadratic": 300.0, "neutral": 0.01}


def _chain_document(bushing: bool) -> dict:
    coords_1 = {
        "t1": {"type": "translation", "axis": "x", "mode": "free", "stiffness": _K},
        "a1": {"type": "rotation", "axis": "z", "mode": "free", "stiffness": _K},
        "b1": {"type": "rotation", "axis": [0.3, 1.0, 0.2], "mode": "free"},
    }
    coords_2 = {
        "c2": {"type": "rotation", "axis": "x", "mode": "free", "stiffness": _K},
        "t2": {"type": "translation", "axis": "y", "mode": "free", "stiffness": _K},
        "d2": {"type": "rotation", "axis": "y", "mode": "prescribed", "value": 0.2},
    }
    tilt = {"origin": [0.01, 0.2, -0.03], "orientation": [0.1, -0.2, 0.3]}
    doc = {
        "name": "chain", "description": "Two-joint chain for the tangent stiffness test.",
        "units": {"length": "m", "angle": "rad", "force": "N", "moment": "N*m"},
        "bodies": ["thigh", "shank"],
        "joints": {
            "hip": {"parent": "ground", "child": "thigh", "coordinates": coords_1},
            "knee": {"parent": "thigh", "child": "shank", "parent_frame": tilt,
                     "child_frame": {"origin": [0.0, 0.05, 0.01], "orientation": [0, 0.2, 0]},
                     "coordinates": coords_2},
        },
        "elements": {
            "via": {"path": [{"body": "ground", "position": [0.05, -0.02, 0.03]},
                             {"body": "thigh", "position": [0.04, 0.1, 0.02]},
                             {"body": "shank", "position": [-0.02, -0.1, 0.04]}],
                    "law": {"type": "Blankevoort1991", "stiffness": 2000.0}, "slack_length": 0.3},
            "spring": {"path": [{"body": "thigh", "position": [-0.03, 0.0, 0.05]},
                                {"body": "shank", "position": [0.02, -0.15, -0.03]}],
                       "law": {"type": "LinearTensionSpring", "stiffness": 500.0},
                       "slack_length": 0.1},
        },
        "loads": {
            "push": {"kind": "force", "body": "shank", "direction": [0.2, 1.0, -0.4],
                     "point": [0.01, -0.2, 0.02]},
            "follow": {"kind": "force", "body": "shank", "direction": [1.0, 0.0, 0.3],
                       "point": [0.0, -0.1, 0.05], "frame": "body"},
            "twist": {"kind": "moment", "body": "shank", "direction": [0.0, 0.3, 1.0]},
            "turn": {"kind": "moment", "body": "thigh", "direction": [1.0, 0.2, 0.0],
                     "frame": "body"},
        },
    }
    if bushing:
        doc["bushings"] = {"pad": {"body_a": "ground", "body_b": "shank",
                                   "frame_a": {"origin": [0.0, 0.3, 0.0]},
                                   "translational_stiffness": [1e3, 2e3, 3e3],
                                   "rotational_stiffness": [5.0, 6.0, 7.0]}}
    return doc


def _setup(bushing: bool):
    model = Model.from_spec(_chain_document(bushing), source="chain")
    params = {k: jnp.asarray(v) for k, v in model.params.items()}
    return model.structure, params, slack_lengths(model.structure, params)


@pytest.mark.parametrize("bushing", [False, True])
def test_closed_form_stiffness_equals_autodiff_jacobian(bushing):
    structure, params, slack = _setup(bushing)
    closed = jax.jit(statics.forces_and_stiffness, static_argnums=0)
    wrench = jax.jit(statics.generalized_forces, static_argnums=0)
    autodiff = jax.jit(jax.jacfwd(generalized_forces, argnums=2), static_argnums=0)
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = jnp.asarray(rng.normal(0.0, 0.4, len(structure.coordinate_names)))
        loads = jnp.asarray(rng.normal(0.0, 20.0, len(structure.load_names)))
        total, stiffness = closed(structure, params, q, loads, slack)
        reference = autodiff(structure, params, q, loads, slack)
        assert float(jnp.max(jnp.abs(reference))) > 1.0  # every term is exercised
        arms_based = generalized_forces(structure, params, q, loads, slack)
        np.testing.assert_allclose(total, arms_based, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(wrench(structure, params, q, loads, slack), arms_based,
                                   rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(stiffness, reference, rtol=1e-10, atol=1e-10)




def test_element_generalized_forces_are_tension_times_moment_arm():
    from ligsim.model.forces import element_forces
    from ligsim.model.kinematics import element_geometry

    structure, params, slack = _setup(False)
    rng = np.random.default_rng(7)
    for _ in range(3):
        q = jnp.asarray(rng.normal(0.0, 0.4, len(structure.coordinate_names)))
        lengths, arms = element_geometry(structure, params, q)
        expected = element_forces(structure, params, lengths, slack) @ arms
        assert float(jnp.max(jnp.abs(expected))) > 1.0
        np.testing.assert_allclose(statics.element_generalized_forces(structure, params, q, slack),
                                   expected, rtol=1e-12, atol=1e-12)
