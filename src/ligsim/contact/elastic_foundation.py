r"""Elastic-foundation (EF) contact of a triangle mesh against a rigid or elastic surface.

Each face ``i`` of the casting mesh (body A) is an independent spring of the elastic layer
(Bei & Fregly 2004, Med Eng Phys 26(9):777–789, doi:10.1016/j.medengphy.2004.07.004; Smith,
Won Choi, Negrut & Thelen 2018, "Efficient computation of cartilage contact pressures within
dynamic simulations of movement", Comput Methods Biomech Biomed Eng Imaging Vis 6(5):491–498
— cited from memory, not verified here — as implemented in OpenSim JAM's
``Smith2018ArticularContactForce``, whose semantics were read from its source). Its
proximity :math:`d_i` into the target (body B) comes from :mod:`~ligsim.contact.proximity`;
its pressure from the layer's modulus
:math:`K = E(1-\nu)/((1+\nu)(1-2\nu))` (:func:`foundation_modulus`) and thickness ``h``:

``linear``
    :math:`p = K\,d/h`, energy density :math:`W = K d^2/(2h)`.
``nonlinear`` (Blankevoort et al. 1991, J Biomech 24:1019–1031)
    :math:`p = -K\ln(1 - d/h)`, :math:`W = K[(h-d)\ln(1-d/h) + d]`. The law is singular at
    ``d = h``; beyond :data:`NONLINEAR_LIMIT` · h it continues along its tangent (C¹), a
    rule fixed before any result was seen.
``nonlinear_series`` (Smith 2018 without the lumped model)
    two nonlinear layers ``(K_a, K_b)``, ``(h_a, h_b)`` under one pressure, sharing the
    depth: :math:`d = \sum_i h_i(1 - e^{-p/K_i})`, solved for ``p`` by Newton (monotone
    from ``p = 0``, fixed iteration count, differentiable); energy :math:`\sum_i W_i(d_i)`.
    Beyond :data:`NONLINEAR_LIMIT` · (h_a + h_b) it continues along its tangent.
``linear_series`` (the same without the lumped model, linear)
    two linear layers under one pressure: :math:`p = d/(h_a/K_a + h_b/K_b)`,
    :math:`W = p\,d/2`; the form for per-face thicknesses, where the two layers cannot be
    folded into one modulus before the hit face is known.

Per-face layers (Smith 2018's ``use_variable_thickness``): ``thickness`` may be an array
over A's faces, and ``target_thickness`` an array over a mesh target's faces, read at the
face each ray hits. With a two-layer law the pair ``(h_a, h_b)`` is then
``(thickness, target_thickness[hit])``; with a one-layer law (the lumped model) the layer
is ``thickness + target_thickness[hit]`` thick.

Outputs per face: proximity, pressure, contact flag; per pair: contact area, energy
:math:`E = \sum_i A_i W(d_i)`, and the resultant on A two ways:

* *explicit* (Smith 2018): :math:`F = -\sum_i p_i A_i n_i` (ray) or
  :math:`\sum_i p_i A_i \nabla\mathrm{sdf}_B` (nearest), with the moment of the face forces
  about the ground origin (:func:`ef_contact`);
* *conservative*: :math:`-\partial E/\partial(\text{twist of A})` (:func:`ef_wrench`), what
  ligsim's equilibrium uses (forces as ``-dV/dq``), and the tangent as its autodiff
  derivative. In ``nearest`` mode the two are equal; in ``ray`` mode they are equal for
  a translation along the face normals and differ where the target's normal is tilted
  from the casting normal (at second order in the tilt, see tests).

Poses are ``(R (3, 3), p (3,))`` of each body in ground, as in :mod:`~ligsim.contact.pairs`.
Every function is pure ``jax.numpy``: ``jit``, ``vmap`` over poses and derivatives apply.

Targets (``target_kind``, ``target``):

* ``"mesh"``: a :class:`~ligsim.contact.proximity.TriangleGrid` (``query="ray"`` for ray
  mode, ``query="nearest"`` for nearest mode: a closed mesh, Simbody's inside rule);
* ``"sphere"``: ``{"center": (3,), "radius": ()}`` (ray or nearest);
* ``"plane"``: ``{"point": (3,), "normal": (3,)}``, solid behind the normal (ray or nearest);
* ``"sdf"``: ``{"node": Node, "params": dict}`` of :mod:`~ligsim.contact.surfaces`, any
  shape it knows (nearest only; ``node`` is static, so close over it before ``jit``).
"""

