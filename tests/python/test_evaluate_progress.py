"""Completeness per length (evaluate/progress.py) on small motions built by hand, and the new report keys
of protocol.evaluate on the tiny in-memory pipeline."""

import json

import numpy as np
import pytest

from inrmotion.evaluate import progress as PG
from inrmotion.evaluate.motion_sets import MotionSet


def rot_x(a):
    c, s = np.cos(a), np.sin(a)
    R = np.zeros((*np.shape(a), 3, 3))
    R[..., 0, 0], R[..., 1, 1], R[..., 1, 2], R[..., 2, 1], R[..., 2, 2] = 1.0, c, -s, s, c
    return R


def rot_y(a):
    c, s = np.cos(a), np.sin(a)
    R = np.zeros((*np.shape(a), 3, 3))
    R[..., 0, 0], R[..., 0, 2], R[..., 1, 1], R[..., 2, 0], R[..., 2, 2] = c, s, 1.0, -s, c
    return R


def rising(T, rise, J=4, x_speed=0.0):
    """Joints [T, J, 3]: the root rises by `rise` m linearly and moves along X; other joints ride along."""
    t = np.linspace(0.0, 1.0, T)
    root = np.stack([x_speed * t, 0.2 + rise * t, np.zeros(T)], axis=1)
    return root[:, None] + np.linspace(0, 0.5, J)[None, :, None] * np.array([0.0, 1.0, 0.0])


def test_root_height_change_and_displacement():
    j = rising(40, 0.8, x_speed=1.5)
    assert PG.root_height_change(j) == pytest.approx(0.8)
    assert PG.root_displacement(j) == pytest.approx(1.5)
    assert PG.root_height_change(j[::-1]) == pytest.approx(-0.8)


def test_rotation_travelled_counts_every_degree_turned():
    T = 31
    full = rot_x(np.linspace(0, 2 * np.pi, T))  # a backflip's full turn about X
    assert PG.rotation_travelled(full) == pytest.approx(360.0, abs=1e-6)
    # Forward half a turn and back: 360° travelled although it ends where it started.
    back = rot_x(np.concatenate([np.linspace(0, np.pi, 16), np.linspace(np.pi, 0, 16)[1:]]))
    assert PG.rotation_travelled(back) == pytest.approx(360.0, abs=1e-6)
    # Frame-to-frame angle is taken relative to the previous frame, so a constant tilt adds nothing.
    tilted = np.einsum("ij,tjk->tik", rot_y(np.array(0.7)), full)
    assert PG.rotation_travelled(tilted) == pytest.approx(360.0, abs=1e-6)
    assert PG.rotation_travelled(np.broadcast_to(np.eye(3), (10, 3, 3))) == 0.0


def test_heading_change_sign_and_wrap():
    left = rot_y(np.linspace(0, np.pi / 2, 20))  # +Z towards +X: counter-clockwise seen from above
    assert PG.heading_change(left) == pytest.approx(90.0)
    assert PG.heading_change(rot_y(np.linspace(0, -np.pi / 2, 20))) == pytest.approx(-90.0)
    assert PG.heading_change(rot_y(np.linspace(0, 1.5 * np.pi, 20))) == pytest.approx(-90.0)  # 270° wraps
    assert PG.heading_change(rot_y(np.linspace(0, np.pi, 20))) == pytest.approx(180.0)  # (−180, 180]
    # A flip about X (pitch) does not change the heading, even at an initial heading of 40°.
    flip = np.einsum("ij,tjk->tik", rot_y(np.radians(40.0)), rot_x(np.linspace(0, np.radians(320), 30)))
    assert PG.heading_change(flip) == pytest.approx(0.0, abs=1e-6)
    assert PG.heading(flip)[0] == pytest.approx(40.0)
    # A turn of 90° while pitched forward 30°: the twist about Y is still 90°.
    pitched = np.einsum("tij,jk->tik", rot_y(np.linspace(0, np.pi / 2, 20)), rot_x(np.radians(30.0)))
    assert PG.heading_change(pitched) == pytest.approx(90.0)


def test_length_buckets_rule():
    assert PG.length_buckets([50, 60, 70, 80, 90]) == [(50, 90)]  # < 2·3 sequences: one bucket
    assert PG.length_buckets([40] * 10) == [(40, 40)]
    assert PG.length_buckets([]) == []
    dense = np.arange(30, 151)
    b = PG.length_buckets(dense)
    assert b[0] == (30, 34)  # 30·1.15 = 34.5
    assert all(lo2 == hi1 + 1 for (_, hi1), (lo2, _) in zip(b, b[1:]))  # contiguous, disjoint
    assert b[-1][1] == 150
    # Widened until 3 sequences: 46, 47, then 54 (the get-up's shortest lengths on the embedded set).
    getup = [46, 47, 54, 59, 63, 65, 66, 73, 74, 75]
    assert PG.length_buckets(getup)[0] == (46, 54)
    # A last bucket with fewer than 3 joins the previous one; equal lengths never split.
    assert PG.length_buckets([30, 30, 31, 60, 61, 62, 100]) == [(30, 31), (60, 100)]
    assert PG.length_buckets([30, 31, 31, 31, 31, 60, 61, 62]) == [(30, 31), (60, 62)]
    for lengths in (getup, dense, [30, 30, 31, 60, 61, 62, 100]):
        counts = [sum(lo <= L <= hi for L in lengths) for lo, hi in PG.length_buckets(lengths)]
        assert sum(counts) == len(lengths) and min(counts) >= 3


