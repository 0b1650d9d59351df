"""Elastic-foundation (EF) contact on meshes (issue 17, Deliver 3).

The physics checks: a rigid sphere on a flat layer against the closed-form EF integral (and a
quadrature of the nonlinear law), convergence with mesh refinement (grid layers, icosphere
targets and icosphere layers), zero force when separated, symmetry and frame invariance,
force = minus the gradient of the EF energy (exact in nearest mode, along the normal in ray
mode), the autodiff tangent against finite differences, and OpenSim 4.6's
``ElasticFoundationForce`` on the same (STL) mesh at rest. Margins are fixed by the rules
stated next to each check, derived from the discretisation, not from the results.
"""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy.integrate import quad

from ligsim._errors import ModelError
from ligsim.contact.elastic_foundation import (
    ef_contact,
    ef_energy,
    ef_wrench,
    foundation_modulus,
    layer_thickness,
    lumped_layers,
    pressure,
    series_layers,
)
from ligsim.contact.proximity import face_set, triangle_grid
from ligsim.contact.surfaces import compile_surface

trimesh = pytest.importorskip("trimesh")

R, H = 0.02, 2e-3  # sphere radius, layer thickness (m)
E, NU = 5e6, 0.45  # layer modulus (Pa) and Poisson's ratio: illustrative cartilage-like
K = foundation_modulus(E, NU)
I3 = jnp.eye(3)
GROUND = (I3, jnp.zeros(3))
SPHERE = {"center": jnp.zeros(3), "radius": R}
RAY = {"modulus": K, "thickness": H, "max_proximity": 3e-3}


def grid_layer(half: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """A flat square layer z = 0, normal +z, ``n`` x ``n`` squares split in two triangles."""
    xs = np.linspace(-half, half, n + 1)
    x, y = np.meshgrid(xs, xs, indexing="ij")
    v = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], 1)
    i = np.arange(len(v)).reshape(n + 1, n + 1)
    a, b, c, d = i[:-1, :-1].ravel(), i[1:, :-1].ravel(), i[1:, 1:].ravel(), i[:-1, 1:].ravel()
    return v, np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])


def sphere_above(delta: float, xy=(0.0, 0.0)) -> tuple:
    """Pose of a sphere body (centre at its origin) indenting z = 0 by ``delta``."""
    return I3, jnp.array([xy[0], xy[1], R - delta])


def layer_force(delta: float, k_over_h: float = K / H) -> float:
    """Closed-form linear EF force of a rigid sphere on a flat layer (vertical depths).

    d(r) = δ - R + sqrt(R² - r²) on r < a, a² = 2Rδ - δ²; F = k ∫ d 2πr dr.
    """
    a2 = 2 * R * delta - delta**2
    return k_over_h * (math.pi * a2 * (delta - R) + 2 * math.pi / 3 * (R**3 - (R - delta)**3))


def edge_bound(delta: float, spacing: float) -> float:
    """A priori bound on the quadrature error of a grid layer: the faces straddling the
    contact circle (a ring of width ~2 spacings) carry at most the depth there."""
    a = math.sqrt(2 * R * delta - delta**2)
    return (2 * math.pi * a * 2 * spacing) * (K / H) * (2 * spacing * a / R)


# ----------------------------------------------------------------- sphere on a flat layer --


@pytest.mark.parametrize("delta", [0.1e-3, 0.3e-3, 0.6e-3])
def test_sphere_on_flat_layer_matches_the_closed_form(delta):
    v, f = grid_layer(0.006, 80)
    out = ef_contact(face_set(v, f), "sphere", SPHERE, GROUND, sphere_above(delta), **RAY)
    exact = layer_force(delta)
    assert abs(-float(out["force"][2]) - exact) <= edge_bound(delta, 0.012 / 80)
    # the contact area tends to π a² (same ring bound, in area)
    a = math.sqrt(2 * R * delta - delta**2)
    assert abs(float(out["contact_area"]) - math.pi * a**2) <= 2 * math.pi * a * 2 * 0.012 / 80


def test_nonlinear_law_on_flat_layer_matches_quadrature():
    delta = 0.6e-3
    d = lambda r: delta - R + math.sqrt(R**2 - r**2)  # noqa: E731
    a = math.sqrt(2 * R * delta - delta**2)
    exact = quad(lambda r: -K * math.log(1 - d(r) / H) * 2 * math.pi * r, 0, a)[0]
    v, f = grid_layer(0.006, 80)
    out = ef_contact(face_set(v, f), "sphere", SPHERE, GROUND, sphere_above(delta), law="nonlinear",
                     **RAY)
    bound = edge_bound(delta, 0.012 / 80) * float(-jnp.log1p(-d(0) / H) / (d(0) / H))
    assert abs(-float(out["force"][2]) - exact) <= bound
    assert -float(out["force"][2]) > layer_force(delta)  # the log law is stiffer


