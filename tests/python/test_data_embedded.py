"""The embedded DeepMimic dataset: determinism, counts, length spread, canonical frame, seams, augmentations."""

import copy
import re

import numpy as np
import pytest

from inrmotion.data import deepmimic_skeleton, load_dataset
from inrmotion.data.augment import ClipSampler
from inrmotion.data.deepmimic import load_clip
from inrmotion.data.transforms import heading_angle
from inrmotion.data.embedded import CLASSES, CLIP_DIR, CMU_DIR, FPS, _clip_name, build_deepmimic_dataset, load_cmu_index


@pytest.fixture(scope="module")
def ds():
    return build_deepmimic_dataset(seed=0)


def test_fingerprint_ignores_last_bit_float_noise_but_not_what_the_data_is(ds):
    """Another CPU kind builds the same set an ulp apart (numpy's SIMD sin/exp): the fingerprint, which run
    folders and the recognizer are checked against, stays; the content digest (bit-exact reruns) changes."""
    noisy = copy.deepcopy(ds)
    r = noisy.sequences[7].rotations
    r[3, 2] = np.nextafter(r[3, 2], np.float32(2))
    assert noisy.fingerprint() == ds.fingerprint() and noisy.content_digest() != ds.content_digest()
    for change in (lambda d: d.provenance.update(data_version=d.provenance["data_version"] + 1),
                   lambda d: d.provenance.update(clips_sha256="0" * 64),
                   lambda d: setattr(d.sequences[7], "source", d.sequences[7].source + " | mirror"),
                   lambda d: setattr(d.skeleton, "offsets", d.skeleton.offsets * 1.001)):
        other = copy.deepcopy(ds)
        change(other)
        assert other.fingerprint() != ds.fingerprint()
    in_memory = copy.deepcopy(noisy)
    in_memory.provenance = {}  # no source files to stand for the arrays: then the arrays count
    assert in_memory.fingerprint() == in_memory.content_digest() != ds.content_digest()


def test_same_seed_is_byte_identical_and_another_seed_differs(ds):
    again = build_deepmimic_dataset(seed=0)  # a real second build, not load_dataset's in-process memo
    assert again.fingerprint() == ds.fingerprint()
    for a, b in zip(ds.sequences, again.sequences):
        assert a.rotations.tobytes() == b.rotations.tobytes() and a.root.tobytes() == b.root.tobytes()
        assert a.source == b.source
    other = build_deepmimic_dataset(seed=1)
    assert other.fingerprint() != ds.fingerprint()
    assert sum(a.length != b.length for a, b in zip(ds.sequences, other.sequences)) > len(ds) // 2
    # The real (un-augmented) sequences do not depend on the seed: the 20 DeepMimic clips and the 57 vendored
    # CMU segments (cmu_clips/clips.json), each once.
    real = [i for i, s in enumerate(ds.sequences) if "real" in s.source]
    assert len(real) == 20 + len(load_cmu_index(CMU_DIR)) == 77 == ds.provenance["real_sequences"]
    for i in real:
        assert ds.sequences[i].rotations.tobytes() == other.sequences[i].rotations.tobytes()


def test_counts_and_length_spread(ds):
    assert len(ds.action_names) >= 12 and ds.fps == 30
    L, y = ds.lengths(), ds.labels()
    assert 30 <= L.min() and L.max() <= 150
    for a, name in enumerate(ds.action_names):
        La = L[y == a]
        assert len(La) >= 30, name
        assert La.max() >= 2 * La.min(), f"{name}: lengths {La.min()}-{La.max()}"
    # The build time (~2 s idle, docs/dataset.md) is a benchmark's figure, not a test's: no wall clock here.


def test_sequences_are_canonical_and_rigid(ds):
    sk = ds.skeleton
    bones = sk.bone_lengths()
    for i, s in enumerate(ds.sequences):
        assert s.rotations.dtype == np.float32 and s.root.dtype == np.float32
        np.testing.assert_allclose(s.root[0, [0, 2]], 0.0, atol=1e-6)
        assert abs(heading_angle(s.rotations[0, 0].astype(np.float64))) < 1e-5, s.source
        if i % 7 == 0:  # rigid bones (FK of every 7th sequence keeps it fast)
            P = ds.joints(i)
            for j in range(1, sk.num_joints):
                d = np.linalg.norm(P[:, j] - P[:, sk.parents[j]], axis=-1)
                np.testing.assert_allclose(d, bones[j], atol=1e-5)


def _speed(src: str) -> float:
    return float(re.search(r"speed x([0-9.]+)", src).group(1))


