"""python -m inrmotion.evaluate.comparison: the INR-vs-ACTOR table from the committed evaluation reports."""

import json
from pathlib import Path

import pytest

from inrmotion.errors import UserError
from inrmotion.evaluate.comparison import comparison_markdown, main

REPORTS = Path(__file__).parents[2] / "reports"
FILES = [str(REPORTS / f"{n}.json") for n in ("default-mlp", "default-transformer", "default-actor", "default-actor-budget")]


def test_rows_and_bins_from_the_reports(tmp_path):
    out = tmp_path / "cmp.md"
    assert main([*FILES, "--out", str(out)]) == 0
    text = out.read_text()
    actor = json.loads(Path(FILES[2]).read_text())
    g = actor["rows"]["generated"]
    row = next(ln for ln in text.splitlines() if ln.startswith("| ACTOR baseline") and "epoch" in ln)
    assert f"{g['fid']['mean']:.3f} ± {g['fid']['ci95']:.3f}" in row and f"{g['accuracy']['mean']:.3f}" in row
    for name in ("INR-Motion mlp", "INR-Motion transformer", "Real data (two passes)"):
        assert name in text
    # every row names its training budget from its run's summary.json
    budget = json.loads((REPORTS / "shipped-runs" / "default-actor-budget" / "summary.json").read_text())
    assert f"{budget['epochs']} epochs, {budget['train_seconds']:.0f} s" in text
    mid = actor["length_bins"]["reconstructed"]["45-74"]["accuracy"]["mean"]
    assert f"{mid:.3f}" in text  # the bin around ACTOR's 60 training frames
    assert text == (REPORTS / "actor-comparison.md").read_text().replace(
        "reports/default", str(REPORTS / "default"))  # the committed table is this command's output


def test_a_report_without_bins_is_refused():
    results = [json.loads(Path(f).read_text()) for f in FILES]
    del results[1]["length_bins"]
    with pytest.raises(UserError, match="no 'length_bins'"):
        comparison_markdown(results, FILES)