def test_grid_layer_error_shrinks_with_refinement():
    """Averaged over sphere positions (to remove the lattice's luck), the error falls at
    least 3x per halving of the spacing (an order-2 rule would give 4x)."""
    delta, rng = 0.3e-3, np.random.default_rng(0)
    offsets = rng.uniform(-1e-3, 1e-3, (6, 2))
    errors = []
    for n in (20, 40, 80):
        v, f = grid_layer(0.006, n)
        fs = face_set(v, f)
        errs = [abs(-float(ef_contact(fs, "sphere", SPHERE, GROUND,
                                      sphere_above(delta, xy), **RAY)["force"][2])
                    - layer_force(delta)) for xy in offsets]
        errors.append(float(np.mean(errs)))
    assert errors[1] < errors[0] / 3 and errors[2] < errors[1] / 3, errors


# --------------------------------------------------------------- meshes as the target --


def test_icosphere_target_converges_to_the_sphere():
    """A rigid icosphere (inscribed, so its depths are short by at most the sagitta σ of its
    faces) indents a grid layer: F(δ − σ) - ε <= F_mesh <= F(δ) + ε with ε the grid bound,
    and the error falls like the edge² (3x to 5.7x per subdivision)."""
    delta = 0.5e-3
    v, f = grid_layer(0.005, 70)
    fs = face_set(v, f)
    eps = edge_bound(delta, 0.01 / 70)
    errors = []
    for sub in (3, 4, 5):
        ball = trimesh.creation.icosphere(subdivisions=sub, radius=R)
        grid = triangle_grid(ball.vertices, ball.faces, max_proximity=3e-3)
        sagitta = R - float(np.min(np.linalg.norm(ball.triangles_center, axis=1)))
        force = -float(ef_contact(fs, "mesh", grid, GROUND, sphere_above(delta), **RAY)["force"][2])
        assert layer_force(delta - sagitta) - eps <= force <= layer_force(delta) + eps
        errors.append(layer_force(delta) - force)
    assert 3.0 < errors[0] / errors[1] < 5.7 and 3.0 < errors[1] / errors[2] < 5.7, errors


def test_mesh_target_equals_primitive_where_they_coincide():
    """A flat target mesh and the plane primitive give the same proximities (exact geometry)."""
    v, f = grid_layer(0.01, 7)
    plane_mesh = triangle_grid(v, f, max_proximity=3e-3)
    ball = trimesh.creation.icosphere(subdivisions=4, radius=R)
    fs = face_set(ball.vertices, ball.faces)
    pose = (jnp.asarray(_rotation([0.1, -0.2, 0.05])), jnp.array([1e-3, -2e-3, R - 0.4e-3]))
    kw = {"modulus": K, "thickness": H, "max_proximity": 3e-3}
    a = ef_contact(fs, "mesh", plane_mesh, pose, GROUND, **kw)
    b = ef_contact(fs, "plane", {"point": jnp.zeros(3), "normal": jnp.array([0.0, 0, 1])}, pose,
                   GROUND, **kw)
    assert int(a["in_contact"].sum()) > 10
    np.testing.assert_allclose(a["depth"], b["depth"], rtol=0, atol=1e-15)
    np.testing.assert_allclose(a["force"], b["force"], rtol=1e-12)


def test_coated_ball_on_rigid_plane_explicit_and_conservative_closed_forms():
    """An elastic layer on a ball (casting icosphere, radial rays) pressed on a rigid plane.

    With zc = R - δ, θ0 = acos(zc/R) and depths d(θ) = R - zc/cos θ:
    explicit F = k ∫ d cos θ dA = k π R δ²; conservative -dE/dzc = k 2πR² [R ln(R/zc) - δ].
    They differ at second order in θ0 (here ~5 %), so the test tells them apart."""
    delta, k = 0.5e-3, K / H
    zc = R - delta
    explicit = k * math.pi * R * delta**2
    conservative = k * 2 * math.pi * R**2 * (R * math.log(R / zc) - delta)
    plane = {"point": jnp.zeros(3), "normal": jnp.array([0.0, 0, 1])}
    ball = trimesh.creation.icosphere(subdivisions=6, radius=R)
    fs = face_set(ball.vertices, ball.faces)
    pose = (I3, jnp.array([0.0, 0, zc]))
    out = ef_contact(fs, "plane", plane, pose, GROUND, **RAY)
    force, _ = ef_wrench(fs, "plane", plane, pose, GROUND, **RAY)
    errors = (float(out["force"][2]) / explicit - 1, float(force[2]) / conservative - 1)
    # rule: twice the faces' sagitta relative to δ, plus 2e-3 for the facets at the contact
    # edge, bounds the error
    sag = (R - float(np.min(np.linalg.norm(ball.triangles_center, axis=1)))) / delta
    assert abs(errors[0]) < 2 * sag + 2e-3 and abs(errors[1]) < 2 * sag + 2e-3, errors
    assert conservative / explicit - 1 > 0.01  # the two definitions do differ here