from __future__ import annotations

from typing import Any

import jax
import jax.numpy as jnp

from ligsim._errors import ModelError
from ligsim.contact.proximity import (
    FaceSet,
    TriangleGrid,
    nearest_depth,
    nearest_mesh,
    ray_mesh,
    ray_plane,
    ray_sphere,
)

__all__ = [
    "LAWS",
    "NONLINEAR_LIMIT",
    "ef_contact",
    "ef_energy",
    "ef_wrench",
    "energy_density",
    "foundation_modulus",
    "layer_thickness",
    "lumped_layers",
    "pressure",
    "proximities",
    "series_layers",
]

Array = Any
LAWS = ("linear", "nonlinear", "nonlinear_series", "linear_series")
MODES = ("ray", "nearest")
#: Fraction of the thickness beyond which the nonlinear law continues linearly.
NONLINEAR_LIMIT = 0.9


def foundation_modulus(elastic_modulus: Array, poisson_ratio: Array) -> Array:
    r"""Confined (oedometric) modulus :math:`E(1-\nu)/((1+\nu)(1-2\nu))` (Pa) of a layer."""
    nu = poisson_ratio
    return elastic_modulus * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu))


def lumped_layers(layer_a: tuple[float, float, float],
                  layer_b: tuple[float, float, float] | None = None) -> tuple[Array, Array]:
    """Smith 2018's lumped model of two layers ``(E Pa, ν, h m)``: mean E and ν, summed h.

    ``layer_b=None`` is a rigid target. Returns ``(K Pa, h m)`` for :func:`pressure`.
    (Without the lumped model, pass ``(K_a, K_b)``, ``(h_a, h_b)`` with the law
    ``nonlinear_series``.)
    """
    if layer_b is None:
        e, nu, h = layer_a
    else:
        e = 0.5 * (layer_a[0] + layer_b[0])
        nu = 0.5 * (layer_a[1] + layer_b[1])
        h = layer_a[2] + layer_b[2]
    return foundation_modulus(e, nu), h


def series_layers(layer_a: tuple[float, float, float],
                  layer_b: tuple[float, float, float]) -> tuple[Array, Array]:
    """Two linear layers in series: ``p = k_a k_b/(k_a + k_b) d`` with ``k = K/h`` (Pa/m).

    Returns ``(K, h)`` with ``h = h_a + h_b`` so that ``K d/h`` is that pressure (linear law
    only; Smith 2018's nonlinear series model needs a root solve per face, not provided).
    """
    ka = foundation_modulus(layer_a[0], layer_a[1]) / layer_a[2]
    kb = foundation_modulus(layer_b[0], layer_b[1]) / layer_b[2]
    h = layer_a[2] + layer_b[2]
    return ka * kb / (ka + kb) * h, h


def layer_thickness(faces: FaceSet, back: TriangleGrid, *, default: float,
                    min_thickness: float, max_thickness: float) -> Array:
    """Per-face layer thickness (m) from a cartilage mesh to its bone ("back") mesh.

    Smith 2018's ``use_variable_thickness``: the distance along each face's inward normal
    to the first bone triangle facing it, clipped to ``[min_thickness, max_thickness]``;
    ``default`` where no bone lies within ``max_thickness``. Both meshes in the same frame.
    """
    t, hit, _, _ = ray_mesh(back, jnp.asarray(faces.centroids), -jnp.asarray(faces.normals),
                            max_proximity=max_thickness, side="entry")
    return jnp.where(hit, jnp.clip(t, min_thickness, max_thickness), default)


def _check_law(law: str) -> None:
    if law not in LAWS:
        raise ModelError(f"elastic foundation: law: must be one of {', '.join(LAWS)}; "
                         f"got {law!r}")


_SERIES_ITERATIONS = 60


