"""The protocol end to end on a small real pipeline (synthetic data → real Trainer → real GMM fit → tiny
recognizer), plus its bad-input paths."""

import json

import numpy as np
import pytest

from _evaluate_helpers import fit_gmm_dicts, parsed, synthetic_dataset, tiny_recognizer, train_in_memory
from inrmotion.errors import UserError
from inrmotion.evaluate.motion_sets import (check_gmms, generated_motion_set, load_run_gmms, real_motion_set,
                                            reconstructed_motion_set, sample_codes)
from inrmotion.evaluate.protocol import EvalConfig, evaluate
from inrmotion.evaluate.report import markdown, quality_bar, summary_markdown, write_report
from inrmotion.generative.sampler import sample_code


@pytest.fixture(scope="module")
def pipeline():
    ds = synthetic_dataset()
    run = train_in_memory(ds, epochs=30)
    gmm_dicts = fit_gmm_dicts(run)
    return ds, run, gmm_dicts, parsed(gmm_dicts), tiny_recognizer(ds)


@pytest.fixture(scope="module")
def result(pipeline):
    ds, run, _, gmms, rec = pipeline
    return evaluate(run, gmms, rec, EvalConfig(replications=3), log=lambda *_: None)


def test_real_row_is_the_reference(result):
    real = result["rows"]["real"]
    assert real["accuracy"]["mean"] >= 0.9
    # Two passes over the same real data: FID far below the generated row's from a barely trained model.
    assert real["fid"]["mean"] < 0.1 * result["rows"]["generated"]["fid"]["mean"]
    assert set(real) == {"fid", "accuracy", "diversity", "multimodality", "mms"}
    per_action = result["accuracy_per_action"]["generated"]
    assert set(per_action) == {"class0", "class1", "class2"}
    # Equal class sizes: the overall accuracy is the mean of the per-action accuracies.
    assert np.mean([v["mean"] for v in per_action.values()]) == pytest.approx(
        result["rows"]["generated"]["accuracy"]["mean"])
    # Multimodality is the mean over actions, replication by replication: so are the per-action means
    for key in ("real", "generated", "replay"):
        mm = result["multimodality_per_action"][key]
        assert set(mm) == {"class0", "class1", "class2"}
        assert np.mean([v["mean"] for v in mm.values()]) == pytest.approx(result["rows"][key]["multimodality"]["mean"])
    for row in result["rows"].values():
        for entry in row.values():
            assert np.isfinite(entry["mean"]) and entry["ci95"] >= 0


def test_reconstructed_row_decodes_the_training_code_means(pipeline, result):
    """Two code paths agree: the evaluation's reconstructed set and training's reconstruction error."""
    from inrmotion.train.batches import PackedMotions
    from inrmotion.train.reconstruction import reconstruction_errors

    ds, run, *_ = pipeline
    recon, real = reconstructed_motion_set(run), real_motion_set(ds)
    assert recon.lengths.tolist() == ds.lengths().tolist() and recon.labels.tolist() == ds.labels().tolist()
    err = np.concatenate([np.linalg.norm(a - b, axis=-1).mean(-1) for a, b in zip(recon.joints, real.joints)])
    expected = reconstruction_errors(run.decoder, run.sequence_mu, run.action_mu, run.composition,
                                     PackedMotions.from_dataset(ds), ds.skeleton)["mpjpe_global_m"]
    assert err.mean() == pytest.approx(expected, rel=1e-4)
    # The decoder's ceiling: reconstructions are recognised at least as well as GMM samples.
    rows = result["rows"]
    assert set(rows) == {"real", "reconstructed", "generated", "replay"}
    assert rows["reconstructed"]["accuracy"]["mean"] >= rows["generated"]["accuracy"]["mean"]
    assert "Reconstructed (training code means, no GMM)" in markdown(result)


def test_bone_lengths_are_kept_by_construction(result):
    for kind in ("real", "generated"):
        assert result["motion"][kind]["bone_length_error_max_m"]["mean"] < 1e-5


def test_small_sets_use_the_documented_fallback(result):
    # 18 sequences < S_d = 200 pairs: exact all-pairs diversity, and the report says so.
    assert any("all 153 distinct pairs" in w for w in result["warnings"])
    assert any("diversity_fallback" in w for w in result["warnings"])


