"""The bundled Lenhart 2015 knee's 76 ligament strands against OpenSim 4.6 on the same file.

The oracle is OpenSim 4.6 loading the vendored ``lenhart2015.osim`` with its two JAM-only
contact classes (``Smith2018ArticularContactForce``, ``Smith2018ContactMesh``) removed. At
random knee poses (12 coordinates: tibiofemoral and patellofemoral rotations and
translations) that engage and leave every wrap surface, every strand's length agrees to 1e-6
relative and its moment arm ``-dL/dq`` about every knee coordinate to 1e-6 of the largest
moment arm, against OpenSim's central finite difference of its own length. OpenSim's
``computeMomentArm`` is reported beside it, not asserted (it differs from its own -dL/dq on
wrapped paths). Margins fixed before the comparison; ``run_check`` gives the 500-pose figures.
"""

from __future__ import annotations

import re
from pathlib import Path

import jax
import numpy as np
import pytest

import ligsim
from ligsim.model.kinematics import element_geometry, element_lengths
from ligsim.model.wrap_paths import with_ellipsoid_discretization, wrap_corrections

osim = pytest.importorskip("opensim")

VENDOR = Path(ligsim.__file__).parent / "model/library/vendor/jam-resources/lenhart2015.osim"
KNEE = ("knee_flex_r", "knee_add_r", "knee_rot_r", "knee_tx_r", "knee_ty_r", "knee_tz_r",
        "pf_flex_r", "pf_rot_r", "pf_tilt_r", "pf_tx_r", "pf_ty_r", "pf_tz_r")
#: Pose box about the file's default pose: rotations (rad), translations (m).
LOW = np.array([0.0, -0.1, -0.3, -0.005, -0.005, -0.005, 0.0, -0.1, -0.1, -0.005, -0.005, -0.005])
HIGH = np.array([1.8, 0.1, 0.3, 0.005, 0.005, 0.005, 1.0, 0.1, 0.1, 0.005, 0.005, 0.005])
#: A second box where the MCL lifts off its surface Med_Lig_r (deep flexion, adduction,
#: internal rotation, medial shift; found by a scan of a wider box), so that every wrap
#: surface is both touched and left in the compared poses. A geometry check: the oracle
#: needs no physiological pose.
LIFT_LOW = np.array([1.4, 0.22, 0.4, -0.003, -0.006, 0.008,
                     0.0, -0.1, -0.1, -0.005, -0.005, -0.005])
LIFT_HIGH = np.array([1.8, 0.3, 0.5, 0.007, -0.001, 0.01,
                      1.0, 0.1, 0.1, 0.005, 0.005, 0.005])
STEP = 1e-6  # central-difference step, rad or m
CHUNK = 50  # poses per compiled batch


def as_imported(model):
    """The bundled knee with OpenSim's ellipsoid discretization, as the importer maps it
    (the bundled model wraps smoothly, for the solver)."""
    return with_ellipsoid_discretization(model, "opensim")


def without_jam_contact(path: Path, out: Path) -> Path:
    """The file with the two JAM-only classes removed, so OpenSim 4.6 loads it."""
    text = path.read_text()
    for tag in ("Smith2018ArticularContactForce", "Smith2018ContactMesh"):
        text = re.sub(rf"<{tag}\b.*?</{tag}>", "", text, flags=re.S)
    out.write_text(text)
    return out


