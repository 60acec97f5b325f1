"""`inrmotion recognizer train` and `inrmotion evaluate` through the real CLI on a real (tiny) run folder."""

import json

import pytest

from inrmotion.cli import main


@pytest.mark.slow
def test_cli_train_fit_recognizer_evaluate(tmp_path, capsys):
    run = tmp_path / "tiny"
    assert main(["train", "--preset", "tiny", "--epochs", "3", "--out", str(run), "--no-progress"]) == 0
    # No GMMs yet: a clear error (exit code 2, one line naming the fix), no report written.
    assert main(["evaluate", "--run", str(run), "--out", str(tmp_path / "reports")]) == 2
    assert f"inrmotion fit --run {run}" in capsys.readouterr().err
    assert main(["fit", "--run", str(run)]) == 0
    rec = tmp_path / "rec.pt"
    assert main(["recognizer", "train", "--run", str(run), "--epochs", "2", "--out", str(rec)]) == 0
    assert json.loads(rec.with_suffix(".json").read_text())["num_sequences"] == 4
    assert main(["evaluate", "--run", str(run), "--recognizer", str(rec), "--replications", "2",
                 "--out", str(tmp_path / "reports"), "--name", "tiny-eval"]) == 0
    report = json.loads((tmp_path / "reports" / "tiny-eval.json").read_text())
    assert report["protocol"]["replications"] == 2 and report["dataset"]["num_sequences"] == 4
    assert (tmp_path / "reports" / "tiny-eval.md").read_text().startswith("# Evaluation")
    # The whole-motion measures and the fit log's component counts reach the report.
    assert report["rows"]["replay"] and report["completeness"]["generated"]["cells_total"] > 0
    assert report["novelty"]["generated"]["summary"]["median_nn_m"]["mean"] > 0
    assert report["gmm_components"]["components"] > 0
    # A recognizer whose artifact names another dataset is refused before any sampling.
    from inrmotion.evaluate.recognizer import load_recognizer, save_recognizer

    other = load_recognizer(rec)
    other.meta["dataset_fingerprint"] = "0" * 64
    save_recognizer(other, tmp_path / "other.pt")
    capsys.readouterr()
    assert main(["evaluate", "--run", str(run), "--recognizer", str(tmp_path / "other.pt")]) == 2
    err = capsys.readouterr().err
    assert "fingerprint 000000000000" in err and f"recognizer train --run {run}" in err