def _series_pressure(d: Array, ks: tuple[Array, Array], hs: tuple[Array, Array]) -> Array:
    """Pressure solving ``d = Σ h_i (1 - exp(-p/K_i))`` (``d`` below the total thickness).

    ``f(p)`` is increasing and concave, so Newton from ``p = 0`` rises monotonically to
    the root; a fixed count keeps it differentiable (the iterates' derivatives converge to
    the implicit derivative).
    """
    def step(_, p):
        e = [jnp.exp(-p / k) for k in ks]
        f = sum(h * (1.0 - ei) for h, ei in zip(hs, e, strict=True)) - d
        df = sum(h / k * ei for h, k, ei in zip(hs, ks, e, strict=True))
        return p - f / df

    return jax.lax.fori_loop(0, _SERIES_ITERATIONS, step, jnp.zeros_like(d))


def _series_energy(p: Array, ks: tuple[Array, Array], hs: tuple[Array, Array]) -> Array:
    total = jnp.zeros_like(p)
    for k, h in zip(ks, hs, strict=True):
        di = h * (1.0 - jnp.exp(-p / k))
        total = total + k * ((h - di) * jnp.log1p(-di / h) + di)
    return total


def _series(d: Array, modulus: Any, thickness: Any) -> tuple[Array, Array]:
    """Pressure and energy density of two nonlinear layers in series, C¹-continued."""
    ks, hs = tuple(modulus), tuple(thickness)
    dc = NONLINEAR_LIMIT * (hs[0] + hs[1])
    dm = jnp.minimum(d, dc)
    p = _series_pressure(dm, ks, hs)
    w = _series_energy(p, ks, hs)
    slope = 1.0 / sum(h / k * jnp.exp(-p / k) for h, k in zip(hs, ks, strict=True))
    extra = jnp.maximum(d - dc, 0.0)
    return p + slope * extra, w + p * extra + 0.5 * slope * extra * extra


def _compliance(modulus: Any, thickness: Any) -> Array:
    """``h_a/K_a + h_b/K_b`` (m/Pa) of two linear layers in series."""
    return sum(h / k for k, h in zip(tuple(modulus), tuple(thickness), strict=True))


def pressure(depth: Array, modulus: Array, thickness: Array, law: str = "linear") -> Array:
    """Pressure (Pa) of the layer at proximity ``depth`` (m); 0 where ``depth <= 0``.

    For ``nonlinear_series`` and ``linear_series``, ``modulus`` and ``thickness`` are pairs
    ``(a, b)``.
    """
    _check_law(law)
    d = jnp.maximum(depth, 0.0)
    if law == "nonlinear_series":
        return _series(d, modulus, thickness)[0]
    if law == "linear_series":
        return d / _compliance(modulus, thickness)
    if law == "linear":
        return modulus * d / thickness
    dc = NONLINEAR_LIMIT * thickness
    below = -modulus * jnp.log1p(-jnp.minimum(d, dc) / thickness)
    slope = modulus / (thickness - dc)
    return jnp.where(d <= dc, below, below + slope * (d - dc))


def energy_density(depth: Array, modulus: Array, thickness: Array,
                   law: str = "linear") -> Array:
    """Strain energy per unit area (J/m²), the integral of :func:`pressure` over the depth."""
    _check_law(law)
    d = jnp.maximum(depth, 0.0)
    if law == "nonlinear_series":
        return _series(d, modulus, thickness)[1]
    if law == "linear_series":
        return 0.5 * d * d / _compliance(modulus, thickness)
    h = thickness
    if law == "linear":
        return 0.5 * modulus * d * d / h
    dc = NONLINEAR_LIMIT * h
    dm = jnp.minimum(d, dc)
    below = modulus * ((h - dm) * jnp.log1p(-dm / h) + dm)
    pc = -modulus * jnp.log1p(-dc / h)
    slope = modulus / (h - dc)
    extra = jnp.maximum(d - dc, 0.0)
    return below + pc * extra + 0.5 * slope * extra * extra


def _to_target(faces: FaceSet, pose_a: tuple[Array, Array],
               pose_b: tuple[Array, Array]) -> tuple[Array, Array, Array, Array]:
    """Centroids and normals in ground, and in B's frame."""
    (ra, pa), (rb, pb) = pose_a, pose_b
    c_g = faces.centroids @ ra.T + pa
    n_g = faces.normals @ ra.T
    return c_g, n_g, (c_g - pb) @ rb, n_g @ rb