# ---------------------------------------------------------------- separation, symmetry --


@pytest.mark.parametrize("mode", ["ray", "nearest"])
def test_separated_bodies_have_no_force(mode):
    v, f = grid_layer(0.006, 20)
    fs = face_set(v, f)
    pose = sphere_above(-1e-5)  # a 10 µm gap
    out = ef_contact(fs, "sphere", SPHERE, GROUND, pose, mode=mode, **RAY)
    assert float(out["contact_area"]) == 0 and float(out["energy"]) == 0
    assert np.all(np.asarray(out["force"]) == 0)
    force, moment = ef_wrench(fs, "sphere", SPHERE, GROUND, pose, mode=mode, **RAY)
    assert np.all(np.asarray(force) == 0) and np.all(np.asarray(moment) == 0)


def test_centred_sphere_is_symmetric_and_the_result_frame_invariant():
    v, f = grid_layer(0.006, 40)
    fs = face_set(v, f)
    out = ef_contact(fs, "sphere", SPHERE, GROUND, sphere_above(0.4e-3), **RAY)
    fz = abs(float(out["force"][2]))
    assert np.max(np.abs(out["force"][:2])) < 1e-12 * fz
    assert np.max(np.abs(out["moment"])) < 1e-12 * fz * 0.006
    rot = jnp.asarray(_rotation([0.3, -0.7, 1.1]))
    shift = jnp.array([0.05, -0.02, 0.01])
    pa, pb = (rot, shift), (rot, rot @ sphere_above(0.4e-3)[1] + shift)
    moved = ef_contact(fs, "sphere", SPHERE, pa, pb, **RAY)
    np.testing.assert_allclose(moved["force"], rot @ out["force"], rtol=0, atol=1e-10 * fz)
    want = rot @ out["moment"] + jnp.cross(shift, moved["force"])
    np.testing.assert_allclose(moved["moment"], want, rtol=0, atol=1e-12 * fz)


# -------------------------------------------------- force = -grad E, tangent by autodiff --


def _rotation(w):
    from scipy.spatial.transform import Rotation

    return Rotation.from_rotvec(w).as_matrix()


def _tilted_case(subdivisions: int = 4):
    ball = trimesh.creation.icosphere(subdivisions=subdivisions, radius=R)
    fs = face_set(ball.vertices, ball.faces)
    pose_a = (jnp.asarray(_rotation([0.2, 0.1, -0.3])), jnp.array([1e-3, 2e-3, R - 0.5e-3]))
    pose_b = (jnp.asarray(_rotation([0.05, -0.1, 0.0])), jnp.array([0.0, 0, 0]))
    return fs, pose_a, pose_b


def test_nearest_mode_force_is_minus_the_energy_gradient():
    """Closest-point depths: the explicit face forces and -dE/d(twist) agree exactly
    (the gradient of a distance is its unit direction), for a primitive and an SDF target."""
    fs, pose_a, pose_b = _tilted_case()
    plane = {"point": jnp.zeros(3), "normal": jnp.array([0.0, 0, 1])}
    node, params, _ = compile_surface(
        {"type": "torus", "center": [0, 0, -28], "axis": [0, 1, 0], "major_radius": 30,
         "minor_radius": 8}, key="t", length_scale=1e-3)
    sdf = {"node": node, "params": {k: jnp.asarray(v) for k, v in params.items()}}
    for kind, target in (("plane", plane), ("sdf", sdf)):
        kw = {"modulus": K, "thickness": H, "mode": "nearest"}
        out = ef_contact(fs, kind, target, pose_a, pose_b, **kw)
        force, moment = ef_wrench(fs, kind, target, pose_a, pose_b, **kw)
        assert int(out["in_contact"].sum()) > 10, kind
        scale = float(jnp.linalg.norm(out["force"]))
        np.testing.assert_allclose(force, out["force"], rtol=0, atol=1e-9 * scale)
        np.testing.assert_allclose(moment, out["moment"], rtol=0, atol=1e-9 * scale * 0.03)


