"""Issue 14: why a manual load case of the knee-tka-passive protocol stalls.

Solves one load case (default: the lax knee under the external-rotation moment) as the
study does, and where the flexion continuation stalls prints, at the iterate where its smallest
trial step (from the last converged pose) stopped:

- the residual left by the stalled solves (N, N*m);
- per free coordinate, how far the closed-form tangent is from central differences of the
  residual (a kink shows as one-sided differences that disagree);
- each contact pair's one-sided second derivatives of its energy along the worst
  coordinate (N/m or N*m/rad), which name the pair whose stiffness jumps;
- for each tibiofemoral sphere, its overlap, clip weight and the distance of its contact
  point from its clip plane in blend widths.

The continuation is observed by wrapping the study's private ``_continue`` (diagnostic
only). Rerun: ``python scripts/knee_tka_passive_stall.py [lax|balanced] [external|internal|
valgus|varus]`` (about 3 min warm on 2 cores). Session 13's result is in the issue-14 note.
"""
import sys

import jax
import jax.numpy as jnp
import numpy as np

import ligsim
from ligsim.contact.compile import _pair_terms, clip_options
from ligsim.contact.pairs import point_overlaps, relative_points
from ligsim.contact.surfaces import signed_distance
from ligsim.io.yaml_protocol import load_protocol
from ligsim.model.kinematics import body_poses
from ligsim.solvers import equilibrium as E
from ligsim.studies import knee_tka as K

ligsim.configure()
variant = sys.argv[1] if len(sys.argv) > 1 else "lax"
case = sys.argv[2] if len(sys.argv) > 2 else "external"
stall: dict = {}
study_continue = K._continue


def observed(solve, start, x, target, s, lanes, passes):
    """The study's continuation, keeping the last pose and trial batch before a stall."""
    def recording(flex, x0, *limit):
        out = solve(flex, x0, *limit)
        stall.update(flex=flex, out=out[1], x=x0[0])
        return out
    return study_continue(recording, start, x, target, s, lanes, passes)


K._continue = observed
spec = load_protocol(K.PASSIVE_PROTOCOL)
flex = np.linspace(0.0, spec.steps[0].prescribed["knee_flexion"], spec.steps[0].increments + 1)
cases = {c: dict(cond.loads) for c, cond in spec.conditions["manual"].items()}
shared = {k: v for k, v in cases["neutral"].items() if k not in K.MANUAL_MOMENTS}
model = K.load_variant(variant)
run = dict(loads=shared, variant=variant, hand=K.PASSIVE_TENSIONS_N,
           globalization=K.PASSIVE_GLOBALIZATION)
neutral = K.squat(model, flex, **run)
moments = {k: v for k, v in cases[case].items() if k in K.MANUAL_MOMENTS}
model = model.with_values({f"loads.{k}.value": v for k, v in moments.items()}, si=True)
try:
    K.squat(model, flex, x0=K._solution(neutral), **run)
    sys.exit(f"{variant} {case}: converged at once, nothing to diagnose")
except ligsim.ConvergenceError as err:
    print(f"{variant} {case}: {err}")

s = model.structure
params = {k: jnp.asarray(v) for k, v in model.params.items()}
for name, tension in K.PASSIVE_TENSIONS_N.items():
    params["law_force"] = params["law_force"].at[s.element_names.index(name)].set(tension)
slack = E.slack_lengths(s, params)
lane = 0   # the smallest trial step
q = jnp.asarray(stall["out"]["q"][lane])
_, loads, _ = E.condition_arrays(model, {"knee_flexion": stall["flex"][lane:lane + 1]},
                                 shared, None)
loads = jnp.asarray(loads[0])
free = jnp.asarray(s.free)
names = [s.coordinate_names[i] for i in s.free]


def residual(x):
    """Generalized forces on the free coordinates at free values ``x`` (N, N*m)."""
    return E._generalized_forces(s, params, q.at[free].set(x), loads, slack)[free]