def proximities(faces: FaceSet, target_kind: str, target: Any, pose_a: tuple[Array, Array],
                pose_b: tuple[Array, Array], *, mode: str = "ray", min_proximity: float = 0.0,
                max_proximity: float | None = None) -> tuple[Array, Array, Array]:
    """Proximity of every face, and the direction of its force on A (ground).

    Returns
    -------
    depth : array, shape (n,), m; 0 where a face is not in contact
    in_contact : bool array, shape (n,)
    direction : array, shape (n, 3); unit direction of the face's force on A, in ground
        (``-n_i`` for rays, ``∇sdf_B`` for nearest points)
    """
    return _hits(faces, target_kind, target, pose_a, pose_b, mode, min_proximity,
                 max_proximity)[:3]


def _hits(faces: FaceSet, target_kind: str, target: Any, pose_a: tuple[Array, Array],
          pose_b: tuple[Array, Array], mode: str, min_proximity: float,
          max_proximity: float | None) -> tuple[Array, Array, Array, Array | None]:
    """:func:`proximities` and, for a mesh target in ray mode, the hit triangle of each face."""
    if mode not in MODES:
        raise ModelError(f"elastic foundation: mode: must be one of {', '.join(MODES)}; "
                         f"got {mode!r}")
    _, n_g, x, n_b = _to_target(faces, pose_a, pose_b)
    rb = pose_b[0]
    if mode == "ray":
        if max_proximity is None:
            raise ModelError("elastic foundation: max_proximity: ray mode needs the longest "
                             "ray (m); got None")
        kw: dict[str, Any] = {"min_proximity": min_proximity, "max_proximity": max_proximity}
        u = -n_b
        triangle = None
        if target_kind == "mesh":
            t, hit, _, triangle = ray_mesh(target, x, u, **kw)
        elif target_kind == "sphere":
            t, hit, _ = ray_sphere(target["center"], target["radius"], x, u, **kw)
        elif target_kind == "plane":
            t, hit, _ = ray_plane(target["point"], target["normal"], x, u, **kw)
        else:
            raise ModelError(f"elastic foundation: target kind: ray mode needs one of mesh, "
                             f"sphere, plane; got {target_kind!r}")
        return t, hit, -n_g, triangle
    if target_kind == "sphere":
        w = x - target["center"]
        r = jnp.linalg.norm(w, axis=-1)
        depth, grad = target["radius"] - r, w / jnp.maximum(r, 1e-300)[:, None]
    elif target_kind == "plane":
        depth = -((x - target["point"]) @ target["normal"])
        grad = jnp.broadcast_to(target["normal"], x.shape)
    elif target_kind == "sdf":
        depth, grad = nearest_depth(target["node"], target["params"], x)
    elif target_kind == "mesh":
        depth, _, grad = nearest_mesh(target, x)
    else:
        raise ModelError(f"elastic foundation: target kind: nearest mode needs one of mesh, "
                         f"sphere, plane, sdf; got {target_kind!r}")
    if max_proximity is not None:
        depth = jnp.where(depth <= max_proximity, depth, 0.0)
    inside = depth > min_proximity
    return jnp.where(inside, depth, 0.0), inside, grad @ rb.T, None


def _layers(thickness: Any, target_thickness: Array | None, triangle: Array | None,
            law: str) -> Any:
    """The thickness argument of :func:`pressure` once the hit faces of the target are known."""
    if target_thickness is None:
        return thickness
    if triangle is None:
        raise ModelError("elastic foundation: target_thickness: per-face target layers need "
                         "a mesh target in ray mode; got another target")
    h_b = jnp.asarray(target_thickness)[triangle]
    return (thickness, h_b) if law.endswith("_series") else thickness + h_b


def ef_energy(faces: FaceSet, target_kind: str, target: Any, pose_a: tuple[Array, Array],
              pose_b: tuple[Array, Array], *, modulus: Array, thickness: Array,
              law: str = "linear", mode: str = "ray", min_proximity: float = 0.0,
              max_proximity: float | None = None,
              target_thickness: Array | None = None) -> Array:
    r"""Elastic energy (J) of the layer, :math:`\sum_i A_i W(d_i)`.

    Arguments as :func:`ef_contact`.
    """
    depth, _, _, triangle = _hits(faces, target_kind, target, pose_a, pose_b, mode,
                                  min_proximity, max_proximity)
    h = _layers(thickness, target_thickness, triangle, law)
    return jnp.sum(faces.areas * energy_density(depth, modulus, h, law))