def test_speed_warping_scales_root_velocity(ds):
    # The run loop (run's only clip): since the CMU walks joined walk, humanoid3d_walk is drawn for 1 of walk's
    # 21 augmented sequences, too few to measure; the run's loop speed is steadier too (ratios within 1.5 %).
    clip = load_clip(CLIP_DIR / "humanoid3d_run.txt")
    real_speed = np.linalg.norm(clip.root[-1, [0, 2]] - clip.root[0, [0, 2]]) / clip.duration
    run = ds.action_names.index("run")
    ratios = []
    for s in ds.sequences:
        if s.action == run and s.source.startswith("humanoid3d_run |") and "speed" in s.source and s.length > 60:
            v = np.linalg.norm(s.root[-1, [0, 2]] - s.root[0, [0, 2]]) / ((s.length - 1) / FPS)
            ratios.append(v / (real_speed * _speed(s.source)))
    assert len(ratios) >= 20
    np.testing.assert_allclose(ratios, 1.0, atol=0.05)


def _net_turn(s) -> float:
    h = np.unwrap(heading_angle(s.rotations[:, 0].astype(np.float64)))
    return float(h[-10:].mean() - h[:10].mean())


def test_turn_classes_turn_their_way_including_mirrored(ds):
    # Positive yaw about +Y turns +Z towards +X, i.e. to the character's left (its right side is -X).
    for name, sign in (("turn_left", 1), ("turn_right", -1)):
        a = ds.action_names.index(name)
        seqs = [s for s in ds.sequences if s.action == a and s.length >= 60]
        assert any("mirror" in s.source for s in seqs)
        turns = np.array([_net_turn(s) for s in seqs])
        assert np.all(sign * turns > np.deg2rad(10)), (name, np.rad2deg(turns).round())


def test_load_dataset_memo_hands_out_copies(ds):
    a = load_dataset("deepmimic", seed=0)
    assert a.fingerprint() == ds.fingerprint()
    a.sequences[0].root[:] = 99.0
    assert load_dataset("deepmimic", seed=0).fingerprint() == ds.fingerprint()


def test_keyframe_sampling_is_slerp():
    from inrmotion.data import rotations as rot

    clip = load_clip(CLIP_DIR / "humanoid3d_kick.txt")  # not looping: no seam easing
    sampler = ClipSampler(clip)
    mid = 0.5 * (clip.times[:-1] + clip.times[1:])
    R, p = sampler.sample(mid)
    np.testing.assert_allclose(R, rot.matrix_slerp(clip.rotations[:-1], clip.rotations[1:], np.full(len(mid), 0.5)[:, None]),
                               atol=1e-9)
    np.testing.assert_allclose(p, 0.5 * (clip.root[:-1] + clip.root[1:]), atol=1e-12)


def test_loop_seams_have_no_jump():
    sk = deepmimic_skeleton()
    files = sorted({f for views in CLASSES.values() for f, _ in views})
    for f in files:
        sampler = ClipSampler(load_clip(CLIP_DIR / f))
        if not sampler.loop:
            continue
        t = np.arange(int(3 * sampler.period * FPS)) / FPS
        R, p = sampler.sample(t)
        P = sk.fk(R, p)
        step = np.linalg.norm(np.diff(P, axis=0), axis=-1).max(-1)  # fastest joint per frame
        seam = np.isin(np.floor(t[1:] / sampler.period) - np.floor(t[:-1] / sampler.period), [1])
        inner = step[~seam]
        assert step[seam].max() <= 1.5 * np.percentile(inner, 95) + 0.01, f
        # and the root keeps going the way the clip goes (continuous, no re-start at the origin)
        root_step = np.linalg.norm(np.diff(p, axis=0), axis=-1)
        assert root_step[seam].max() <= 1.5 * root_step[~seam].max() + 0.01, f
        # Exactly at the seam: the end of cycle 0 and the start of cycle 1 are the same pose and place.
        Rs, ps = sampler.sample(np.array([sampler.period - 1e-7, sampler.period]))
        Ps = sk.fk(Rs, ps)
        assert np.abs(Ps[1] - Ps[0]).max() < 1e-4, f
        np.testing.assert_allclose(ps[1, [0, 2]], sampler.clip.root[-1, [0, 2]], atol=1e-4, err_msg=f)


def test_sources_name_every_augmentation(ds):
    words = {"speed", "window", "tiled", "mirror", "style"}
    clips = {_clip_name(f) for views in CLASSES.values() for f, _ in views} | {s["id"] for s in load_cmu_index(CMU_DIR)}
    seen = set()
    for s in ds.sequences:
        parts = s.source.split(" | ")
        assert parts[0] in clips, s.source  # every sequence names its DeepMimic clip or CMU segment
        seen |= {p.split()[0] for p in parts[1:]} & words
    assert seen == words
    assert sum("mirror" in s.source for s in ds.sequences) > len(ds) // 4