class OpenSimKnee:
    """OpenSim 4.6 lengths, finite-difference -dL/dq and computeMomentArm of the strands."""

    def __init__(self, path: Path) -> None:
        self.model = osim.Model(str(path))
        self.state = self.model.initSystem()
        self.coords = self.model.getCoordinateSet()
        forces = self.model.getForceSet()
        self.ligaments = [osim.Blankevoort1991Ligament.safeDownCast(forces.get(i))
                          for i in range(forces.getSize())
                          if forces.get(i).getConcreteClassName() == "Blankevoort1991Ligament"]
        self.names = [lig.getName() for lig in self.ligaments]
        for name in KNEE:
            self.coords.get(name).setLocked(self.state, False)

    def defaults(self) -> np.ndarray:
        return np.array([self.coords.get(n).getDefaultValue() for n in KNEE])

    def lengths(self, q: np.ndarray) -> np.ndarray:
        for name, v in zip(KNEE, q, strict=True):
            self.coords.get(name).setValue(self.state, float(v), False)
        self.model.realizePosition(self.state)
        return np.array([lig.getLength(self.state) for lig in self.ligaments])

    def arms_fd(self, q: np.ndarray) -> np.ndarray:
        """-dL/dq by central differences, (n_strands, 12)."""
        cols = []
        for k in range(len(KNEE)):
            dq = np.zeros(len(KNEE))
            dq[k] = STEP
            cols.append(-(self.lengths(q + dq) - self.lengths(q - dq)) / (2 * STEP))
        return np.stack(cols, axis=1)

    def arms_reported(self, q: np.ndarray) -> np.ndarray:
        """OpenSim's ``computeMomentArm`` about every knee coordinate, (n_strands, 12)."""
        self.lengths(q)
        return np.array([[lig.getGeometryPath().computeMomentArm(self.state,
                                                                 self.coords.get(n))
                          for n in KNEE] for lig in self.ligaments])