def ef_contact(faces: FaceSet, target_kind: str, target: Any, pose_a: tuple[Array, Array],
               pose_b: tuple[Array, Array], *, modulus: Array, thickness: Array,
               law: str = "linear", mode: str = "ray", min_proximity: float = 0.0,
               max_proximity: float | None = None,
               target_thickness: Array | None = None) -> dict[str, Array]:
    """Per-face and resultant outputs of one EF pair at one pose (explicit face forces).

    Parameters
    ----------
    faces : FaceSet
        The casting mesh of body A (:func:`~ligsim.contact.proximity.face_set`).
    target_kind, target
        Body B's surface (see the module docstring), in B's frame.
    pose_a, pose_b : (R (3, 3), p (3,))
        Poses in ground.
    modulus, thickness : float, array (n,) or pairs
        ``K`` (Pa) and ``h`` (m) of the layer (:func:`lumped_layers`); pairs ``(a, b)``
        for the ``*_series`` laws (then ``thickness`` is A's alone when ``target_thickness``
        is given); ``h`` may be per face of A.
    law, mode : str
        One of :data:`LAWS`; ``ray`` or ``nearest``.
    min_proximity, max_proximity : float
        Range of accepted proximities, m (``max`` required for rays).
    target_thickness : array (m,), optional
        Layer thickness of each face of a mesh target (m), read at each ray's hit face
        (ray mode; see the module docstring).

    Returns
    -------
    dict
        ``depth`` (n,) m, ``pressure`` (n,) Pa, ``in_contact`` (n,) bool, ``contact_area`` ()
        m², ``energy`` () J, ``force`` (3,) N on A in ground, ``moment`` (3,) N·m on A about
        the ground origin, ``center_of_pressure`` (3,) m (pressure-weighted mean of the
        contacting centroids, ground; NaN without contact).
    """
    depth, contact, direction, triangle = _hits(faces, target_kind, target, pose_a, pose_b,
                                                mode, min_proximity, max_proximity)
    thickness = _layers(thickness, target_thickness, triangle, law)
    c_g = faces.centroids @ pose_a[0].T + pose_a[1]
    p = jnp.where(contact, pressure(depth, modulus, thickness, law), 0.0)
    f = (p * faces.areas)[:, None] * direction
    weight = p * faces.areas
    return {
        "depth": depth, "pressure": p, "in_contact": contact,
        "contact_area": jnp.sum(jnp.where(contact, faces.areas, 0.0)),
        "energy": jnp.sum(faces.areas * energy_density(depth, modulus, thickness, law)),
        "force": jnp.sum(f, axis=0), "moment": jnp.sum(jnp.cross(c_g, f), axis=0),
        "center_of_pressure": jnp.sum(weight[:, None] * c_g, axis=0) / jnp.sum(weight),
    }


def _twisted(pose: tuple[Array, Array], twist: Array) -> tuple[Array, Array]:
    """Pose moved by a small rotation ``twist[3:]`` about the ground origin, then ``twist[:3]``."""
    w = twist[3:]
    k = jnp.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
    # exp(k) to second order: its first and second derivatives at 0 are exact
    rot = jnp.eye(3) + k + 0.5 * (k @ k)
    return rot @ pose[0], rot @ pose[1] + twist[:3]


def ef_wrench(faces: FaceSet, target_kind: str, target: Any, pose_a: tuple[Array, Array],
              pose_b: tuple[Array, Array], **kw: Any) -> tuple[Array, Array]:
    """Conservative resultant on A: ``-dE/d(translation)`` (N) and ``-dE/d(rotation)`` (N·m).

    The rotation is about the ground origin, so the moment is about that point, in ground
    axes (the same as :func:`ef_contact`'s). Keyword arguments as :func:`ef_energy`.
    """
    def energy(twist):
        return ef_energy(faces, target_kind, target, _twisted(pose_a, twist), pose_b, **kw)

    g = jax.grad(energy)(jnp.zeros(6))
    return -g[:3], -g[3:]
