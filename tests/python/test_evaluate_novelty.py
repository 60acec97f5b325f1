"""Novelty / data copying (evaluate/novelty.py) on small synthetic motion sets with known answers."""

import numpy as np
import pytest

from inrmotion.evaluate import novelty as NV

J, ACTIONS = 5, ("a", "b")


def random_motions(rng, count, lengths=(20, 30, 40), J=J):
    """Each motion: a random pose (root-relative offsets, ~0.3 m apart between motions) plus a random
    linear drift of the joints over time, carried by a root that walks along Z."""
    out = []
    for k in range(count):
        T = int(lengths[k % len(lengths)])
        t = np.linspace(0, 1, T)[:, None, None]
        pose = rng.normal(0.0, 0.3, (1, J, 3))
        drift = rng.normal(0.0, 0.3, (1, J, 3))
        j = pose + drift * t
        j[:, 0] = 0.0
        j = j + np.stack([np.zeros(T), np.full(T, 0.9), 1.2 * t[:, 0, 0]], axis=1)[:, None]
        out.append(j)
    return out


@pytest.fixture(scope="module")
def training():
    rng = np.random.default_rng(0)
    joints = random_motions(rng, 120)
    labels = np.repeat([0, 1], 60)
    # reconstructions: the training motions plus 1 cm of noise
    recon = [j + rng.normal(0, 0.01, j.shape) for j in joints]
    return joints, labels, NV.TrainingReference(joints, labels, recon)


def test_distance_is_root_relative_and_time_resampled():
    rng = np.random.default_rng(1)
    m = random_motions(rng, 1, lengths=(30,))[0]
    moved = m + np.array([3.0, 0.0, -2.0])  # same motion elsewhere
    assert NV.motion_distance(m, moved) == pytest.approx(0.0, abs=1e-12)
    # A linear-in-time motion at another length (a speed warp) resamples to (nearly) itself.
    assert NV.motion_distance(m[::2], m) < 0.01
    # Non-root joints 10 cm away, the root 0: the mean over joints is 0.1·(J−1)/J.
    shifted = m + np.array([0.0, 0.0, 0.1]) * (np.arange(J) > 0)[None, :, None]
    assert NV.motion_distance(m, shifted) == pytest.approx(0.1 * (J - 1) / J)


def test_an_exact_copy_of_the_training_set_is_flagged(training):
    joints, labels, ref = training
    nn = ref.nearest(joints, labels)
    assert np.allclose(nn["distance"], 0.0, atol=1e-6) and np.array_equal(nn["index"], np.arange(len(joints)))
    row, per_action = NV.row_novelty(nn, labels, ref, ACTIONS)
    assert row["ratio"] == pytest.approx(0.0, abs=1e-6) and row["copied_fraction"] == 1.0
    assert per_action == {"a": pytest.approx(0.0, abs=1e-6), "b": pytest.approx(0.0, abs=1e-6)}
    summary = NV.summarise_rows([(row, per_action)])
    assert not summary["bar"]["ratio_ok"] and summary["bar"]["actions_below"] == ["a", "b"]


def test_fresh_motions_from_the_same_distribution_are_novel(training):
    joints, labels, ref = training
    fresh = random_motions(np.random.default_rng(2), 120)
    row, per_action = NV.row_novelty(ref.nearest(fresh, labels), labels, ref, ACTIONS)
    assert 0.85 < row["ratio"] < 1.2
    assert all(0.8 < v < 1.25 for v in per_action.values())
    assert row["copied_fraction"] == 0.0  # nothing within 1 cm-noise reconstruction error of a training motion
    summary = NV.summarise_rows([(row, per_action)] * 2)
    assert summary["bar"]["ratio_ok"] and summary["bar"]["per_action_ok"]
    assert summary["summary"]["ratio"]["ci95"] == 0.0


def test_leave_one_out_excludes_only_the_sequence_itself(training):
    joints, labels, _ = training
    twins = joints[:10] + [j.copy() for j in joints[:10]]  # every sequence has an exact twin
    lab = np.zeros(20, dtype=np.int64)
    ref = NV.TrainingReference(twins, lab, None, sources=[f"clip{k % 10} | mirror" for k in range(20)])
    assert np.allclose(ref.loo["distance"], 0.0, atol=1e-6)
    assert np.array_equal(ref.loo["index"], (np.arange(20) + 10) % 20)
    real = NV.real_novelty(ref, ["a"])
    assert real["summary"]["nn_same_clip_fraction"]["mean"] == 1.0
    assert "copied_fraction" not in real["summary"]  # no reconstructions given
    one = NV.TrainingReference(joints[:1], [0], None)  # a single sequence has no other to compare with
    assert np.isnan(one.loo["distance"][0]) and one.loo["index"][0] == -1


def test_normalised_ratio_uses_the_reconstructed_floor(training):
    joints, labels, ref = training
    half = [j + 0.5 * (f - j) for j, f in zip(joints, random_motions(np.random.default_rng(2), 120))]
    row, _ = NV.row_novelty(ref.nearest(half, labels), labels, ref, ACTIONS, floor_ratio=0.2)
    assert row["normalised_ratio"] == pytest.approx((row["ratio"] - 0.2) / 0.8)
    assert NV.row_novelty(ref.nearest(half, labels), labels, ref, ACTIONS, floor_ratio=1.3)[0]["normalised_ratio"] is None


def test_read_fit_log(tmp_path):
    assert NV.read_fit_log(tmp_path) is None and NV.read_fit_log(None) is None
    (tmp_path / "gmm").mkdir()
    (tmp_path / "gmm" / "fit_log.json").write_text('{"actions": {"walk": {"intervals": [{"components": 4, '
                                                   '"dominated_components": 2}]}}}')
    d = NV.gmm_domination(NV.read_fit_log(tmp_path))
    assert d["dominated_components"] == 2 and d["actions"]["walk"]["components"] == 4
