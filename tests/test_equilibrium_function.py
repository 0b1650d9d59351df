"""The public traceable solve: jit, vmap and grad of ``equilibrium_function``.

References are independent of the function under test: central finite differences of
``solve_equilibrium`` on edited model files, and separate solves of edited models.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from conftest import HINGE_YAML, build, spec_dict

import ligsim
from ligsim import ProtocolError

TOL = 1e-12
SOLVE = {"tol_force": TOL, "tol_moment": TOL}
BALL_PATHS = ["elements.ACL.law.stiffness", "elements.MCL.slack_length",
              "elements.PCL.reference_strain", "elements.LCL.path.0.position"]
BALL_LOADS = {"flex_moment": 0.3, "varus_moment": 0.2, "drawer": -10.0}  # all four taut


def _solve_edited(model, path, index, value_si, loads):
    loc = model.location(path)
    value = np.array(model.si_value(path), dtype=float)
    value.reshape(-1)[index] = value_si
    file_value = value / loc.scale
    edited = model.replace({path: file_value.tolist() if file_value.ndim else float(file_value)})
    return ligsim.solve_equilibrium(edited, loads=loads, **SOLVE)


def test_gradient_matches_central_differences(ball_model):
    f = ligsim.equilibrium_function(ball_model, BALL_PATHS, ["q", "force"],
                                    loads=list(BALL_LOADS), **SOLVE)
    loads = jnp.asarray(list(BALL_LOADS.values()))
    jac = jax.jacfwd(lambda v: f(v, loads, f.prescribed0))(f.values0)
    steps = {"elements.ACL.law.stiffness": 1e-1, "elements.MCL.slack_length": 1e-8,
             "elements.PCL.reference_strain": 1e-7, "elements.LCL.path.0.position": 1e-8}
    column = 0
    for path in BALL_PATHS:
        base = np.ravel(ball_model.si_value(path))
        for index in range(base.size):
            h = steps[path]
            up = _solve_edited(ball_model, path, index, base[index] + h, BALL_LOADS)
            down = _solve_edited(ball_model, path, index, base[index] - h, BALL_LOADS)
            for key in ("q", "force"):
                fd = (up[key].values[0] - down[key].values[0]) / (2 * h)
                scale = np.max(np.abs(fd)) + 1e-12
                np.testing.assert_allclose(jac[key][:, column], fd, rtol=2e-5,
                                           atol=2e-5 * scale, err_msg=f"d{key}/d{path}[{index}]")
            column += 1
    assert column == len(f.labels) == f.values0.size


def test_vmap_over_per_condition_parameters_equals_separate_solves(ball_model):
    path = "elements.ACL.law.stiffness"
    f = ligsim.equilibrium_function(ball_model, [path], ["q", "force", "status"],
                                    loads=list(BALL_LOADS), **SOLVE)
    stiffness = f.values0[0] * np.array([0.5, 1.0, 2.0, 4.0])
    loads = np.tile(list(BALL_LOADS.values()), (4, 1))
    loads[:, 0] = [0.1, 0.3, -0.2, 0.5]
    out = jax.jit(jax.vmap(f, in_axes=(0, 0, None)))(stiffness[:, None], loads, f.prescribed0)
    np.testing.assert_array_equal(out["status"], 0.0)
    for i, k in enumerate(stiffness):
        conditions = dict(zip(BALL_LOADS, loads[i], strict=True))
        one = _solve_edited(ball_model, path, 0, k, conditions)
        np.testing.assert_allclose(out["q"][i], one.q.values[0], atol=1e-11)
        np.testing.assert_allclose(out["force"][i], one.force.values[0], rtol=1e-9, atol=1e-9)


def test_model_as_loaded_equals_solve_equilibrium(ball_model):
    f = ligsim.equilibrium_function(ball_model, [], ["q", "strain", "status"], **SOLVE)
    got = f(f.values0, f.loads0, f.prescribed0)
    eq = ligsim.solve_equilibrium(ball_model, **SOLVE)
    np.testing.assert_allclose(got["q"], eq.q.values[0], atol=1e-12)
    np.testing.assert_allclose(got["strain"], eq.strain.values[0], atol=1e-12)
    assert f.coordinate_units == ("rad", "rad", "rad")


def test_reaction_and_its_derivative_in_the_prescribed_value():
    """Holding moment R(θ) = k θ − F r + M of the prescribed hinge, and dR/dθ by FD."""
    doc = spec_dict(HINGE_YAML)
    doc["joints"]["hinge"]["coordinates"]["theta"]["mode"] = "prescribed"
    model = build(doc, "prescribed-hinge")
    f = ligsim.equilibrium_function(model, [], ["reaction"], **SOLVE)
    dR = jax.grad(lambda th: f(f.values0, jnp.asarray([0.2]), th)["reaction"][0])
    theta, h = 0.3, 1e-6

    def reaction(t):
        eq = ligsim.solve_equilibrium(model, prescribed={"theta": t}, loads={"moment": 0.2},
                                      **SOLVE)
        return float(eq.reaction.values[0, 0])

    fd = (reaction(theta + h) - reaction(theta - h)) / (2 * h)
    assert float(dR(jnp.asarray([theta]))[0]) == pytest.approx(fd, rel=1e-6)


def test_reactions_beside_free_coordinates_and_their_derivatives(ball_model):
    # Flexion prescribed, the other two rotations free: the reaction's derivative comes from
    # the tangent's prescribed rows and one derivative of the generalized forces, by jacfwd
    # and by grad (its transpose), against central differences of solve_equilibrium.
    from conftest import BALL_YAML

    doc = spec_dict(BALL_YAML)
    doc["joints"]["knee"]["coordinates"]["flexion"]["mode"] = "prescribed"
    model = build(doc, "ball-prescribed")
    path = "elements.ACL.law.stiffness"
    f = ligsim.equilibrium_function(model, [path], ["reaction", "q"], loads=list(BALL_LOADS),
                                    **SOLVE)
    loads = jnp.asarray(list(BALL_LOADS.values()))
    flexion = jnp.asarray([0.2])
    reaction = lambda v, th: f(v, loads, th)["reaction"][0]  # noqa: E731
    d_values, d_flexion = jax.jacfwd(reaction, argnums=(0, 1))(f.values0, flexion)
    g_values, g_flexion = jax.grad(reaction, argnums=(0, 1))(f.values0, flexion)
    np.testing.assert_allclose(g_values, d_values, rtol=1e-10)
    np.testing.assert_allclose(g_flexion, d_flexion, rtol=1e-10)

    def solved(k_si, th):
        edited = model.replace({path: k_si / model.location(path).scale})
        eq = ligsim.solve_equilibrium(edited, prescribed={"flexion": th}, loads=BALL_LOADS,
                                      **SOLVE)
        return float(eq.reaction.values[0, 0])

    k, h_k, h_th = float(f.values0[0]), 1e-1, 1e-6
    fd_k = (solved(k + h_k, 0.2) - solved(k - h_k, 0.2)) / (2 * h_k)
    fd_th = (solved(k, 0.2 + h_th) - solved(k, 0.2 - h_th)) / (2 * h_th)
    assert abs(float(reaction(f.values0, flexion))) > 1e-3  # a reaction worth testing
    assert float(d_values[0]) == pytest.approx(fd_k, rel=1e-5)
    assert float(d_flexion[0]) == pytest.approx(fd_th, rel=1e-5)


def test_scalar_objective_is_differentiable_under_jit(hinge_model):
    f = ligsim.equilibrium_function(hinge_model, ["elements.lig.law.stiffness"], ["q"],
                                    **SOLVE)
    loss = jax.jit(jax.value_and_grad(
        lambda v: jnp.sum(f(v, jnp.asarray([0.5]), f.prescribed0)["q"] ** 2)))
    value, grad = loss(f.values0)
    h = 1e-2
    up = float(jnp.sum(f(f.values0 + h, jnp.asarray([0.5]), f.prescribed0)["q"] ** 2))
    down = float(jnp.sum(f(f.values0 - h, jnp.asarray([0.5]), f.prescribed0)["q"] ** 2))
    assert float(grad[0]) == pytest.approx((up - down) / (2 * h), rel=1e-6)
    assert float(value) > 0.0


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"outputs": ["torque"]},
     "outputs: must be among q, length, strain, force, slack_length, reaction, measure, "
     "actuator_force, residual, status, iterations; got 'torque'"),
    ({"loads": ["push"]}, "hinge: loads.push: must name a load of the model (moment); got 'push'"),
    ({"prescribed": ["theta"]},
     "hinge: prescribed.theta: must name a prescribed coordinate of the model "
     "(the model has none); got 'theta'"),
])
def test_bad_arguments_get_one_line(hinge_model, kwargs, message):
    with pytest.raises(ProtocolError) as err:
        ligsim.equilibrium_function(hinge_model, **kwargs)
    assert str(err.value) == message


def test_unknown_parameter_path_names_the_path(hinge_model):
    with pytest.raises(ligsim.ModelError) as err:
        ligsim.equilibrium_function(hinge_model, ["elements.lig.law.stifness"])
    assert str(err.value).startswith("hinge: elements.lig.law.stifness: is not a numeric")