def test_ray_mode_force_is_minus_the_energy_gradient_along_the_normal():
    """A flat layer and vertical rays: the normal components agree exactly; the tangential
    parts differ (the explicit force has none; -grad E has the sphere's tilt)."""
    v, f = grid_layer(0.006, 40)
    fs = face_set(v, f)
    pose = sphere_above(0.4e-3, (0.7e-3, -0.2e-3))
    out = ef_contact(fs, "sphere", SPHERE, GROUND, pose, **RAY)
    force, _ = ef_wrench(fs, "sphere", SPHERE, GROUND, pose, **RAY)
    assert abs(float(force[2]) - float(out["force"][2])) < 1e-12 * abs(float(out["force"][2]))
    assert np.max(np.abs(out["force"][:2])) == 0


@pytest.mark.parametrize("target", ["mesh", "sphere"])
def test_autodiff_tangent_matches_finite_differences(target):
    """d(wrench)/d(twist) by jax.jacfwd against central differences of the wrench (the face
    set and the hit triangles do not change over the ±1e-7 steps: checked)."""
    fs, pose_a, pose_b = _tilted_case(3)
    v, f = grid_layer(0.01, 20)
    tgt = triangle_grid(v, f, max_proximity=3e-3) if target == "mesh" else \
        {"center": jnp.array([0.0, 0, -R]), "radius": R}
    kind = target
    kw = {"modulus": K, "thickness": H, "max_proximity": 3e-3}
    from ligsim.contact.elastic_foundation import _twisted

    def wrench(tw):
        f_, m_ = ef_wrench(fs, kind, tgt, _twisted(pose_a, tw), pose_b, **kw)
        return jnp.concatenate([f_, m_])

    jac = jax.jit(jax.jacfwd(wrench))(jnp.zeros(6))
    wrench = jax.jit(wrench)
    step = 1e-7
    fd = np.stack([(wrench(step * e) - wrench(-step * e)) / (2 * step) for e in np.eye(6)], 1)
    assert np.max(np.abs(np.asarray(jac) - fd)) < 1e-5 * np.max(np.abs(fd))


def test_energy_is_batched_and_jitted_over_poses():
    fs, pose_a, _ = _tilted_case()
    plane = {"point": jnp.zeros(3), "normal": jnp.array([0.0, 0, 1])}
    zs = jnp.linspace(R - 0.6e-3, R + 0.1e-3, 5)

    def energy(z):
        return ef_energy(fs, "plane", plane, (pose_a[0], pose_a[1].at[2].set(z)), GROUND, **RAY)

    batched = jax.jit(jax.vmap(energy))(zs)
    np.testing.assert_allclose(batched, [energy(z) for z in zs], rtol=1e-13)
    assert float(batched[-1]) == 0 and np.all(np.diff(np.asarray(batched)) < 0)


def test_newton_on_the_ef_energy_finds_the_closed_form_indentation():
    """What the equilibrium solver does: Newton on dΠ/dz = 0, Π = E_EF(z) + F z (a load F
    pressing the sphere down), with the autodiff gradient and tangent. The indentation
    solves layer_force(δ) = F within the grid bound."""
    from scipy.optimize import brentq

    v, f = grid_layer(0.006, 60)
    fs = face_set(v, f)
    load = 50.0

    def potential(z):
        return ef_energy(fs, "sphere", SPHERE, GROUND, (I3, jnp.array([0.0, 0.0, z])),
                         **RAY) + load * z

    grad, hess = jax.jit(jax.grad(potential)), jax.jit(jax.grad(jax.grad(potential)))
    z = R - 1e-4
    for _ in range(30):
        step = float(grad(z) / hess(z))
        z -= step
        if abs(step) < 1e-15:
            break
    assert abs(float(grad(z))) < 1e-9 * load
    delta = brentq(lambda d: layer_force(d) - load, 1e-6, 1e-3, xtol=1e-15)
    bound = edge_bound(delta, 0.012 / 60)  # force error bound → depth via dF/dδ
    slope = (layer_force(delta * 1.001) - layer_force(delta * 0.999)) / (0.002 * delta)
    assert abs((R - z) - delta) <= bound / slope


# ------------------------------------------------------------------- laws and layers --


