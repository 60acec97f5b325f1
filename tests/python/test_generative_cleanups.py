"""The decode-time clean-ups: the repair of unreliable 6D frames (data/rotations.py) and foot locking
(generative/foot_lock.py) — each on motions whose answer is known, then against the committed vectors
that pin the browser's copies."""

import json
from pathlib import Path

import numpy as np
import pytest

from inrmotion.data import load_dataset
from inrmotion.data.rotations import (axis_angle_to_matrix, matrix_slerp, matrix_to_sixd,
                                      repair_unreliable_rotations, sixd_to_matrix)
from inrmotion.export.cleanup_vectors import foot_lock_vectors, sixd_repair_vectors
from inrmotion.export.model_vectors import load_manifest
from inrmotion.generative.foot_lock import FootLockConfig, foot_contacts, legs, lock_feet, spans

ROOT = Path(__file__).resolve().parents[2]
MODEL = ROOT / "public" / "models" / "default"
VECTORS = ROOT / "tests" / "vectors"
REGENERATE = "regenerate with: python -m inrmotion.export.vectors --model public/models/default --out tests/vectors"


def _turning(T=20, J=2, deg_per_frame=10.0):
    angles = np.radians(deg_per_frame) * np.arange(T)
    v = np.zeros((T, J, 3))
    v[..., 1] = angles[:, None]
    return axis_angle_to_matrix(v)


def test_shrunk_frames_take_the_geodesic_between_their_reliable_neighbours():
    R = _turning()
    sixd = matrix_to_sixd(R)
    sixd[7:10, 0] *= 0.05  # the decoder's averaging: columns shrink, the direction drifts
    sixd[7:10, 0] += np.array([0.03, -0.02, 0.01, 0.02, -0.03, 0.0])
    repaired = repair_unreliable_rotations(sixd, sixd_to_matrix(sixd))
    for t in (7, 8, 9):
        expected = matrix_slerp(R[6, 0], R[10, 0], np.asarray((t - 6) / 4))
        np.testing.assert_allclose(repaired[t, 0], expected, atol=1e-9)
    np.testing.assert_allclose(repaired[:, 1], R[:, 1], atol=1e-12)  # joint 1 untouched
    np.testing.assert_allclose(np.delete(repaired[:, 0], [7, 8, 9], 0), np.delete(R[:, 0], [7, 8, 9], 0), atol=1e-12)


def test_unreliable_ends_copy_the_nearest_reliable_frame_and_all_reliable_is_identity():
    R = _turning()
    sixd = matrix_to_sixd(R)
    np.testing.assert_array_equal(repair_unreliable_rotations(sixd, R), R)
    sixd[:2, 0] *= 0.01
    sixd[-1, 0] *= 0.01
    repaired = repair_unreliable_rotations(sixd, sixd_to_matrix(sixd))
    np.testing.assert_allclose(repaired[0, 0], R[2, 0], atol=1e-9)
    np.testing.assert_allclose(repaired[-1, 0], R[-2, 0], atol=1e-9)


@pytest.fixture(scope="module")
def data():
    return load_dataset("deepmimic")


def _points(ds, i):
    s = ds.sequences[i]
    P, G = ds.skeleton.fk(s.rotations.astype(np.float64), s.root.astype(np.float64), return_global=True)
    return P, ds.skeleton.end_site_positions(P, G)


def test_legs_of_the_embedded_skeleton(data):
    names = data.skeleton.joint_names
    found = [(names[leg.hip], names[leg.knee], names[leg.ankle], len(leg.feet)) for leg in legs(data.skeleton)]
    assert found == [("left_hip", "left_knee", "left_ankle", 2), ("right_hip", "right_knee", "right_ankle", 2)]


def test_a_real_walk_alternates_its_planted_feet(data):
    walk = data.action_names.index("walk")
    i = next(k for k, s in enumerate(data.sequences) if s.action == walk and s.root.shape[0] >= 60)
    P, E = _points(data, i)
    planted = foot_contacts(np.concatenate([P, E], 1), legs(data.skeleton), data.fps)
    assert 0.3 < planted.mean() < 0.9
    assert planted.all(axis=1).mean() < planted.any(axis=1).mean()  # not both feet all the time
    assert all(len(spans(planted[:, k])) >= 2 for k in range(2))  # steps, not one long stand


