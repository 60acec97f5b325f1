"""Temporal mini-batches: R-N distinct frames with true absolute indices; C-N consecutive crops with a mask."""

import torch

from inrmotion.train.batches import PackedMotions, temporal_batch
from inrmotion.train.synthetic import synthetic_dataset


def _packed():
    return PackedMotions.from_dataset(synthetic_dataset(5, lengths=(30, 8, 47), index_root=True))


def test_random_frames_are_distinct_and_carry_their_true_indices():
    packed = _packed()
    g = torch.Generator().manual_seed(1)
    idx = torch.tensor([0, 2, 3])
    seen = set()
    for _ in range(20):
        b = temporal_batch(packed, idx, "random", 5, g)
        assert b["t"].shape == (3, 5) and bool(b["mask"].all())
        for row, seq in enumerate(idx.tolist()):
            t = b["t"][row]
            assert len(set(t.tolist())) == 5  # distinct
            assert t.max() < packed.lengths[seq] and t.min() >= 0
            # The target's root x is the frame index by construction: frames and indices agree.
            assert torch.equal(b["motion"][row, :, 0], t)
            seen.update(t.tolist())
    assert max(seen) > 40  # the whole length of the 47-frame sequence is reachable


def test_consecutive_crops_and_mask_for_short_sequences():
    packed = _packed()
    g = torch.Generator().manual_seed(2)
    b = temporal_batch(packed, torch.tensor([0, 1, 2]), "consecutive", 12, g)
    t, mask = b["t"], b["mask"]
    assert torch.equal(t[0, 1:] - t[0, :-1], torch.ones(11))  # 30 frames: a full consecutive crop
    assert bool(mask[0].all()) and bool(mask[2].all())
    # Sequence 1 has 8 frames: its crop is the whole sequence, the 4 missing frames are masked out.
    assert mask[1].tolist() == [True] * 8 + [False] * 4
    assert t[1, :8].tolist() == list(range(8))
    assert torch.equal(b["motion"][1, :8, 0], t[1, :8])
    assert torch.isfinite(b["joints"]).all()


def test_packed_padding_is_finite_and_statistics_cover_real_frames():
    packed = _packed()
    assert torch.isfinite(packed.joints).all() and torch.isfinite(packed.motion).all()
    st = packed.statistics()
    real = packed.motion[packed.frame_mask()]
    assert torch.allclose(st["mean"][3:], real[:, 3:].mean(0)) and (st["scale"] >= 1e-2).all()
    assert torch.equal(st["mean_slope"][3:], torch.zeros(90)) and (st["scale"][:3] >= 0.05).all()
    # The synthetic root travels along +z at a per-sequence speed: the fitted mean grows with t.
    assert st["mean_slope"][2] > 0 and st["scale_slope"][2] >= 0


def test_consecutive_batch_is_only_as_wide_as_its_longest_crop():
    packed = _packed()  # lengths cycle 30, 8, 47: sequence 1 has 8 frames, sequence 3 has 30
    b = temporal_batch(packed, torch.tensor([1, 3]), "consecutive", 60, torch.Generator().manual_seed(3))
    assert b["t"].shape == (2, 30)  # C60 over sequences of 8 and 30 frames: no all-padding columns
    assert b["mask"].sum(1).tolist() == [8, 30]
    assert b["t"][1].tolist() == list(range(30))  # shorter than N: the whole sequence from frame 0


def test_length_buckets_cover_every_sequence_once_with_similar_lengths():
    from inrmotion.train.batches import length_buckets

    g = torch.Generator().manual_seed(4)
    lengths = torch.randint(30, 151, (200,), generator=g)
    chunks = length_buckets(lengths, 16, g)
    assert sorted(torch.cat(chunks).tolist()) == list(range(200))
    assert all(len(c) <= 16 for c in chunks)
    spread = [int(lengths[c].max() - lengths[c].min()) for c in chunks]
    # Random batches of 16 from 30..150 span ~100 frames; sorted with an 8-frame jitter only a few.
    assert max(spread) <= 20, spread
    assert length_buckets(lengths, 16, g)[0].tolist() != chunks[0].tolist()  # varies between epochs


def test_neighbours_pair_every_random_frame_with_its_successor():
    packed = _packed()
    g = torch.Generator().manual_seed(4)
    idx = torch.tensor([0, 1, 2])
    for _ in range(20):
        b = temporal_batch(packed, idx, "random", 5, g, neighbours=True)
        t, (a, s) = b["t"], b["pairs"]
        assert t.shape == (3, 10) and a.tolist() == [0, 2, 4, 6, 8] and s.tolist() == [1, 3, 5, 7, 9]
        assert torch.equal(t[:, s] - t[:, a], torch.ones(3, 5))
        assert len(set(t[1, a].tolist())) == 5  # 5 distinct anchors even in the 8-frame sequence
        assert bool((t.max(1).values < packed.lengths[idx]).all())
        assert torch.equal(b["motion"][..., 0], t)  # targets follow the frames
    c = temporal_batch(packed, idx, "consecutive", 12, g, neighbours=True)
    assert c["pairs"][0].tolist() == list(range(11)) and c["pairs"][1].tolist() == list(range(1, 12))


def test_velocity_term_prices_jitter_not_a_smooth_offset():
    from inrmotion.train.config import LossConfig
    from inrmotion.train.losses import reconstruction_terms
    from inrmotion.train.batches import fk_from_motion

    ds = synthetic_dataset(5, lengths=(30, 40), index_root=True)
    packed = PackedMotions.from_dataset(ds)
    b = temporal_batch(packed, torch.tensor([0, 1]), "random", 5, torch.Generator().manual_seed(0), neighbours=True)
    cfg = LossConfig(velocity=1.0)
    scaling = type("S", (), {"scale": torch.ones(b["motion"].shape[-1])})()

    def velocity(pred):
        return float(reconstruction_terms(pred, b, ds.skeleton, cfg, scaling)["velocity"])

    assert velocity(b["motion"]) < 1e-10  # exact motion
    shifted = b["motion"].clone()
    shifted[..., :3] += 0.3  # a constant root offset moves every joint alike in both frames: no velocity error
    assert velocity(shifted) < 1e-10
    jitter = b["motion"].clone()
    jitter[:, 1::2, 0] += 0.01  # every successor 1 cm further along x: each joint's displacement is 1 cm off
    assert abs(velocity(jitter) - 1e-4 / 3) < 1e-4 * 1e-4 / 3  # mean over xyz of (0.01 m)² on x only (float32)
    a, s = b["pairs"]
    joints = fk_from_motion(ds.skeleton, jitter)
    manual = ((joints[:, s] - joints[:, a]) - (b["joints"][:, s] - b["joints"][:, a])).square().mean()
    assert abs(velocity(jitter) - float(manual)) < 1e-4 * float(manual)  # float32 FK, roots up to 39 m