def test_laws_and_layer_combinations():
    assert foundation_modulus(1.0, 0.0) == 1.0
    assert foundation_modulus(10.0, 0.25) == pytest.approx(10 * 0.75 / (1.25 * 0.5))
    k, h = lumped_layers((4e6, 0.4, 1e-3), (6e6, 0.5 - 0.04, 3e-3))
    assert h == pytest.approx(4e-3) and k == pytest.approx(foundation_modulus(5e6, 0.43))
    ka, kb = foundation_modulus(4e6, 0.4) / 1e-3, foundation_modulus(6e6, 0.3) / 3e-3
    k, h = series_layers((4e6, 0.4, 1e-3), (6e6, 0.3, 3e-3))
    assert float(pressure(1e-4, k, h)) == pytest.approx(ka * kb / (ka + kb) * 1e-4)
    # nonlinear: p = -K ln(1 - d/h), continued along its tangent past 0.9 h
    assert float(pressure(0.5e-3, 2.0, 1e-3, "nonlinear")) == pytest.approx(-2 * math.log(0.5))
    p9 = -2 * math.log(0.1)
    p95 = p9 + 2 / 0.1e-3 * 0.05e-3
    assert float(pressure(0.95e-3, 2.0, 1e-3, "nonlinear")) == pytest.approx(p95)
    dp = jax.grad(lambda d: pressure(d, 2.0, 1e-3, "nonlinear"))
    assert float(dp(0.9e-3 - 1e-12)) == pytest.approx(float(dp(0.9e-3 + 1e-12)), rel=1e-6)
    # the energy density integrates the pressure
    from ligsim.contact.elastic_foundation import energy_density

    for law in ("linear", "nonlinear"):
        w = quad(lambda s, law=law: float(pressure(s, 2.0, 1e-3, law)), 0, 0.97e-3, points=[0.9e-3],
                 epsabs=0, epsrel=1e-12)[0]
        assert float(energy_density(0.97e-3, 2.0, 1e-3, law)) == pytest.approx(w, rel=1e-9)


def test_variable_thickness_from_a_back_mesh():
    """A layer over a bone surface z = -1.5 mm - 0.1 x (tilted): the inward rays of the
    layer (normal +z) meet it at depth 1.5 mm + 0.1 x; off the bone: the default."""
    v, f = grid_layer(0.004, 8)
    fs = face_set(v, f)
    bv, bf = grid_layer(0.003, 9)
    bv[:, 2] = -1.5e-3 - 0.1 * bv[:, 0]
    back = triangle_grid(bv, bf, max_proximity=5e-3)
    h = np.asarray(layer_thickness(fs, back, default=3e-3, min_thickness=1.6e-3,
                                   max_thickness=5e-3))
    x = fs.centroids[:, 0]
    over = np.all(np.abs(fs.centroids[:, :2]) < 0.003, axis=1)
    np.testing.assert_allclose(h[over], np.clip(1.5e-3 + 0.1 * x[over], 1.6e-3, None),
                               rtol=1e-12)
    assert np.all(h[~over & (np.abs(fs.centroids[:, :2]) > 0.0031).any(axis=1)] == 3e-3)


def test_nonlinear_series_layers():
    """Smith 2018's two nonlinear layers in series: identical moduli reduce to one layer of
    the summed thickness; small depths give the linear series stiffness; the energy's
    derivative is the pressure; the solve works under jit and grad."""
    ka, kb, ha, hb = 2.0e7, 1.0e7, 1.5e-3, 2.5e-3
    d = jnp.linspace(1e-5, 3.8e-3, 40)
    same = pressure(d, (ka, ka), (ha, hb), "nonlinear_series")
    np.testing.assert_allclose(same, pressure(d, ka, ha + hb, "nonlinear"), rtol=1e-10)
    small = float(pressure(1e-8, (ka, kb), (ha, hb), "nonlinear_series"))
    assert small == pytest.approx(1e-8 / (ha / ka + hb / kb), rel=1e-5)
    from ligsim.contact.elastic_foundation import energy_density

    w = jax.jit(jax.vmap(jax.grad(
        lambda x: energy_density(x, (ka, kb), (ha, hb), "nonlinear_series"))))(d)
    np.testing.assert_allclose(w, pressure(d, (ka, kb), (ha, hb), "nonlinear_series"),
                               rtol=1e-8)
    p = np.asarray(pressure(d, (ka, kb), (ha, hb), "nonlinear_series"))
    depth_back = ha * (1 - np.exp(-p / ka)) + hb * (1 - np.exp(-p / kb))
    below = np.asarray(d) <= 0.9 * (ha + hb)
    np.testing.assert_allclose(depth_back[below], np.asarray(d)[below], rtol=1e-12)


