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
    assert {k: v for k, v in per_action.items() if not k.startswith("z:")} == \
        {"a": pytest.approx(0.0, abs=1e-6), "b": pytest.approx(0.0, abs=1e-6)}
    assert per_action["z:a"] < NV.COPY_Z and per_action["z:b"] < NV.COPY_Z  # Meehan's statistic agrees
    summary = NV.summarise_rows([(row, per_action)])
    assert not summary["bar"]["ratio_ok"] and summary["bar"]["actions_below"] == ["a", "b"]
    assert NV.calibration_verdict(summary) == {"flagged_in": ["a", "b"], "missed_in": [], "holds": True}


def test_fresh_motions_from_the_same_distribution_are_novel(training):
    joints, labels, ref = training
    fresh = random_motions(np.random.default_rng(2), 120)
    row, per_action = NV.row_novelty(ref.nearest(fresh, labels), labels, ref, ACTIONS)
    assert 0.85 < row["ratio"] < 1.2
    assert all(0.8 < v < 1.25 for k, v in per_action.items() if not k.startswith("z:"))
    assert row["copied_fraction"] == 0.0  # nothing within 1 cm-noise reconstruction error of a training motion
    assert all(abs(v) < 3 for k, v in per_action.items() if k.startswith("z:"))
    summary = NV.summarise_rows([(row, per_action)] * 2)
    assert summary["bar"]["ratio_ok"] and summary["bar"]["per_action_ok"]
    assert NV.calibration_verdict(summary)["missed_in"] == ["a", "b"]  # a fresh row is not a copy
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


def test_prefixes_and_windows_of_training_motions_are_copies(training):
    """The failure of the resampled distance: a copy of the first 80 % (or any window) of a training motion,
    time-resampled against the whole motion, looked new (ratio 0.98 on the shipped data). The window
    distance sees it: ratio 0, flagged."""
    joints, labels, ref = training
    prefixes = [j[:int(0.8 * len(j))] for j in joints]
    middles = [j[3:3 + len(j) // 2] for j in joints]
    for rows in (prefixes, middles):
        nn = ref.nearest(rows, labels)
        assert np.allclose(nn["distance"], 0.0, atol=1e-5)
        assert NV.row_novelty(nn, labels, ref, ACTIONS)[0]["ratio"] == pytest.approx(0.0, abs=1e-5)
    # the resampled distance alone does not see the prefix (the mutant this test guards against)
    resampled_only = [NV.motion_distance(p, j) for p, j in zip(prefixes, joints)]
    assert np.median(resampled_only) > 0.03
    a, b = joints[0], joints[0][5:15]
    assert NV.window_distance(b, a) == pytest.approx(0.0, abs=1e-9) and NV.window_distance(a, b) == float("inf")


def test_leave_one_performance_out_and_unjudgeable_actions():
    """Augmented versions of one clip are one performance: the reference leaves all of them out, and an
    action with a single performance cannot be judged."""
    rng = np.random.default_rng(5)
    base = random_motions(rng, 6, lengths=(30,))
    # action 0: 3 performances × 2 augmentations (the same motion + 5 mm); action 1: one performance × 4
    joints = [base[k // 2] + rng.normal(0, 0.005, base[0].shape) for k in range(6)] + \
             [base[5] + rng.normal(0, 0.005, base[0].shape) for _ in range(4)]
    labels = np.array([0] * 6 + [1] * 4)
    sources = [f"clip{k // 2} | mirror" for k in range(6)] + ["solo | speed x1.1"] * 4
    ref = NV.TrainingReference(joints, labels, None, sources=sources)
    assert ref.performance_count == {0: 3, 1: 1} and ref.judgeable(0) and not ref.judgeable(1)
    assert np.all(ref.loo["distance"][:6] < 0.02)  # plain leave-one-out: the twin augmentation
    assert np.all(ref.lopo["distance"][:6] > 0.1)  # leave-one-performance-out: another clip
    assert np.all(ref.performances[ref.lopo["index"][:6]] != ref.performances[:6])
    assert np.all(np.isnan(ref.lopo["distance"][6:]))
    real = NV.real_novelty(ref, ACTIONS)
    assert real["unjudgeable"] == ["b"] and real["summary"]["nn_same_clip_fraction"]["mean"] == 1.0
    row, per_action = NV.row_novelty(ref.nearest(joints, labels), labels, ref, ACTIONS)
    assert "b" not in per_action and "z:b" not in per_action and row["ratio"] < 0.1


def test_mann_whitney_z_sign_and_size():
    rng = np.random.default_rng(3)
    ref = rng.uniform(1, 2, 200)
    assert NV.mwu_z(ref * 0.5, ref) < -10 and abs(NV.mwu_z(rng.uniform(1, 2, 200), ref)) < 3
    assert NV.mwu_z(np.array([1.0]), ref) is None


def test_the_judge_flags_a_decoded_copy_that_the_data_space_misses(training):
    """Reconstructions 4 cm off the training motions (a blurring decoder): replaying them is 4 cm from the
    data — as far as fresh motions may be — but at distance 0 from the reconstructions."""
    joints, labels, _ = training
    rng = np.random.default_rng(9)
    recon = [j + np.concatenate([np.zeros((len(j), 1, 3)), rng.normal(0, 0.15, (len(j), J - 1, 3))], axis=1)
             for j in joints]
    judge = NV.NoveltyJudge(joints, labels, recon, None, ACTIONS)
    s = judge.summarise([judge.row(recon, labels)])
    assert s["decoded"]["summary"]["ratio"]["mean"] == pytest.approx(0.0, abs=1e-6)
    assert s["verdict"]["holds"] and not s["bar"]["ratio_ok"]
    assert "decoded" in judge.real() and judge.real()["unjudgeable"] == []