def random_poses(defaults: np.ndarray, n: int, seed: int = 0) -> np.ndarray:
    """``n`` poses of the main box and ``n // 5`` of the MCL lift-off box."""
    rng = np.random.default_rng(seed)
    main = LOW + (HIGH - LOW) * rng.random((n, len(KNEE)))
    lift = LIFT_LOW + (LIFT_HIGH - LIFT_LOW) * rng.random((n // 5, len(KNEE)))
    return defaults + np.vstack([main, lift])


def _chunked(f, poses: np.ndarray) -> tuple[np.ndarray, ...]:
    """Each output of ``f`` over ``poses`` in batches of :data:`CHUNK`, concatenated.

    The last batch is padded to :data:`CHUNK` with its last pose (then dropped), so that
    ``f`` compiles for one batch shape only.
    """
    n = len(poses)
    padded = np.concatenate([poses, np.repeat(poses[-1:], -n % CHUNK, axis=0)])
    parts = [f(padded[i:i + CHUNK]) for i in range(0, len(padded), CHUNK)]
    parts = [p if isinstance(p, tuple) else (p,) for p in parts]
    return tuple(np.concatenate([np.asarray(p[k]) for p in parts])[:n]
                 for k in range(len(parts[0])))


def compare(n_poses: int, seed: int = 0, tmp: Path | None = None) -> dict:
    """Every figure of the comparison at ``n_poses`` random poses."""
    tmp = tmp or Path("/tmp")
    ref = OpenSimKnee(without_jam_contact(VENDOR, tmp / "lenhart2015_nocontact.osim"))
    model = as_imported(ligsim.load_model("knee-lenhart2015"))
    s, p = model.structure, model.params
    order = [s.element_names.index(n) for n in ref.names]
    cols = [s.coordinate_names.index(n) for n in KNEE]
    poses = random_poses(ref.defaults(), n_poses, seed)
    full = np.tile(np.asarray(p["coordinate_value"]), (len(poses), 1))
    full[:, cols] = poses
    geometry = jax.jit(jax.vmap(lambda q: element_geometry(s, p, q)))
    # In chunks of 50: forward-mode Jacobians through 298 fan samples per wrap need about
    # 50 MB per pose (500 poses at once ran out of memory).
    lengths, arms = _chunked(geometry, full)[:2]
    lengths, arms = lengths[:, order], arms[:, order][:, :, cols]
    corrections = jax.jit(jax.vmap(lambda q: wrap_corrections(s, p, q)))
    extra = _chunked(corrections, full)[0][:, order]
    # ligsim's own central difference flags a polyline count change inside the step.
    # Every shifted pose (coordinate k, +STEP then -STEP) in one stream of chunks.
    batch = jax.jit(jax.vmap(lambda q: element_lengths(s, p, q)))
    shifts = np.zeros((len(KNEE), 2, 1, full.shape[1]))
    for k in range(len(KNEE)):
        shifts[k, :, 0, cols[k]] = (STEP, -STEP)
    shifted = _chunked(batch, (full + shifts).reshape(-1, full.shape[1]))[0]
    shifted = shifted.reshape(len(KNEE), 2, len(full), -1)[..., order]
    own_fd = -np.moveaxis(shifted[:, 0] - shifted[:, 1], 0, -1) / (2 * STEP)
    ref_l = np.stack([ref.lengths(q) for q in poses])
    ref_fd = np.stack([ref.arms_fd(q) for q in poses])
    ref_cma = np.stack([ref.arms_reported(q) for q in poses])
    scale = np.abs(ref_fd).max()
    smooth = np.abs(own_fd - arms) <= 1e-6 * scale
    return {
        "names": ref.names, "engaged": (extra > 0).sum(axis=0),
        "length_rel": np.abs(lengths / ref_l - 1.0), "arm_scale": scale,
        "arm_err": np.where(smooth, np.abs(arms - ref_fd), 0.0) / scale,
        "jumps": int((~smooth).sum()), "entries": smooth.size,
        "cma_err": np.abs(ref_cma - ref_fd) / scale, "wrapped": {
            ref.names.index(s.element_names[e[0]]) for e in s.element_wraps},
        "surface_poses": {name: int((extra[:, [ref.names.index(s.element_names[e[0]])
                                               for e in s.element_wraps if e[1] == w]] > 0)
                                    .any(axis=1).sum())
                          for w, name in enumerate(model.spec.wraps)},
    }


@pytest.fixture(scope="module")
def figures(tmp_path_factory) -> dict:
    return compare(50, tmp=tmp_path_factory.mktemp("lenhart"))


def test_every_wrap_surface_engages(figures):
    assert len(figures["names"]) == 76 and len(figures["wrapped"]) == 30
    counts = figures["surface_poses"]
    assert set(counts) == {"Capsule_r", "PatTen_r", "Med_Lig_r", "Med_LigP_r"}
    assert all(c > 0 for c in counts.values()), counts


def test_every_wrap_surface_is_also_left(figures):
    n = figures["length_rel"].shape[0]
    assert all(c < n for c in figures["surface_poses"].values()), figures["surface_poses"]


def test_lengths_match_opensim(figures):
    assert figures["length_rel"].max() < 1e-6


def test_moment_arms_match_opensim_finite_differences(figures):
    assert figures["arm_err"].max() < 1e-6
    # A polyline count change inside the 2e-6 step is rare; those entries are skipped.
    assert figures["jumps"] <= 0.01 * figures["entries"]


def run_check(n_poses: int = 500) -> None:
    """Print the figures at ``n_poses`` poses (for the notes and BENCHMARKS.md)."""
    ligsim.configure()  # the disk cache: a rerun does not compile again
    f = compare(n_poses)
    n = len(f["length_rel"])
    print(f"poses {n}: max length rel err {f['length_rel'].max():.3g}; max |-dL/dq - "
          f"OpenSim FD| / max arm {f['arm_err'].max():.3g} (max arm {f['arm_scale']:.4g}; "
          f"{f['jumps']} of {f['entries']} entries skipped: polyline count change in step); "
          f"OpenSim computeMomentArm vs its FD: max {f['cma_err'].max():.3g} of max arm")
    print(f"  poses in which each surface is touched: {f['surface_poses']}")
    for i in sorted(f["wrapped"]):
        print(f"  {f['names'][i]}: wraps in {f['engaged'][i]} of {n} poses")


if __name__ == "__main__":
    run_check()


def test_export_round_trip_keeps_the_wrapped_lengths(tmp_path):
    from ligsim.io.osim import export_osim

    original = OpenSimKnee(without_jam_contact(VENDOR, tmp_path / "orig.osim"))
    model = as_imported(ligsim.load_model("knee-lenhart2015"))
    report = export_osim(model, tmp_path / "out.osim")
    assert report.mapped["path wraps"] == 30 and not report.lossy
    # not written, and said so: the cartilage contacts and the muscle-tone cables
    contacts = [f"contact {c}: not written (no contact export yet)" for c in ("tf_contact",
                                                                            "pf_contact")]
    assert all(c in report.unmapped for c in contacts)
    assert all(u in contacts or re.match(r"element \w+_tone: ", u) for u in report.unmapped)
    exported = OpenSimKnee(tmp_path / "out.osim")
    order = [exported.names.index(n) for n in original.names]
    for q in random_poses(original.defaults(), 10, seed=3):
        np.testing.assert_allclose(exported.lengths(q)[order], original.lengths(q), rtol=1e-12)