def test_locked_feet_stand_still_lengths_hold_and_nothing_dips_below_the_floor(data):
    sk, cfg = data.skeleton, FootLockConfig()
    rng = np.random.default_rng(0)
    walk = data.action_names.index("walk")
    i = next(k for k, s in enumerate(data.sequences) if s.action == walk and s.root.shape[0] >= 60)
    P, E = _points(data, i)
    T = P.shape[0]
    # a mutant of the real walk: every point slides 1 cm/frame sideways plus jitter
    slide = np.stack([np.arange(T) * 0.01, np.zeros(T), np.zeros(T)], 1)[:, None]
    jitter = rng.normal(scale=0.002, size=(T, 1, 3))
    P2, E2 = P + slide + jitter, E + slide + jitter
    out = lock_feet(P2, E2, sk, data.fps, cfg)
    J = sk.num_joints
    pts = np.concatenate([out["joints"], out["end_sites"]], 1)
    for k, leg in enumerate(legs(sk)):
        reach = (np.linalg.norm(P[0, leg.hip] - P[0, leg.knee]) + np.linalg.norm(P[0, leg.knee] - P[0, leg.ankle]))
        straight = np.linalg.norm(out["joints"][:, leg.hip] - out["joints"][:, leg.ankle], axis=1) > 0.998 * reach
        still = total = 0
        for s, e in spans(out["planted"][:, k]):
            feet = pts[s:e, list(leg.feet)][..., [0, 2]]
            free = ~straight[s:e]
            moved = np.abs(feet - feet[free][0]).max(axis=(1, 2)) > 1e-6 if free.any() else free
            # a pinned foot moves only where the hip has gone out of the leg's reach
            assert not (moved & free).any(), f"a planted foot moved in frames {s}–{e}"
            still, total = still + int((~moved).sum()), total + (e - s)
        assert still > 0.6 * total
        for a, b in ((leg.hip, leg.knee), (leg.knee, leg.ankle)):
            before = np.linalg.norm(P2[:, a] - P2[:, b], axis=1)
            after = np.linalg.norm(out["joints"][:, a] - out["joints"][:, b], axis=1)
            np.testing.assert_allclose(after, before, atol=1e-9)
        assert pts[:, list(leg.feet), 1].min() >= -1e-9
    lift = np.maximum(0.0, -np.concatenate([P2, E2], 1)[..., 1].min(axis=1))
    unmoved = [j for j in range(J) if all(j not in (leg.knee, *leg.moved) for leg in legs(sk))]
    np.testing.assert_allclose(out["joints"][:, unmoved], P2[:, unmoved] + np.c_[0 * lift, lift, 0 * lift][:, None],
                               atol=1e-12)


def test_a_body_through_the_floor_is_lifted_out_by_its_depth(data):
    roll = data.action_names.index("roll")
    i = next(k for k, s in enumerate(data.sequences) if s.action == roll)
    P, E = _points(data, i)
    out = lock_feet(P - [0, 0.3, 0], E - [0, 0.3, 0], data.skeleton, data.fps)
    lowest = np.concatenate([out["joints"], out["end_sites"]], 1)[..., 1].min(axis=1)
    assert lowest.min() >= -1e-9
    assert np.median(lowest) < 0.05  # lifted to the floor, not above it


def test_a_foot_that_never_touches_the_floor_is_left_alone(data):
    P, E = _points(data, 0)
    P, E = P + [0, 0.5, 0], E + [0, 0.5, 0]
    out = lock_feet(P, E, data.skeleton, data.fps)
    assert not out["planted"].any()
    np.testing.assert_allclose(out["joints"], P, atol=1e-9)


@pytest.mark.parametrize("name, build", [("sixd_repair.json", sixd_repair_vectors),
                                         ("foot_lock.json", foot_lock_vectors)])
def test_committed_cleanup_vectors_are_current(name, build):
    fresh = json.loads(json.dumps(build(MODEL, load_manifest(MODEL))))
    committed = json.loads((VECTORS / name).read_text())
    assert fresh.keys() == committed.keys(), REGENERATE
    assert [(c["action"], c["length"]) for c in fresh["cases"]] == [(c["action"], c["length"]) for c in
                                                                    committed["cases"]], REGENERATE
    for f, c in zip(fresh["cases"], committed["cases"]):
        for key in f:
            if isinstance(f[key], list):
                np.testing.assert_allclose(np.asarray(f[key], float), np.asarray(c[key], float), atol=1e-5,
                                           err_msg=f"{name} {f['action']} {key}: {REGENERATE}")
