"""Contact mechanics: closed forms, mesh vs analytic surfaces, derivatives."""

from __future__ import annotations

import functools
import math
import sys
from types import SimpleNamespace

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

import ligsim  # noqa: F401  (enables float64)
from ligsim._errors import ModelError
from ligsim.contact import (
    compile_contacts,
    compile_surface,
    contact_energy,
    contact_forces,
    contact_parameter_locations,
    contact_reports,
    impact_energy,
    impact_force,
    sample_surface,
    signed_distance,
    stiffness_to_si,
)
from ligsim.contact.compile import clip_options, point_spheres
from ligsim.contact.pairs import point_overlaps, sphere_plane_pressure_force
from ligsim.io.mesh import read_mesh, read_meshes
from ligsim.model.spec import ModelSpec

MM = 1e-3
K_SEED, TAU = 5000.0, 2.2  # seed 001 eq. 5, N/mm^2.2 and -
BODIES = {"ground": 0, "ball": 1}


def _spec(surface_a, surface_b, *, stiffness=K_SEED, exponent=TAU):
    return ModelSpec.model_validate({
        "name": "contact-test", "units": {"length": "mm", "angle": "deg"}, "bodies": ["ball"],
        "contacts": {"c": {"body_a": "ball", "body_b": "ground", "surface_a": surface_a,
                           "surface_b": surface_b, "stiffness": stiffness,
                           "exponent": exponent}},
    })


def _pressure_spec(surface_a, surface_b, stiffness):
    pair = SimpleNamespace(body_a="ball", body_b="ground", surface_a=surface_a,
                           surface_b=surface_b, stiffness=stiffness, exponent=TAU,
                           method="pressure")
    return SimpleNamespace(contacts={"c": pair})


def _rotvec(w):
    """Rotation matrix of a rotation vector (Rodrigues), smooth at w = 0."""
    t = jnp.sqrt(jnp.sum(w * w) + 1e-300)
    small = t < 1e-4
    ts = jnp.where(small, 1.0, t)
    a = jnp.where(small, 1 - t * t / 6, jnp.sin(ts) / ts)
    b = jnp.where(small, 0.5 - t * t / 24, (1 - jnp.cos(ts)) / ts**2)
    k = jnp.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    return jnp.eye(3) + a * k + b * k @ k


class _Energy:
    """Contact energy of the ball's pose ``x = (translation m, rotation vector)``, jitted
    with the parameters as arguments (closing over large arrays such as SDF grids would
    make XLA fold them as constants)."""

    def __init__(self, spec):
        self.static, params = compile_contacts(spec, BODIES, MM, meshes=read_meshes(spec))
        self.params = {k: jnp.asarray(v) for k, v in params.items()}
        e = lambda x, p: contact_energy(self.static, p, *self.poses(x))  # noqa: E731
        self._e = jax.jit(e)
        self._g = jax.jit(jax.grad(e))
        self._h = jax.jit(jax.hessian(e))

    @staticmethod
    def poses(x):
        rot = jnp.stack([jnp.eye(3), _rotvec(x[3:])])
        return rot, jnp.stack([jnp.zeros(3), x[:3]])

    def __call__(self, x):
        return self._e(x, self.params)

    def grad(self, x):
        return self._g(x, self.params)

    def hessian(self, x):
        return self._h(x, self.params)


def _energy_fn(spec):
    e = _Energy(spec)
    return e.static, e.params, e.poses, e


def _equilibrium(energy, load, x0, free=(0, 1, 2), iters=80):
    """Newton on the ball's ``free`` pose entries: grad E(x) = load (the load on the ball)."""
    idx = jnp.asarray(free)
    x = jnp.asarray(x0, float)
    for _ in range(iters):
        r = (energy.grad(x) - load)[idx]
        if float(jnp.max(jnp.abs(r))) < 1e-9:
            break
        x = x.at[idx].add(jnp.linalg.solve(energy.hessian(x)[idx][:, idx], -r))
    return x


# ------------------------------------------------------------------------------ law --


def test_law_energy_derivative_is_force_and_units():
    k = stiffness_to_si(K_SEED, TAU, MM)
    assert k == pytest.approx(5000 * 1000**2.2)
    # 1 mm overlap gives the quoted 5000 N.
    assert float(impact_force(jnp.asarray(1e-3), k, TAU)) == pytest.approx(5000.0)
    deltas = jnp.linspace(-1e-3, 2e-3, 31)
    forces = jax.vmap(jax.grad(lambda d: impact_energy(d, k, TAU)))(deltas)
    np.testing.assert_allclose(forces, impact_force(deltas, k, TAU), rtol=1e-12, atol=1e-9)


def test_law_derivatives_finite_at_and_near_zero():
    f = lambda d: impact_energy(d, 1e10, TAU)  # noqa: E731
    for d in (0.0, 1e-12, -1e-12, 1e-300):
        d = jnp.asarray(d)
        g1, g2 = jax.grad(f), jax.grad(jax.grad(f))
        g3 = jax.grad(g2)
        vals = [f(d), g1(d), g2(d), g3(d)]
        assert all(np.isfinite(float(v)) for v in vals)


# ------------------------------------------------------------------- analytic surfaces --

RNG = np.random.default_rng(0)
PTS = RNG.uniform(-0.03, 0.03, size=(200, 3))


def _compiled(surface):
    meshes = {surface["file"]: read_mesh(surface["file"])} if surface["type"] == "mesh" else None
    node, params, aux = compile_surface(surface, key="s", length_scale=MM, meshes=meshes)
    return node, {k: jnp.asarray(v) for k, v in params.items()}, aux