def test_measure_verdict_relative_and_near_zero():
    real = np.array([0.70, 0.75, 0.80, 0.85])
    assert PG.measure_verdict("root_height_change_m", real, [0.70])["pass"]  # within 20 % of 0.775
    v = PG.measure_verdict("root_height_change_m", real, [0.30])
    assert not v["pass"] and not v["near_zero"] and v["real_median"] == pytest.approx(0.775)
    # Near zero: |median| below the floor (5 cm) → inside the IQR or within the floor of the median.
    flat = np.array([-0.02, 0.0, 0.01, 0.03])
    assert PG.measure_verdict("root_height_change_m", flat, [0.04])["pass"]
    assert not PG.measure_verdict("root_height_change_m", flat, [0.2])["pass"]
    # Headings clustered at ±180° are compared around their circular centre.
    turn = np.array([178.0, -179.0, 179.5, -178.0])
    assert PG.measure_verdict("heading_change_deg", turn, [-179.5, 179.0])["pass"]
    assert not PG.measure_verdict("heading_change_deg", turn, [0.0])["pass"]
    assert PG.measure_verdict("root_height_change_m", real, [np.nan])["pass"] is None


def test_resample_is_linear_in_time():
    x = np.linspace(0, 1, 11)[:, None] * np.array([1.0, 2.0])
    y = PG.resample(x, 21)
    assert y.shape == (21, 2) and np.allclose(y, np.linspace(0, 1, 21)[:, None] * np.array([1.0, 2.0]))
    assert np.array_equal(PG.resample(x, 11), x)


def test_completeness_flags_a_truncated_short_motion():
    """Real get-ups rise 0.8 m at every length; a generator that decodes the first L frames of one long
    get-up rises only in proportion to L: its short buckets fail the height measure, long ones pass."""
    lengths = np.repeat(np.arange(40, 161, 10), 3)
    labels = np.zeros(lengths.size, dtype=np.int64)
    I = np.broadcast_to(np.eye(3), (200, 3, 3))
    real = MotionSet([rising(T, 0.8) for T in lengths], [], None, labels, lengths, [I[:T] for T in lengths])
    long = rising(160, 0.8)
    trunc = MotionSet([long[:T] for T in lengths], [], None, labels, lengths, [I[:T] for T in lengths])
    res = PG.completeness(PG.set_measures(real), [PG.set_measures(trunc)], labels, lengths, ["getup"])
    cells = res["cells"]
    assert cells[0]["lengths"][0] == 40 and not cells[0]["measures"]["root_height_change_m"]["pass"]
    assert cells[-1]["measures"]["root_height_change_m"]["pass"]
    assert res["shortest_bucket"]["getup"]["real_median"] == pytest.approx(0.8)
    assert res["shortest_bucket"]["getup"]["median"] < 0.3
    same = PG.completeness(PG.set_measures(real), [PG.set_measures(real)], labels, lengths, ["getup"])
    assert same["fraction_passing"] == 1.0 and res["fraction_passing"] < 1.0


# ---- protocol integration (tiny pipeline, 2 replications) ----------------------------------------------

@pytest.fixture(scope="module")
def evaluated():
    from _evaluate_helpers import fit_gmm_dicts, parsed, synthetic_dataset, tiny_recognizer, train_in_memory
    from inrmotion.evaluate.protocol import EvalConfig, evaluate

    ds = synthetic_dataset()
    run = train_in_memory(ds, epochs=30)
    fit_log = {"actions": {"class0": {"intervals": [{"components": 2, "dominated_components": 1},
                                                    {"components": 2, "dominated_components": 0}]},
                           "class1": {"intervals": [{"components": 2, "dominated_components": 0}]},
                           "class2": {"intervals": [{"components": 2, "dominated_components": 2,
                                                     "collapse_test": "radius 10%"}]}}}
    result = evaluate(run, parsed(fit_gmm_dicts(run)), tiny_recognizer(ds), EvalConfig(replications=2),
                      log=lambda *_: None, fit_log=fit_log)
    return result