def test_bad_inputs_get_one_clear_line():
    v, f = grid_layer(0.006, 2)
    fs = face_set(v, f)
    with pytest.raises(ModelError, match=r"^elastic foundation: law: must be one of linear, "
                                         r"nonlinear, nonlinear_series, linear_series; got "
                                         r"'quadratic'$"):
        ef_contact(fs, "sphere", SPHERE, GROUND, sphere_above(1e-4), law="quadratic", **RAY)
    with pytest.raises(ModelError, match=r"^elastic foundation: target kind: nearest mode "
                                         r"needs one of mesh, sphere, plane, sdf; got 'torus'$"):
        ef_contact(fs, "torus", None, GROUND, sphere_above(1e-4), mode="nearest", **RAY)
    with pytest.raises(ModelError, match=r"^elastic foundation: target kind: ray mode needs "
                                         r"one of mesh, sphere, plane; got 'sdf'$"):
        ef_contact(fs, "sdf", None, GROUND, sphere_above(1e-4), **RAY)
    grid = triangle_grid(v, f, max_proximity=1e-3)
    with pytest.raises(ModelError, match=r"^ray_mesh: min_proximity: must be >= 0 m against a "
                                         r"mesh; got -0.001$"):
        ef_contact(fs, "mesh", grid, GROUND, sphere_above(1e-4), modulus=K, thickness=H,
                   min_proximity=-1e-3, max_proximity=1e-3)
    bad = f.copy()
    bad[3] = [0, 0, 1]
    with pytest.raises(ModelError, match=r"^cartilage.faces: face 3 is degenerate \(zero area\); "
                                         r"got area 0$"):
        face_set(v, bad, what="cartilage")
    with pytest.raises(ModelError, match=r"^tibia.faces: vertex indices must lie in \[0, 8\]; "
                                         r"got 1..9$"):
        triangle_grid(v, np.minimum(f + 1, 9), max_proximity=1e-3, what="tibia")


# ------------------------------------------------------------- pairs as model parts --


def test_compiled_pair_reproduces_the_functions_and_jits_on_float_params():
    """compile_ef_pair → (hashable static, float64 params) → ef_pair_energy/outputs give
    what the functions give, under jit with the params as a traced argument."""
    from ligsim.contact.ef_pairs import compile_ef_pair, ef_pair_energy, ef_pair_outputs

    v, f = grid_layer(0.006, 20)
    ball = trimesh.creation.icosphere(subdivisions=3, radius=R)
    layer = {"elastic_modulus": E, "poissons_ratio": NU, "thickness": H}
    static, params = compile_ef_pair(
        "tf", (0, 1), (v, f), {"type": "mesh", "vertices": ball.vertices, "faces": ball.faces},
        layer=layer, options={"max_proximity": 3e-3})
    hash(static)
    assert all(np.asarray(a).dtype == np.float64 for a in params.values())
    pose_b = sphere_above(0.4e-3, (0.3e-3, 0.0))
    energy = jax.jit(ef_pair_energy, static_argnums=0)(static, params, GROUND, pose_b)
    grid = triangle_grid(ball.vertices, ball.faces, max_proximity=3e-3)
    want = ef_energy(face_set(v, f), "mesh", grid, GROUND, pose_b, **RAY)
    assert float(energy) == pytest.approx(float(want), rel=1e-13) and float(want) > 0
    out = ef_pair_outputs(static, params, GROUND, pose_b)
    np.testing.assert_allclose(out["force"], ef_contact(face_set(v, f), "mesh", grid, GROUND,
                                                        pose_b, **RAY)["force"], rtol=1e-13)
    # two layers, nonlinear, not lumped → Smith's series law
    static2, params2 = compile_ef_pair(
        "pf", (0, 1), (v, f), {"type": "sphere", "center": [0, 0, 0], "radius": R},
        layer=layer, target_layer=layer,
        options={"layers": "series", "law": "nonlinear", "max_proximity": 3e-3})
    assert static2[5] == "nonlinear_series"
    e2 = ef_pair_energy(static2, params2, GROUND, pose_b)
    k = foundation_modulus(E, NU)
    e1 = ef_energy(face_set(v, f), "sphere", SPHERE, GROUND, pose_b, modulus=k,
                   thickness=2 * H, law="nonlinear", max_proximity=3e-3)
    assert float(e2) == pytest.approx(float(e1), rel=1e-9)  # equal layers: one of 2h
    with pytest.raises(ModelError, match=r"^m.yaml: contacts.tf.layer.poissons_ratio: must "
                                         r"be in \[0, 0.5\); got 0.5$"):
        compile_ef_pair("tf", (0, 1), (v, f), {"type": "plane", "point": [0, 0, 0],
                                               "normal": [0, 0, 1]},
                        layer={**layer, "poissons_ratio": 0.5}, source="m.yaml")
    with pytest.raises(ModelError, match=r"^m.yaml: contacts.tf.max_prox: unknown option"):
        compile_ef_pair("tf", (0, 1), (v, f), {"type": "plane", "point": [0, 0, 0],
                                               "normal": [0, 0, 1]},
                        layer=layer, options={"max_prox": 1e-3}, source="m.yaml")


# ------------------------------------------------------------------ OpenSim 4.6 oracle --