@pytest.mark.parametrize("surface, closed_form", [
    ({"type": "sphere", "center": [1, 2, 3], "radius": 10},
     lambda x: np.linalg.norm(x - [1e-3, 2e-3, 3e-3], axis=1) - 0.01),
    ({"type": "sphere", "center": [0, 0, 0], "radius": 10, "invert": True},
     lambda x: 0.01 - np.linalg.norm(x, axis=1)),
    ({"type": "plane", "point": [0, 0, 2], "normal": [0, 0, 3]}, lambda x: x[:, 2] - 2e-3),
    ({"type": "torus", "center": [0, 0, 0], "axis": [1, 0, 0], "major_radius": 15,
      "minor_radius": 5},
     lambda x: np.hypot(np.hypot(x[:, 1], x[:, 2]) - 0.015, x[:, 0]) - 0.005),
    ({"type": "cylinder", "center": [0, 0, 0], "axis": [0, 0, 1], "radius": 8},
     lambda x: np.hypot(x[:, 0], x[:, 1]) - 0.008),
    ({"type": "union", "parts": [
        {"type": "sphere", "center": [-10, 0, 0], "radius": 8},
        {"type": "sphere", "center": [10, 0, 0], "radius": 8}]},
     lambda x: np.minimum(np.linalg.norm(x - [-0.01, 0, 0], axis=1),
                          np.linalg.norm(x - [0.01, 0, 0], axis=1)) - 0.008),
])
def test_analytic_sdf_values_and_unit_normals(surface, closed_form):
    node, params, _ = _compiled(surface)
    d = np.asarray(signed_distance(node, params, jnp.asarray(PTS)))
    np.testing.assert_allclose(d, closed_form(PTS), atol=1e-12)
    normals = np.asarray(jax.vmap(jax.grad(lambda x: signed_distance(node, params, x)))(
        jnp.asarray(PTS)))
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-9)
    # Normal = direction of steepest increase: a small step along it adds exactly its length
    # (away from medial axes, where the field has a kink).
    h = 1e-7
    step = np.asarray(signed_distance(node, params, jnp.asarray(PTS + h * normals)))
    np.testing.assert_allclose(step - d, h, atol=1e-11)


def test_surface_errors_name_the_path():
    with pytest.raises(ModelError, match=r"surface\.radius: must be a finite number > 0; got -1"):
        compile_surface({"type": "sphere", "center": [0, 0, 0], "radius": -1}, key="s",
                        length_scale=MM)
    with pytest.raises(ModelError, match=r"surface\.type: must be one of"):
        compile_surface({"type": "cone"}, key="s", length_scale=MM)
    with pytest.raises(ModelError, match=r"surface\.colour: unknown field"):
        compile_surface({"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1],
                         "colour": "red"}, key="s", length_scale=MM)


# ------------------------------------------------------------------ closed-form pairs --

BALL = {"type": "sphere", "center": [0, 0, 0], "radius": 20}