def _finite(x):
    if isinstance(x, dict):
        return all(_finite(v) for v in x.values())
    if isinstance(x, list):
        return all(_finite(v) for v in x)
    return x is None or isinstance(x, (str, bool)) or np.isfinite(x)


def test_protocol_reports_completeness_novelty_and_replay(evaluated, tmp_path):
    from inrmotion.evaluate.report import markdown, summary_markdown, write_report

    res = evaluated
    assert set(res["rows"]) == {"real", "reconstructed", "generated", "replay"}
    assert set(res["rows"]["replay"]) == {"fid", "accuracy", "diversity", "multimodality", "mms"}
    assert "replay" in res["motion"] and "replay" in res["length_buckets"] and "replay" in res["accuracy_per_action"]
    for key in ("real", "reconstructed", "generated", "replay"):
        c, n = res["completeness"][key], res["novelty"][key]
        assert 0.0 <= c["fraction_passing"] <= 1.0 and c["cells_total"] == 3 * 2 * len(PG.MEASURES)
        assert np.isfinite(n["summary"]["ratio"]["mean"]) and np.isfinite(n["summary"]["median_nn_m"]["mean"])
        assert _finite(c) and _finite(n)
    assert res["completeness"]["real"]["fraction_passing"] == 1.0
    assert res["novelty"]["real"]["summary"]["ratio"]["mean"] == pytest.approx(1.0)
    for key in ("reconstructed", "generated", "replay"):
        assert np.isfinite(res["completeness"][key]["fid_pooled"]["mean"])
        assert 0.0 <= res["novelty"][key]["summary"]["copied_fraction"]["mean"] <= 1.0
    assert res["completeness"]["generated"]["replications_pooled"] == 2
    dom = res["gmm_components"]
    assert dom["dominated_components"] == 3 and dom["components"] == 8
    assert dom["actions"]["class2"]["collapse_test"] == ["radius 10%"]
    js, _ = write_report(res, tmp_path, "tiny")  # allow_nan=False: every number is finite
    assert json.loads(js.read_text())["novelty"] == json.loads(json.dumps(res["novelty"]))
    text = markdown(res)
    for section in ("## Completeness per length (whole motions)", "### Generated vs real per action and length bucket",
                    "## Novelty (data-copying test)", "## GMM components dominated by one training sequence",
                    "Replay (training posteriors"):
        assert section in text
    summary = summary_markdown([res])
    assert "Complete (cells passing)" in summary and "Novelty ratio" in summary and "↳ replay" in summary


def test_old_reports_render_without_the_new_keys(evaluated):
    from inrmotion.evaluate.report import markdown, summary_markdown

    old = {k: v for k, v in evaluated.items()
           if k not in ("completeness", "novelty", "gmm_components", "completeness_rule", "multimodality_per_action")}
    for key in ("rows", "motion", "length_buckets", "accuracy_per_action"):
        old[key] = {k: v for k, v in old[key].items() if k != "replay"}
    text = markdown(old)
    assert "## Novelty" not in text and "Replay" not in text and "## Multimodality per action" not in text
    assert "## Multimodality per action" in markdown(evaluated)
    assert "| – | – |" in summary_markdown([old])


def test_missing_domination_field_shows_a_dash():
    from inrmotion.evaluate.novelty import gmm_domination

    log = {"actions": {"walk": {"intervals": [{"components": 3}, {"components": 2, "dominated_components": 1}]}}}
    d = gmm_domination(log)
    assert d["actions"]["walk"] == {"intervals": 2, "components": 5, "dominated_components": None,
                                    "collapse_test": None}
    assert d["dominated_components"] is None and gmm_domination(None) is None


def test_split_half_floor_is_low_for_few_noisy_sequences_and_high_for_many_alike():
    """The floor of the completeness rule: real data judged against itself by halves. Many sequences with
    the same measure pass every halving; four widely spread ones pass rarely."""
    from inrmotion.evaluate.progress import MEASURES, split_half_floor

    rng = np.random.default_rng(0)
    n_alike, n_noisy = 40, 4
    labels = np.array([0] * n_alike + [1] * n_noisy)
    lengths = np.full(labels.size, 60)
    measures = {m: np.concatenate([1.0 + rng.normal(0, 0.01, n_alike), rng.uniform(0.2, 3.0, n_noisy)])
                for m in MEASURES}
    floor = split_half_floor(measures, labels, lengths, ["alike", "noisy"], splits=20, seed=1)
    by = {c["action"]: c for c in floor["cells"]}
    first = MEASURES[0]
    assert by["alike"]["pass_rate"][first] == 1.0
    assert by["noisy"]["pass_rate"][first] < 0.7
    small = split_half_floor({m: v[:3] for m, v in measures.items()}, labels[:3], lengths[:3], ["alike"])
    assert small["cells"][0]["pass_rate"][first] is None and small["fraction_passing"] is None