def _opensim_ef(path: str, stiffness: float, q: np.ndarray, ground_mesh: str | None = None,
                print_to: str | None = None):
    """OpenSim 4.6: a ContactMesh on a free body against a ContactSphere (or a second
    ContactMesh, ``ground_mesh``) on ground; the model is also written to ``print_to``."""
    osim = pytest.importorskip("opensim")
    model = osim.Model()
    body = osim.Body("block", 1.0, osim.Vec3(0), osim.Inertia(1, 1, 1))
    model.addBody(body)
    model.addJoint(osim.FreeJoint("free", model.getGround(), body))
    model.addContactGeometry(osim.ContactMesh(path, osim.Vec3(0), osim.Vec3(0), body, "slab"))
    if ground_mesh is None:
        ball = osim.ContactSphere(R, osim.Vec3(0, 0, 0), model.getGround(), "ball")
    else:
        ball = osim.ContactMesh(ground_mesh, osim.Vec3(0), osim.Vec3(0), model.getGround(), "ball")
    model.addContactGeometry(ball)
    force = osim.ElasticFoundationForce()
    force.setName("ef")
    force.addGeometry("slab")
    force.addGeometry("ball")
    force.setStiffness(stiffness)
    model.addForce(force)
    if print_to is not None:
        model.finalizeConnections()
        model.printToXML(print_to)
    state = model.initSystem()
    coords = model.getCoordinateSet()
    for i in range(6):
        coords.get(i).setValue(state, float(q[i]), False)
    model.assemble(state)
    model.realizeDynamics(state)
    values = force.getRecordValues(state)
    body_values = np.array([values.get(i) for i in range(6)])
    rot = body.getTransformInGround(state).R().asMat33()
    pos = body.getTransformInGround(state).p()
    rot = np.array([[rot.get(i, j) for j in range(3)] for i in range(3)])
    return body_values, rot, np.array([pos.get(i) for i in range(3)])


def _slab(tmp_path):
    slab = trimesh.creation.box(extents=[0.03, 0.01, 0.03]).subdivide_to_size(
        max_edge=0.0015, max_iter=20)  # closed (Simbody requires it); top at y = +5 mm
    path = str(tmp_path / "slab.stl")
    slab.export(path)
    return path, trimesh.load(path, force="mesh")  # float32 vertices, as OpenSim reads them


def _random_q(rng):
    """FreeJoint coordinates: 3 body-fixed X-Y-Z rotations, then 3 translations."""
    return np.concatenate([rng.uniform(-0.1, 0.1, 3),
                           [rng.uniform(-2e-3, 2e-3), -(0.005 + R) + rng.uniform(0.2e-3, 0.6e-3),
                            rng.uniform(-2e-3, 2e-3)]])


def test_mesh_on_mesh_matches_opensim_elastic_foundation_at_rest(tmp_path):
    """Two ContactMeshes, both with springs (OpenSim weighs each side by 1/2): a closed slab
    on a free body pressed by an icosphere mesh on ground. ligsim: nearest mode on closed
    meshes, one ``ef_contact`` per side. Same 1e-9 rule."""
    pytest.importorskip("opensim")
    path, slab = _slab(tmp_path)
    ball_path = str(tmp_path / "ball.stl")
    trimesh.creation.icosphere(subdivisions=4, radius=R).export(ball_path)
    ball = trimesh.load(ball_path, force="mesh")
    fs_slab, fs_ball = face_set(slab.vertices, slab.faces), face_set(ball.vertices, ball.faces)
    grid_slab = triangle_grid(slab.vertices, slab.faces, max_proximity=1e-3, query="nearest")
    grid_ball = triangle_grid(ball.vertices, ball.faces, max_proximity=1e-3, query="nearest")
    kw = {"modulus": K / H, "thickness": 1.0, "mode": "nearest", "max_proximity": 1e-3}
    rng = np.random.default_rng(2)
    for _ in range(1):  # one pose: each OpenSim model build with two meshes takes seconds
        want, rot, pos = _opensim_ef(path, K / H, _random_q(rng), ground_mesh=ball_path)
        pose = (jnp.asarray(rot), jnp.asarray(pos))
        on_slab = jax.jit(lambda p: ef_contact(fs_slab, "mesh", grid_ball, p, GROUND, **kw))(pose)
        on_ball = jax.jit(lambda p: ef_contact(fs_ball, "mesh", grid_slab, GROUND, p, **kw))(pose)
        force = 0.5 * (np.asarray(on_slab["force"]) - np.asarray(on_ball["force"]))
        moment = 0.5 * (np.asarray(on_slab["moment"]) - np.asarray(on_ball["moment"])) \
            - np.cross(pos, force)
        # the same through the model adapter (two_sided)
        from ligsim.contact.ef_pairs import compile_ef_pair, ef_pair_outputs

        static, params = compile_ef_pair(
            "pair", (1, 0), (slab.vertices, slab.faces),
            {"type": "mesh", "vertices": ball.vertices, "faces": ball.faces},
            layer={"elastic_modulus": K / H, "poissons_ratio": 0.0, "thickness": 1.0},
            options={"proximity": "nearest", "max_proximity": 1e-3, "two_sided": True})
        both = jax.jit(ef_pair_outputs, static_argnums=0)(static, params, pose, GROUND)
        np.testing.assert_allclose(both["force"], force, rtol=0,
                                   atol=1e-12 * np.abs(force).max())
        scale = float(np.linalg.norm(want[:3]))
        assert scale > 10 and int(on_slab["in_contact"].sum()) > 20
        assert int(on_ball["in_contact"].sum()) > 20
        np.testing.assert_allclose(force, want[:3], rtol=0, atol=1e-9 * scale)
        np.testing.assert_allclose(moment, want[3:], rtol=0, atol=1e-9 * scale * 0.03)