@pytest.fixture(scope="module")
def sphere_on_plane():
    return _energy_fn(_spec(BALL, {"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1]}))


@pytest.mark.parametrize("load_n", [50.0, 900.0, 3000.0])
def test_sphere_on_plane_point_law_equilibrium(sphere_on_plane, load_n):
    static, params, poses, energy = sphere_on_plane
    # Ball pressed down by load_n: the contact pushes up with -dE/dz = load_n.
    x = _equilibrium(energy, jnp.array([0, 0, -load_n, 0, 0, 0]), [0, 0, 0.018, 0, 0, 0],
                     free=(2,))
    overlap = 0.020 - float(x[2])
    # Independent 1-D solve of load = k δ^τ in mm, N.
    expected_mm = brentq(lambda d: K_SEED * d**TAU - load_n, 0.0, 10.0, xtol=1e-14)
    assert overlap / MM == pytest.approx(expected_mm, rel=1e-8)
    resultant, normal = contact_forces(static, params, *poses(x))
    np.testing.assert_allclose(resultant[0], [0, 0, -load_n], atol=1e-6)  # on the ground
    assert float(normal[0]) == pytest.approx(load_n, rel=1e-8)
    assert float(contact_reports(static, params, *poses(x))[0]) == pytest.approx(overlap)


DISH = {"type": "sphere", "center": [0, 0, 0], "radius": 37.2, "invert": True}
CONDYLE = {"type": "sphere", "center": [0, 0, 0], "radius": 36}


@pytest.fixture(scope="module")
def sphere_in_dish():
    return _energy_fn(_spec(CONDYLE, DISH))


@pytest.mark.parametrize("direction", [[0, 0, -1], [0.3, -0.2, -1.0]])
def test_sphere_in_dish_point_law_equilibrium(sphere_in_dish, direction):
    static, params, poses, energy = sphere_in_dish
    load_n = 700.0
    u = np.asarray(direction) / np.linalg.norm(direction)
    x = _equilibrium(energy, jnp.concatenate([jnp.asarray(load_n * u), jnp.zeros(3)]),
                     [*(2.5e-3 * u), 0, 0, 0])
    # Closed form: the ball seats along the load, |c - c_dish| = R_dish - r + δ.
    delta_mm = brentq(lambda d: K_SEED * d**TAU - load_n, 0.0, 10.0, xtol=1e-14)
    offset_mm = np.asarray(x[:3]) / MM
    assert np.linalg.norm(offset_mm) == pytest.approx(37.2 - 36 + delta_mm, rel=1e-9)
    np.testing.assert_allclose(offset_mm / np.linalg.norm(offset_mm), u, atol=1e-9)
    _, normal = contact_forces(static, params, *poses(x))
    assert float(normal[0]) == pytest.approx(load_n, rel=1e-8)


def test_patellar_dome_in_trochlear_groove_inverted_torus():
    # Groove: sagittal radius 37.7 mm at its floor (AMMR Grand Challenge 6 trochlea,
    # data/tka_implant_geometry.csv), coronal radius 30 mm (ASSUMPTION); the femur is the
    # complement of a torus tube (R = 37.7 + 30, r = 30) about the flexion axis x.
    # Dome: sphere of 25 mm (ASSUMPTION). Closed form: seated on the groove midplane with
    # its centre r - a + δ from the tube's core circle, δ = (F/k)^(1/τ).
    floor, r_c, a, load_n = 37.7, 30.0, 25.0, 400.0
    groove = {"type": "torus", "center": [0, 0, 0], "axis": [1, 0, 0],
              "major_radius": floor + r_c, "minor_radius": r_c, "invert": True}
    energy = _Energy(_spec({"type": "sphere", "center": [0, 0, 0], "radius": a}, groove))
    start = (floor + r_c - (r_c - a) - 1.0) * MM
    x = _equilibrium(energy, jnp.array([0, 0, -load_n, 0, 0, 0]), [1e-3, 0, start, 0, 0, 0],
                     free=(0, 2))
    delta_mm = brentq(lambda d: K_SEED * d**TAU - load_n, 0.0, 10.0, xtol=1e-14)
    assert float(x[0]) == pytest.approx(0.0, abs=1e-12)
    assert float(x[2]) / MM == pytest.approx(floor + r_c - (r_c - a + delta_mm), rel=1e-10)


def test_post_sphere_against_capped_cylinder_cam():
    # Cam: capped cylinder about the flexion axis x (radius 8 mm, 20 mm long; ASSUMPTION);
    # post edge: a sphere of 5 mm on the other body, pushed onto the cam along -y.
    cam = {"type": "cylinder", "center": [0, 0, 0], "axis": [1, 0, 0], "radius": 8,
           "half_length": 10}
    energy = _Energy(_spec({"type": "sphere", "center": [0, 0, 0], "radius": 5}, cam))
    load_n = 300.0
    x = _equilibrium(energy, jnp.array([0, -load_n, 0, 0, 0, 0]), [0.004, 0.0125, 0, 0, 0, 0],
                     free=(1,))
    delta_mm = brentq(lambda d: K_SEED * d**TAU - load_n, 0.0, 10.0, xtol=1e-14)
    assert float(x[1]) / MM == pytest.approx(8 + 5 - delta_mm, rel=1e-10)
    # Beyond the cap the sphere misses the cam.
    assert float(energy(jnp.array([0.016, 0.0125, 0, 0, 0, 0]))) == 0.0


def test_two_condyles_on_a_whole_insert_share_the_load():
    # Insert: top plane at 12 mm ∩ two inverted dish spheres (R 37.2 mm, centres 47.5 mm
    # apart; CAMS inlay, data/tka_implant_geometry.csv); condyles: a union of two spheres
    # (R 36 mm). A symmetric vertical load splits evenly: δ = (F/2k)^(1/τ) on each side.
    insert = {"type": "intersection", "parts": [
        {"type": "plane", "point": [0, 0, 12], "normal": [0, 0, 1]},
        {"type": "sphere", "center": [-23.75, 0, 37.2], "radius": 37.2, "invert": True},
        {"type": "sphere", "center": [23.75, 0, 37.2], "radius": 37.2, "invert": True}]}
    condyles = {"type": "union", "parts": [
        {"type": "sphere", "center": [-23.75, 0, 36], "radius": 36},
        {"type": "sphere", "center": [23.75, 0, 36], "radius": 36}]}
    energy = _Energy(_spec(condyles, insert))
    load_n = 800.0
    x = _equilibrium(energy, jnp.array([0, 0, -load_n, 0, 0, 0]), [1e-4, -2e-4, -1e-3, 0, 0, 0],
                     free=(0, 1, 2))
    delta_mm = brentq(lambda d: K_SEED * d**TAU - load_n / 2, 0.0, 10.0, xtol=1e-14)
    np.testing.assert_allclose(np.asarray(x[:2]), 0.0, atol=1e-12)
    # Condyle centres sink 1.2 + δ below the dish centres: the femur moves down by δ.
    assert float(x[2]) / MM == pytest.approx(-delta_mm, rel=1e-10)


def test_clipped_sphere_counts_only_inside_its_clip_region():
    # A sphere clipped to its lower half (z <= 0 in the ball frame) touches a plane below
    # it, but not a plane above it (its contact point would be on the removed half).
    half = {"type": "intersection", "parts": [
        BALL, {"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1]}]}
    below = _energy_fn(_spec(half, {"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1]}))
    above = _energy_fn(_spec(half, {"type": "plane", "point": [0, 0, 0], "normal": [0, 0, -1],
                                    "invert": False}))
    x_below = jnp.array([0, 0, 0.0195, 0, 0, 0])
    x_above = jnp.array([0, 0, -0.0195, 0, 0, 0])
    assert float(below[3](x_below)) > 0
    assert float(above[3](x_above)) == 0.0


def _j_condyle(r1=36.0, r2=18.0, theta_t=math.pi / 3):
    """Distal arc r1 and posterior arc r2 of a J-curve condyle, tangent at theta_t from the
    distal direction (-z) towards posterior (-y); both clipped by the plane through the
    distal centre and the tangency line (ML axis x)."""
    d_t = np.array([0.0, -math.sin(theta_t), -math.cos(theta_t)])
    n = np.cross([1.0, 0.0, 0.0], d_t)  # normal of the clip plane, towards distal
    c2 = (r1 - r2) * d_t
    distal = {"type": "intersection", "parts": [
        {"type": "sphere", "center": [0, 0, 0], "radius": r1},
        {"type": "plane", "point": [0, 0, 0], "normal": (-n).tolist()}]}
    posterior = {"type": "intersection", "parts": [
        {"type": "sphere", "center": c2.tolist(), "radius": r2},
        {"type": "plane", "point": [0, 0, 0], "normal": n.tolist()}]}
    return {"type": "union", "parts": [distal, posterior]}


@pytest.mark.parametrize("flexion_deg", [0.0, 30.0, 59.0, 61.0, 90.0, 110.0])
def test_j_curve_condyle_on_plane_follows_the_arc_in_contact(flexion_deg):
    # Closed form: below 60 deg the distal arc (R 36) touches, above it the posterior one
    # (R 18); the femur is placed so that the true overlap is 0.5 mm at every flexion.
    r1, r2, t = 36.0, 18.0, math.radians(60)
    phi, delta = math.radians(flexion_deg), 0.5
    z1 = r1 - delta if phi < t else r2 + (r1 - r2) * math.cos(phi - t) - delta
    energy = _j_energy()
    x = jnp.array([0.0, 0.0, z1 * MM, phi, 0.0, 0.0])
    k_si = stiffness_to_si(K_SEED, TAU, MM)
    expected = k_si * (delta * MM) ** (TAU + 1) / (TAU + 1)
    assert float(energy(x)) == pytest.approx(expected, rel=1e-9)
    assert -float(energy.grad(x)[2]) == pytest.approx(K_SEED * delta**TAU, rel=1e-9)


@functools.lru_cache(maxsize=1)
def _j_energy():
    return _Energy(_spec(_j_condyle(), {"type": "plane", "point": [0, 0, 0],
                                        "normal": [0, 0, 1]}))


def _j_weights(surface_b, x, **clip):
    """Clip weights of the J-condyle's two arcs against ``surface_b`` at ball pose ``x``."""
    spec = _spec({**_j_condyle(), "blend": 1.0, **clip}, surface_b)
    static, params = compile_contacts(spec, BODIES, MM)
    _, ia, ib, _, _, clip, node_b = static[0]
    rot, pos = _Energy.poses(jnp.asarray(x))
    _, weight = point_overlaps(point_spheres(params, "c"), node_b, params, (rot[ia], pos[ia]),
                               (rot[ib], pos[ib]), **clip_options(clip))
    return np.asarray(weight)


@pytest.mark.parametrize("flexion_deg", [30.0, 59.5, 60.0, 60.5, 90.0])
def test_clip_axis_along_a_planes_normal_changes_nothing(flexion_deg):
    # On a plane the local normal is the plane's normal everywhere, so reading the clips
    # along that fixed axis gives the same energy and gradient, inside the blend too.
    plane = {"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1]}
    local = _Energy(_spec({**_j_condyle(), "blend": 1.0}, plane))
    fixed = _Energy(_spec({**_j_condyle(), "blend": 1.0, "clip_axis": [0, 0, 2]}, plane))
    x = jnp.array([0.1 * MM, -0.2 * MM, 35.5 * MM, math.radians(flexion_deg), 0.02, 0.01])
    assert float(fixed(x)) == pytest.approx(float(local(x)), rel=1e-12)
    np.testing.assert_allclose(fixed.grad(x), local.grad(x), rtol=1e-10, atol=1e-12)


def test_clip_axis_makes_the_clip_independent_of_translation():
    # The condyle's distal arc (R 36) 0.5 mm into a congruent dish (R 37.2), at the
    # tangency flexion (mid-blend). A 0.1 mm slide tilts the dish's local normal by
    # 0.1/1.7 rad, so a clip read along it moves 36 x 0.1/1.7 = 2 mm, two blend widths;
    # along a fixed axis the contact point in the femur depends on orientation only.
    dish = {"type": "sphere", "center": [0, 0, 0], "radius": 37.2, "invert": True}
    pose = np.array([0.0, 0.0, -1.7 * MM, math.radians(60.0), 0.0, 0.0])
    slid = pose + np.array([0.0, 0.1 * MM, 0.0, 0.0, 0.0, 0.0])
    fixed = [_j_weights(dish, x, clip_axis=[0, 0, 1]) for x in (pose, slid)]
    local = [_j_weights(dish, x) for x in (pose, slid)]
    np.testing.assert_array_equal(fixed[0], fixed[1])
    assert 0.0 < fixed[0][0] < 1.0   # mid-blend, so a change would show
    # Read along the local normal, the same slide takes the distal arc from mid-blend
    # through the blend's edge (more than half a blend width).
    assert local[0][0] == pytest.approx(0.5, abs=1e-6) and local[1][0] == 1.0


def test_clip_axis_errors_name_the_field():
    plane = {"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1]}
    for bad in ([0, 0, 0], [0, 1], "up"):
        with pytest.raises(ModelError) as err:
            compile_contacts(_spec({**_j_condyle(), "clip_axis": bad}, plane), BODIES, MM)
        assert str(err.value) == (
            "<model>: contacts.c.surface_a.clip_axis: must be a nonzero direction [x, y, z] "
            f"in body_b's frame, with method point; got {bad!r}")


@pytest.mark.parametrize("flexion_deg", [0.0, 30.0, 59.0, 60.0, 61.0, 90.0, 110.0])
def test_j_curve_condyle_as_one_cap_solid_on_plane_follows_the_arc_in_contact(flexion_deg):
    # The closed form of the gate test above, with the arcs as one solid (clip: cap): one
    # contact whose overlap is the J-curve's true 0.5 mm at every flexion, the tangency too.
    r1, r2, t = 36.0, 18.0, math.radians(60)
    phi, delta = math.radians(flexion_deg), 0.5
    z1 = r1 - delta if phi < t else r2 + (r1 - r2) * math.cos(phi - t) - delta
    energy = _Energy(_spec({**_j_condyle(), "clip": "cap"},
                           {"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1]}))
    x = jnp.array([0.0, 0.0, z1 * MM, phi, 0.0, 0.0])
    k_si = stiffness_to_si(K_SEED, TAU, MM)
    assert float(energy(x)) == pytest.approx(k_si * (delta * MM) ** (TAU + 1) / (TAU + 1),
                                             rel=1e-9)
    assert -float(energy.grad(x)[2]) == pytest.approx(K_SEED * delta**TAU, rel=1e-9)


def _deepest_by_search(centre, radius, point, normal, dish_centre, dish_radius):
    """Brute force: the deepest point of ball ∩ {(x - point)·normal <= 0} in a spherical
    dish, by a 1-degree grid over the sphere refined to 0.005 degrees, and a 0.001-degree
    grid over the clip circle (numpy; the candidates of a convex depth's maximum)."""
    def depth(x):
        return np.linalg.norm(x - dish_centre, axis=-1) - dish_radius

    def on_sphere(th, ph):
        return centre + radius * np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph),
                                           np.cos(th)], axis=-1)

    th, ph = np.meshgrid(np.radians(np.arange(0, 180.5, 1.0)), np.radians(np.arange(0, 360, 1.0)))
    best = -np.inf
    for _ in range(2):
        x = on_sphere(th, ph)
        d = np.where((x - point) @ normal <= 0, depth(x), -np.inf)
        i = np.unravel_index(np.argmax(d), d.shape)
        best = max(best, d[i])
        t0, p0 = th[i], ph[i]
        th, ph = np.meshgrid(t0 + np.radians(np.arange(-2, 2, 0.005)),
                             p0 + np.radians(np.arange(-2, 2, 0.005)))
    offset = (centre - point) @ normal
    o, rho = centre - offset * normal, math.sqrt(max(radius**2 - offset**2, 0.0))
    e1 = np.cross(normal, [1.0, 0.0, 0.0] if abs(normal[0]) < 0.9 else [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(normal, e1)
    a = np.radians(np.arange(0, 360, 0.001))[:, None]
    return max(best, depth(o + rho * (np.cos(a) * e1 + np.sin(a) * e2)).max())


@pytest.mark.parametrize("pose", [
    (0.0, 0.0, -1.7, 60.0, 0.0, 0.0), (0.0, 0.4, -1.7, 60.0, 0.0, 0.0),
    (0.0, -0.4, -1.7, 60.0, 0.0, 0.0), (1.5, 0.2, -1.6, 58.0, 3.0, 0.0),
    (-2.0, -0.3, -1.8, 62.0, -4.0, 5.0), (0.5, 0.0, -1.5, 95.0, 2.0, -3.0)])
def test_cap_overlap_is_the_deepest_point_of_the_clipped_spheres(pose):
    # Independent check of clip: cap in a congruent dish (R 37.2 against the condyle's
    # R 36 / 18): its overlap equals a brute-force search of the J-curve solid's deepest
    # point, off the midline (ML shift, VV and IE turns) and across the tangency (60 deg).
    from ligsim.contact.pairs import cap_overlaps

    x_mm, y_mm, z_mm, flex, vv, ie = pose   # mm, and a rotation vector in degrees
    dish = {"type": "sphere", "center": [0, 0, 0], "radius": 37.2, "invert": True}
    static, params = compile_contacts(_spec({**_j_condyle(), "clip": "cap"}, dish), BODIES, MM)
    x = jnp.array([x_mm * MM, y_mm * MM, z_mm * MM, *np.radians([flex, vv, ie])])
    rot, pos = _Energy.poses(x)
    spheres = point_spheres(params, "c")
    got, _ = cap_overlaps(spheres, static[0][6], params, (rot[1], pos[1]), (rot[0], pos[0]))
    r, p = np.asarray(rot[1]), np.asarray(pos[1])
    for i in range(2):
        centre = r @ np.asarray(spheres["centers"][i]) + p
        point = r @ np.asarray(spheres["gate_point"][i, 0]) + p
        normal = r @ np.asarray(spheres["gate_normal"][i, 0])
        want = _deepest_by_search(centre / MM, float(spheres["radii"][i]) / MM, point / MM,
                                  normal, np.zeros(3), 37.2)
        assert float(got[i]) / MM == pytest.approx(want, abs=2e-5)


def test_cap_energy_is_convex_where_the_gate_blend_folds():
    # The distal arc 0.5 mm into a congruent dish at the tangency flexion, slid +-3 mm
    # along AP: the cap energy's second differences stay positive; the gate blend's do
    # not (the fold that stalled knee-tka-passive, session 13).
    dish = {"type": "sphere", "center": [0, 0, 0], "radius": 37.2, "invert": True}
    ys = np.linspace(-3.0, 3.0, 301) * MM

    def second_differences(surface_a):
        e = _Energy(_spec(surface_a, dish))
        v = np.array([float(e(jnp.array([0.0, y, -1.7 * MM, math.radians(60.0), 0, 0])))
                      for y in ys])
        return np.diff(v, 2) / (ys[1] - ys[0]) ** 2

    assert second_differences({**_j_condyle(), "clip": "cap"}).min() > 0
    assert second_differences({**_j_condyle(), "blend": 1.0}).min() < 0


def test_smooth_max_is_the_maximum_outside_its_width_and_smooth_inside():
    from ligsim.contact.pairs import smooth_max

    w = 0.6
    assert float(smooth_max(jnp.array([1.0, 0.3]), w)) == 1.0            # gap 0.7 > w
    assert float(smooth_max(jnp.array([1.0, 1.0]), w)) == pytest.approx(1.0 + w / 6)
    assert float(smooth_max(jnp.array([1.0, 0.3]), 0.0)) == 1.0
    # Symmetric where equal (each side weighs 1/2), and C1 at the band's edge.
    np.testing.assert_allclose(jax.grad(smooth_max)(jnp.array([1.0, 1.0]), w), [0.5, 0.5])
    edge = [np.asarray(jax.grad(smooth_max)(jnp.array([1.0, 1.0 - w + e]), w))
            for e in (1e-9, -1e-9)]
    np.testing.assert_allclose(edge[0], edge[1], atol=1e-8)


def test_clip_errors_name_the_field():
    plane = {"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1]}
    path = "<model>: contacts.c.surface_a"
    cases = [
        ({**_j_condyle(), "clip": "soft"},
         f"{path}.clip: must be one of gate, cap (cap with method point); got 'soft'"),
        ({**_j_condyle(), "clip": "cap", "clip_axis": [0, 0, 1]},
         f"{path}.clip_axis: applies to clip gate, not cap; got [0, 0, 1]"),
        ({"type": "intersection", "clip": "cap", "parts": [
            BALL, {"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1]},
            {"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0]}]},
         f"{path}: clip cap takes at most one clip plane per sphere; got 2"),
    ]
    for surface, text in cases:
        with pytest.raises(ModelError) as err:
            compile_contacts(_spec(surface, plane), BODIES, MM)
        assert str(err.value) == text


# -------------------------------------------------------------------- pressure method --


@pytest.fixture(scope="module")
def pressure_sphere_on_plane():
    k_p = 2.0e3  # N/mm^(2+τ), i.e. MPa per mm^τ
    spec = _pressure_spec({**BALL, "sample_spacing": 0.25},
                          {"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1]}, k_p)
    static, params = compile_contacts(spec, BODIES, MM)
    params = {k: jnp.asarray(v) for k, v in params.items()}
    return k_p, static, params


def test_samples_cover_the_area():
    node, params, _ = _compiled({"type": "torus", "center": [0, 0, 0], "axis": [0, 0, 1],
                                 "major_radius": 15, "minor_radius": 5})
    _, w = sample_surface(node, params, 0.5 * MM)
    assert w.sum() == pytest.approx(4 * math.pi**2 * 15e-3 * 5e-3, rel=1e-9)
    node, params, _ = _compiled(BALL)
    x, w = sample_surface(node, params, 0.5 * MM)
    assert w.sum() == pytest.approx(4 * math.pi * 0.02**2, rel=1e-12)
    np.testing.assert_allclose(np.linalg.norm(x, axis=1), 0.02, atol=1e-15)


def test_pressure_sphere_on_plane_against_archimedes(pressure_sphere_on_plane):
    k_p, static, params = pressure_sphere_on_plane
    k_si = k_p / MM ** (TAU + 2)
    rot = jnp.stack([jnp.eye(3)] * 2)
    energy = jax.jit(lambda z: contact_energy(
        static, params, rot, jnp.stack([jnp.zeros(3), jnp.array([0.0, 0.0, z])])))
    for delta in (0.3 * MM, 0.8 * MM):
        force = -float(jax.grad(energy)(0.020 - delta))
        # A cap of height δ has area 2πRδ: ∫ k d^τ dA = 2πR k δ^(τ+1)/(τ+1).
        expected = 2 * math.pi * 0.020 * k_si * delta ** (TAU + 1) / (TAU + 1)
        assert sphere_plane_pressure_force(delta, 0.020, k_si, TAU) == pytest.approx(expected)
        assert force == pytest.approx(expected, rel=0.02)


def test_pressure_sphere_in_dish_against_quadrature():
    k_p, r, big = 2.0e3, 36.0, 37.2
    spec = _pressure_spec({**CONDYLE, "sample_spacing": 0.25}, DISH, k_p)
    static, params = compile_contacts(spec, BODIES, MM)
    params = {k: jnp.asarray(v) for k, v in params.items()}
    rot = jnp.stack([jnp.eye(3)] * 2)
    e = 1.2 + 0.6  # mm: centre offset, 0.6 mm overlap
    force_z = -float(jax.grad(lambda z: contact_energy(
        static, params, rot, jnp.stack([jnp.zeros(3), jnp.array([0.0, 0.0, z])])))(-e * MM))
    # Continuous model: surface point at polar angle θ from the bottom lies ρ(θ) from the
    # dish centre; its depth ρ - R pushes along (x - c_dish)/ρ, whose z-part is -(e + r cosθ)/ρ.
    rho = lambda th: math.sqrt(r * r + e * e + 2 * e * r * math.cos(th))  # noqa: E731
    k_mm = k_p  # N/mm^(2+τ) with lengths in mm gives N
    lim = math.acos((big**2 - r * r - e * e) / (2 * e * r))
    integral = quad(lambda th: k_mm * (rho(th) - big) ** TAU * (e + r * math.cos(th))
                    / rho(th) * 2 * math.pi * r * r * math.sin(th), 0.0, lim, limit=200)[0]
    assert force_z == pytest.approx(integral, rel=0.02)


# ------------------------------------------------------------------------------ meshes --


def _stl(tmp_path, mesh, name):
    path = tmp_path / name
    mesh.export(path)
    return str(path)


@pytest.fixture(scope="module")
def mesh_files(tmp_path_factory):
    trimesh = pytest.importorskip("trimesh")
    tmp = tmp_path_factory.mktemp("meshes")
    return {
        "sphere": _stl(tmp, trimesh.creation.icosphere(subdivisions=4, radius=10.0), "s.stl"),
        "box": _stl(tmp, trimesh.creation.box(extents=[30.0, 20.0, 10.0]), "b.stl"),
    }


def _field(node):
    sdf = jax.jit(lambda p, x: signed_distance(node, p, x))
    normal = jax.jit(jax.vmap(jax.grad(lambda y, p: signed_distance(node, p, y)), (0, None)))
    return sdf, lambda p, x: normal(x, p)


@pytest.mark.parametrize("name, analytic, spacing", [
    ("sphere", {"type": "sphere", "center": [0, 0, 0], "radius": 10}, 0.5),
    ("box", {"type": "box", "center": [0, 0, 0], "half_extents": [15, 10, 5]}, 0.5),
])
def test_mesh_sdf_matches_analytic_surface(mesh_files, name, analytic, spacing):
    mesh_node, mesh_params, _ = _compiled({"type": "mesh", "file": mesh_files[name],
                                           "spacing": spacing})
    node, params, _ = _compiled(analytic)
    rng = np.random.default_rng(1)
    x = jnp.asarray(rng.uniform(-0.017, 0.017, size=(2000, 3)))
    (sdf_m, n_m), (sdf_a, n_a) = _field(mesh_node), _field(node)
    exact = np.asarray(sdf_a(params, x))
    approx = np.asarray(sdf_m(mesh_params, x))
    g_mesh, g_exact = np.asarray(n_m(mesh_params, x)), np.asarray(n_a(params, x))
    h = spacing * MM
    near = np.abs(exact) < 2 * MM  # the band where contact happens
    if name == "sphere":
        # Trilinear error ~ h²/(8R), facet sagitta of subdivision 4 ~ 0.01 mm.
        smooth = near
        assert np.max(np.abs(approx - exact)[near]) < 0.1 * h
    else:
        # Where one face decides the distance in a whole cell the field is linear, which
        # trilinear interpolation reproduces; across edges and medial planes the field has
        # kinks, where a 1-Lipschitz field interpolates to within half a cell diagonal.
        q = np.sort(np.abs(np.asarray(x)) - np.array([15, 10, 5]) * MM, axis=1)
        smooth = near & (q[:, 1] < -2 * h) & (q[:, 2] - q[:, 1] > 2 * h)
        assert smooth.sum() > 100
        np.testing.assert_allclose(approx[smooth], exact[smooth], atol=1e-12)
        assert np.max(np.abs(approx - exact)[near]) < 0.5 * math.sqrt(3) * h
    cos = np.sum(g_mesh * g_exact, axis=1)[smooth] / np.linalg.norm(g_mesh[smooth], axis=1)
    assert np.median(cos) > 0.999
    assert np.min(cos) > 0.98


@pytest.mark.parametrize("interpolation", ["linear", "cubic"])
def test_mesh_gradient_across_grid_planes(mesh_files, interpolation):
    # Trilinear interpolation has a kink across every grid plane; Catmull-Rom is C1.
    node, params, _ = _compiled({"type": "mesh", "file": mesh_files["sphere"], "spacing": 0.5,
                                 "interpolation": interpolation})
    origin, h = np.asarray(params["s.origin"]), float(params["s.spacing"])
    rng = np.random.default_rng(2)
    x = rng.normal(size=(300, 3))
    x *= (0.010 + rng.uniform(-1e-3, 1e-3, 300))[:, None] / np.linalg.norm(x, axis=1)[:, None]
    x[:, 0] = origin[0] + np.round((x[:, 0] - origin[0]) / h) * h  # on a grid plane
    _, normal = _field(node)
    eps = np.array([1e-9 * h, 0, 0])
    jump = np.linalg.norm(np.asarray(normal(params, jnp.asarray(x + eps)))
                          - np.asarray(normal(params, jnp.asarray(x - eps))), axis=1)
    sdf, _ = _field(node)
    err = np.abs(np.asarray(sdf(params, jnp.asarray(x))) - (np.linalg.norm(x, axis=1) - 0.010))
    assert np.max(err) < 0.1 * h
    if interpolation == "cubic":
        assert np.max(jump) < 1e-6
    else:
        assert np.max(jump) > 1e-3


def test_mesh_without_trimesh_names_the_extra(tmp_path, monkeypatch):
    from ligsim.io import mesh

    path = tmp_path / "part.stl"
    path.write_text("solid empty\nendsolid empty\n")
    monkeypatch.setitem(sys.modules, "trimesh", None)
    mesh._read_cached.cache_clear()
    with pytest.raises(ImportError, match=r"ligsim\[mesh\]"):
        read_mesh(path, path="surface.file")
    doc = {"contacts": {"c": {"surface_a": BALL, "surface_b": {
        "type": "union", "parts": [BALL, {"type": "mesh", "file": "nope.stl"}]}}}}
    with pytest.raises(ModelError) as err:
        read_meshes(doc, base_dir=tmp_path, source="m.yaml")
    assert str(err.value) == (f"m.yaml: contacts.c.surface_b.parts.1.file: mesh file not "
                              f"found; got {str(tmp_path / 'nope.stl')!r}")


def test_mesh_surface_without_arrays_is_refused_in_one_line():
    # contact/ opens no file: a mesh surface whose arrays were not read names itself.
    mesh = {"type": "mesh", "file": "part.stl"}
    with pytest.raises(ModelError) as err:
        compile_contacts(_spec(BALL, {"type": "union", "parts": [BALL, mesh]}), BODIES, MM,
                         source="m.yaml")
    assert str(err.value) == (
        "m.yaml: contacts.c.surface_b.parts.1: mesh surface has no vertex and face arrays "
        "(mesh files are read by ligsim.load_model or ligsim.io.mesh.read_meshes, then "
        "Model.from_spec(doc, meshes=...)); got 'part.stl'")
    empty = {"part.stl": (np.zeros((0, 3)), np.zeros((0, 3), int))}
    with pytest.raises(ModelError, match=r"^m\.yaml: surface: mesh has no triangles; got "):
        compile_surface(mesh, key="s", length_scale=MM, meshes=empty, source="m.yaml")


def test_sphere_on_mesh_box_matches_closed_form(mesh_files):
    mesh = {"type": "mesh", "file": mesh_files["box"], "spacing": 1.0}
    _, _, _, energy = _energy_fn(_spec(BALL, mesh))
    load_n = 900.0
    x = _equilibrium(energy, jnp.array([0, 0, -load_n, 0, 0, 0]), [0, 0, 0.0245, 0, 0, 0],
                     free=(2,))
    expected_mm = brentq(lambda d: K_SEED * d**TAU - load_n, 0.0, 10.0, xtol=1e-14)
    overlap_mm = (5 * MM + 0.020 - float(x[2])) / MM
    # The box top is planar, where trilinear interpolation is exact.
    assert overlap_mm == pytest.approx(expected_mm, rel=1e-6)


# --------------------------------------------------------------------------- derivatives --


@pytest.mark.parametrize("z_mm", [20.0, 20.0 - 1e-9, 20.0 + 1e-9, 19.5])
def test_gradients_finite_at_and_near_first_touch(sphere_on_plane, pressure_sphere_on_plane,
                                                  z_mm):
    _, _, _, energy = sphere_on_plane
    x = jnp.array([0.0, 0.0, z_mm * MM, 0.01, -0.02, 0.0])
    for f in (energy, energy.grad, energy.hessian):
        assert np.all(np.isfinite(np.asarray(f(x))))
    _, static, params = pressure_sphere_on_plane
    rot = jnp.stack([jnp.eye(3)] * 2)
    e = lambda z: contact_energy(static, params, rot,  # noqa: E731
                                 jnp.stack([jnp.zeros(3), jnp.array([0.0, 0.0, z])]))
    for f in (e, jax.grad(e), jax.grad(jax.grad(e))):
        assert np.isfinite(float(f(z_mm * MM)))


def test_force_is_minus_energy_gradient_by_finite_differences():
    # A torus (sampled, pressure) in a union of two dishes, at a general tilted pose.
    torus = {"type": "torus", "center": [0, 0, 0], "axis": [1, 0, 0], "major_radius": 10,
             "minor_radius": 20, "sample_spacing": 0.5}
    dishes = {"type": "intersection", "parts": [
        {"type": "sphere", "center": [-20, 0, 40], "radius": 37, "invert": True},
        {"type": "sphere", "center": [20, 0, 40], "radius": 37, "invert": True}]}
    spec = _pressure_spec(torus, dishes, 50.0)
    static, params = compile_contacts(spec, BODIES, MM)
    params = {k: jnp.asarray(v) for k, v in params.items()}

    def energy(x):
        rot = jnp.stack([jnp.eye(3), _rotvec(x[3:])])
        return contact_energy(static, params, rot, jnp.stack([jnp.zeros(3), x[:3]]))

    x0 = jnp.array([0.4e-3, -0.3e-3, 10.5e-3, 0.02, -0.01, 0.03])
    assert float(energy(x0)) > 0
    auto = np.asarray(jax.grad(energy)(x0))
    h = np.array([1e-7] * 3 + [1e-6] * 3)
    fd = np.array([(float(energy(x0.at[i].add(h[i]))) - float(energy(x0.at[i].add(-h[i]))))
                   / (2 * h[i]) for i in range(6)])
    np.testing.assert_allclose(auto, fd, rtol=1e-5, atol=1e-6 * np.max(np.abs(auto)))


def test_parameter_locations_convert_file_units():
    spec = _spec(BALL, {"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1]})
    loc = contact_parameter_locations(spec, MM, "mm")["contacts.c.stiffness"]
    assert loc[0] == "contact_stiffness" and loc[1] == (0,)
    assert K_SEED * loc[2] == pytest.approx(stiffness_to_si(K_SEED, TAU, MM))
    _, params = compile_contacts(spec, BODIES, MM)
    assert params["contact_stiffness"][0] == pytest.approx(K_SEED * loc[2])