x = q[free]
print(f"stalled at {np.degrees(stall['flex'][lane]):.4f} deg, residual (N, N*m):",
      np.array2string(np.asarray(residual(x)), precision=6))
tangent = np.asarray(jax.jacfwd(residual)(x))
h = 1e-7
steps = np.eye(len(names)) * h
fwd = np.column_stack([(residual(x + d) - residual(x)) / h for d in steps])
bwd = np.column_stack([(residual(x) - residual(x - d)) / h for d in steps])
for j, name in enumerate(names):
    print(f"  {name:14s} |forward - tangent| {np.abs(fwd[:, j] - tangent[:, j]).max():10.3e}"
          f"  |backward - tangent| {np.abs(bwd[:, j] - tangent[:, j]).max():10.3e}")
worst = int(np.abs(fwd - bwd).max(axis=0).argmax())
# Stable equilibria have a negative definite tangent (the residual is minus the energy
# gradient); a positive eigenvalue on one side of the kink makes that side a fold.
for side, offset in (("behind", -1e-6), ("ahead", 1e-6)):
    shifted = x + offset * np.eye(len(names))[worst]
    eig = np.linalg.eigvals(np.asarray(jax.jacfwd(residual)(shifted)))
    print(f"tangent eigenvalues 1 um {side} along {names[worst]}: largest "
          f"{np.sort(eig.real)[-3:]}")


def pair_energies(x):
    """Each contact pair's energy (J) at free values ``x``."""
    body_R, body_p = body_poses(s, params, q.at[free].set(x))
    out = []
    for i, entry in enumerate(s.contacts):
        energy, _, args, kw = _pair_terms(entry, i, params, body_R, body_p)
        out.append(float(energy(*args, **kw)))
    return np.array(out)


d = steps[worst] * 10
e = [pair_energies(x + k * d) for k in (-2, -1, 0, 1, 2)]
print(f"one-sided second derivatives of each pair's energy along {names[worst]}:")
for i, entry in enumerate(s.contacts):
    ahead = (e[4][i] - 2 * e[3][i] + e[2][i]) / (10 * h) ** 2
    behind = (e[2][i] - 2 * e[1][i] + e[0][i]) / (10 * h) ** 2
    print(f"  {entry[0]:15s} ahead {ahead:12.4e}  behind {behind:12.4e}")
body_R, body_p = body_poses(s, params, q)
for entry in s.contacts:
    name, ia, ib, method, _tau, clip, node_b = entry
    blend = clip_options(clip)["blend"]
    if not name.startswith("tf_"):
        continue
    pre = f"contact.{name}.a."
    spheres = {f: params[pre + f] for f in
               ("centers", "radii", "gate_point", "gate_normal", "gate_mask")}
    pose_a, pose_b = (body_R[ia], body_p[ia]), (body_R[ib], body_p[ib])
    overlap, weight = point_overlaps(spheres, node_b, params, pose_a, pose_b,
                                     **clip_options(clip))
    centres = relative_points(spheres["centers"], pose_a, pose_b)
    normal = jax.vmap(jax.grad(lambda p, nb=node_b: signed_distance(nb, params, p)))(centres)
    touch = centres - spheres["radii"][:, None] * normal
    touch_a = (touch @ pose_b[0].T + pose_b[1] - pose_a[1]) @ pose_a[0]
    gap = jnp.einsum("mgk,mgk->mg", touch_a[:, None, :] - spheres["gate_point"],
                     spheres["gate_normal"])[:, 0]
    for k in range(overlap.shape[0]):
        print(f"  {name} sphere {k} (r {1e3 * float(spheres['radii'][k]):.1f} mm): overlap "
              f"{1e3 * float(overlap[k]):.4f} mm, weight {float(weight[k]):.6f}, contact point "
              f"{float(gap[k]) / blend:+.6f} blends from its clip plane (blend edges at "
              "+-0.5)")