def test_generation_follows_the_real_actions_lengths_and_seeds(pipeline):
    ds, run, _, gmms, _ = pipeline
    labels, lengths = ds.labels(), ds.lengths()
    seeds = 7 + np.arange(len(labels))
    codes, used = sample_codes(gmms, labels, lengths, seeds)
    assert np.array_equal(used, lengths)
    ref = sample_code(gmms[int(labels[5])], int(lengths[5]), 7 + 5)
    assert np.array_equal(codes[5], ref.code.astype(np.float32))
    gen = generated_motion_set(run, gmms, labels, lengths, seeds, batch=4)
    assert [j.shape[0] for j in gen.joints] == list(lengths)
    assert np.array_equal(gen.labels, labels)
    one = run.decode(codes[5:6], int(lengths[5]))["joints"][0].numpy()
    assert np.allclose(gen.joints[5], one, atol=1e-5)


def test_evaluation_is_reproducible(pipeline):
    ds, run, _, gmms, rec = pipeline
    real = real_motion_set(ds)
    a = evaluate(run, gmms, rec, EvalConfig(replications=1, seed=3), log=lambda *_: None, real_set=real)
    b = evaluate(run, gmms, rec, EvalConfig(replications=1, seed=3), log=lambda *_: None, real_set=real)
    c = evaluate(run, gmms, rec, EvalConfig(replications=1, seed=4), log=lambda *_: None, real_set=real)
    assert a["rows"] == b["rows"]
    assert a["rows"]["generated"]["fid"] != c["rows"]["generated"]["fid"]


def test_report_files(result, tmp_path):
    js, md = write_report(result, tmp_path / "reports", "tiny")
    assert json.loads(js.read_text())["rows"] == result["rows"]
    text = md.read_text()
    assert "| Real (two passes) |" in text and "| Generated (mlp) |" in text and "Short" in text
    assert markdown(result).count("\n| ") >= 6
    bar = dict((c, ok) for c, _, ok in quality_bar(result))
    # Each verdict follows its measured value.
    assert bar["accuracy ≥ 0.95"] == (result["rows"]["generated"]["accuracy"]["mean"] >= 0.95)
    assert "## Quality bar" in text
    summary = summary_markdown([result, result])
    assert summary.count("INR-Motion mlp (tiny)") == 2 and "HumanAct12, a different dataset" in summary


def test_report_carries_the_slider_sweep_and_novelty_calibration(result):
    """Every length of every action's range is swept, its worst lengths reach the report and the quality
    bar; novelty carries its calibration rows with verdicts."""
    sweep = result["slider_sweep"]
    for name, a in sweep["actions"].items():
        assert [r["length"] for r in a["rows"]] == list(range(a["rows"][0]["length"], a["rows"][-1]["length"] + 1))
        assert len(a["plausibility_worst"]) == min(3, a["lengths"])
    cal = result["novelty"]["calibration"]
    assert set(cal) == {"prefix_80", "prefix_60", "code_at_80", "replay"}
    assert all("holds" in c["verdict"] for c in cal.values())
    text = markdown(result)
    assert "## Slider sweep: every length the app offers" in text and "**Calibration**" in text
    bar = dict((c, ok) for c, _, ok in quality_bar(result))
    over = sum(len(a["plausibility_over_bar"]) for a in sweep["actions"].values())
    assert bar["drawn codes ≤ 1.5× as far from the data as at trained lengths, at every slider length"] == (over == 0)


def test_recognizer_of_another_dataset_is_refused(pipeline):
    _, run, _, gmms, _ = pipeline
    other = tiny_recognizer(synthetic_dataset(seed=1), epochs=1)
    with pytest.raises(UserError, match="fingerprint"):
        evaluate(run, gmms, other, EvalConfig(replications=1), log=lambda *_: None)


def test_run_without_gmms(pipeline, tmp_path):
    ds = pipeline[0]
    with pytest.raises(UserError, match="inrmotion fit --run"):
        load_run_gmms(tmp_path, ds.action_names, ds.labels())
    from inrmotion.generative.gmm_json import write_json_atomic

    (tmp_path / "gmm").mkdir()
    write_json_atomic(tmp_path / "gmm" / "class0.json", pipeline[2][0])
    with pytest.raises(UserError, match="class1"):
        load_run_gmms(tmp_path, ds.action_names, ds.labels())
    for a in (1, 2):
        write_json_atomic(tmp_path / "gmm" / f"class{a}.json", pipeline[2][a])
    gmms = load_run_gmms(tmp_path, ds.action_names, ds.labels())
    check_gmms(gmms, pipeline[1])
    wrong = dict(pipeline[2][0], composition="add")
    write_json_atomic(tmp_path / "gmm" / "class0.json", wrong)
    with pytest.raises(UserError, match="composition"):
        check_gmms(load_run_gmms(tmp_path, ds.action_names, ds.labels()), pipeline[1])


def test_bad_protocol_settings():
    with pytest.raises(UserError, match="replications"):
        EvalConfig(replications=0).validate()
    with pytest.raises(UserError, match="slider-seeds"):
        EvalConfig(slider_seeds=1).validate()