def test_nearest_mode_matches_opensim_elastic_foundation_at_rest(tmp_path):
    """Same STL mesh (float32 as written, read back), same stiffness k = K/h (N/m³, linear):
    force and torque on the mesh body within 1e-9 of the force (rule: float64 sums)."""
    pytest.importorskip("opensim")
    path, back = _slab(tmp_path)
    fs = face_set(back.vertices, back.faces)
    stiffness = K / H
    rng = np.random.default_rng(1)
    for _ in range(3):
        want, rot, pos = _opensim_ef(path, stiffness, _random_q(rng))
        pose_a = (jnp.asarray(rot), jnp.asarray(pos))
        out = ef_contact(fs, "sphere", SPHERE, pose_a, GROUND, modulus=stiffness * H,
                         thickness=H, mode="nearest")
        moment_about_body = np.asarray(out["moment"]) - np.cross(pos, np.asarray(out["force"]))
        scale = float(np.linalg.norm(want[:3]))
        assert scale > 10 and int(out["in_contact"].sum()) > 20
        np.testing.assert_allclose(out["force"], want[:3], rtol=0, atol=1e-9 * scale)
        np.testing.assert_allclose(moment_about_body, want[3:], rtol=0, atol=1e-9 * scale * 0.03)


@pytest.mark.parametrize("target", ["sphere", "mesh"])
def test_imported_elastic_foundation_force_matches_opensim(tmp_path, target):
    """``import_osim`` of OpenSim's own ElasticFoundationForce (written by OpenSim 4.6):
    the imported pair's force on the mesh body equals OpenSim's at a random pose (the same
    1e-9 rule), through the importer's mapping (layer E = k, nu = 0, h = 1 m; two meshes
    two-sided) and the model's coordinates."""
    pytest.importorskip("opensim")
    from ligsim.contact.ef_pairs import ef_pair_outputs
    from ligsim.io.mesh import read_meshes
    from ligsim.io.osim import import_osim
    from ligsim.model import Model
    from ligsim.model.kinematics import body_poses

    path, _ = _slab(tmp_path)
    ball = None
    if target == "mesh":  # coarse meshes: the import's 10 mm reach lists every nearby face
        path = str(tmp_path / "coarse_slab.stl")
        trimesh.creation.box(extents=[0.03, 0.01, 0.03]).subdivide_to_size(
            max_edge=0.005, max_iter=10).export(path)
        ball = str(tmp_path / "ball.stl")
        trimesh.creation.icosphere(subdivisions=2, radius=R).export(ball)
    q = _random_q(np.random.default_rng(4))
    osim_file = str(tmp_path / "ef.osim")
    want, _, _ = _opensim_ef(path, K / H, q, ground_mesh=ball, print_to=osim_file)
    doc, report = import_osim(osim_file)
    assert list(doc["contacts"]) == ["ef"] and report.mapped["contact pairs"] == 1
    assert not [u for u in report.unmapped if "contact" in u or "Elastic" in u]
    model = Model.from_spec(doc, meshes=read_meshes(doc))
    params = {k: jnp.asarray(v) for k, v in model.params.items()}
    rot, org = body_poses(model.structure, params, jnp.asarray(q))
    (entry,) = model.structure.contacts
    a, b = entry[1], entry[2]
    out = ef_pair_outputs(entry, params, (rot[a], org[a]), (rot[b], org[b]))
    scale = float(np.linalg.norm(want[:3]))
    assert scale > 10
    np.testing.assert_allclose(out["force"], want[:3], rtol=0, atol=1e-9 * scale)
