"""The ablation script end to end at toy size (synthetic data, a few epochs): tables, report, agreement; the
paper's published rows beside ours and the trend sentence generated from both."""

import copy
import json
from pathlib import Path

import pytest

from _evaluate_helpers import synthetic_dataset
from inrmotion.errors import UserError
from inrmotion.evaluate.ablation_report import ablation_markdown
from inrmotion.evaluate.ablations import AblationConfig, run_ablations
from inrmotion.evaluate.recognizer import torch_threads


@pytest.mark.slow
def test_ablation_report_at_toy_size(tmp_path):
    cfg = AblationConfig(out=tmp_path / "ablations.md", only=["composition", "gmm"], replications=2,
                         actions=["class0", "class1", "class2"], per_class=4, mlp_epochs=3, recognizer_epochs=3,
                         gmm_components=(1, 3), transformer_epochs=2, transformer_rows=True, gmm_attempts=2)
    with torch_threads(1):  # small matmuls: 1 thread is far faster than 2 on the shared cores
        result = run_ablations(cfg, log=lambda *_: None, dataset=synthetic_dataset())
    assert set(result["tables"]) == {"composition", "gmm"}
    assert [r["label"] for r in result["tables"]["composition"]] == \
        ["MLP, concat", "MLP, add", "Transformer, add", "Transformer, concat"]
    comps = [r["gmm_components_mean"] for r in result["tables"]["gmm"]]
    assert comps[0] == 1.0 and comps[1] <= 3
    # The concat row of Table 7 and the GMM rows reuse one trained run (same epochs, same reconstruction).
    assert len({r["mpjpe_root_relative_m"] for r in result["tables"]["gmm"]}) == 1
    text = (tmp_path / "ablations.md").read_text()
    assert "Table 7" in text and "Table 5" in text and "HumanAct12" in text and "— published (HumanAct12)" in text
    assert "the paper's setting is **MLP, concat**" in text
    assert "Transformer, add: not run" not in text  # the rows ran
    assert "(these fits tried 2; `" in text  # gmm_attempts reached the fits' report
    assert json.loads((tmp_path / "ablations.json").read_text())["tables"]["gmm"][0]["label"] == "MLP, 1 component"


def test_unknown_table_is_a_user_error(tmp_path):
    with pytest.raises(UserError, match="unknown table"):
        run_ablations(AblationConfig(out=tmp_path / "a.md", only=["nope"]), log=lambda *_: None,
                      dataset=synthetic_dataset())


REPORTS = Path(__file__).resolve().parents[2] / "reports"


def _committed():
    return json.loads((REPORTS / "ablations.json").read_text())


def test_the_committed_report_is_the_rendering_of_its_json():
    """reports/ablations.md is generated, never edited by hand: re-render it with --from-json."""
    assert (REPORTS / "ablations.md").read_text() == ablation_markdown(_committed())


def _with_fids(result: dict, fids: dict[str, float]) -> dict:
    """A copy of a report whose rows with these labels have these generated FIDs (other rows unchanged)."""
    result = copy.deepcopy(result)
    for rows in result["tables"].values():
        for r in rows:
            if r["label"] in fids:
                r["rows"]["generated"]["fid"]["mean"] = fids[r["label"]]
    return result


def test_published_rows_sit_in_our_tables_and_the_trend_sentence_comes_from_the_numbers():
    # Invented for this test (NOT the paper's values): they exercise the rendering and the trend logic, on the
    # committed report with our FIDs set to known values.
    ours = _with_fids(_committed(), {"MLP, concat": 0.42, "MLP, add": 0.75, "MLP, log σ² init 1": 0.42,
                                      "MLP, log σ² init 0": 0.486, "MLP, log σ² init -10": 0.728})
    published = {
        "composition": [{"label": "MLP, concat", "fid": 0.1, "accuracy": 0.9}, {"label": "MLP, add", "fid": 0.2}],
        "logvar": [{"label": "MLP, log σ² init 1", "fid": 0.5}, {"label": "MLP, log σ² init 0", "fid": 0.3},
                   {"label": "MLP, log σ² init -10", "fid": 0.4}],
    }
    text = ablation_markdown(ours, published)
    table7 = text[text.index("## Table 7"):]
    assert "| MLP, concat — published (HumanAct12) | 0.100 | 0.900 | – | – | – | – | – | – |" in table7
    # ours: concat 0.420 < add 0.750, as the invented paper rows
    assert "ours with **MLP, concat** (0.420); 1 of 1 pairs of settings are ordered alike — our trend agrees." in table7
    table4 = text[text.index("## Table 4"):text.index("## Table 5")]
    # ours: init 1 (0.420) < 0 (0.486) < -10 (0.728); the invented paper rows put 0 first
    assert ("the paper's FID is lowest with **MLP, log σ² init 0** (0.300), ours with **MLP, log σ² init 1** "
            "(0.420); 1 of 3 pairs of settings are ordered alike — our trend differs.") in table4
    assert "Table 5 (HumanAct12" in text and "published values not quoted" in text[text.index("## Table 5"):]


def test_without_published_values_the_report_says_so_and_names_the_rows_not_run():
    # The committed report without its Transformer rows of Tables 6/7 and with 3 GMM attempts: a run without
    # --transformer-rows --gmm-attempts 100
    result = copy.deepcopy(_committed())
    for name in ("temporal", "composition"):
        result["tables"][name] = [r for r in result["tables"][name] if not r["label"].startswith("Transformer")]
    result["config"].update(transformer_rows=False, gmm_attempts=3)
    text = ablation_markdown(result, {})
    for n in (4, 5, 6, 7):
        assert f"Paper Table {n} (HumanAct12, Cervantes et al., ECCV 2022, arXiv:2203.13694, appendix): " \
               "published values not quoted" in text
    run = "PYTHONHASHSEED=0 python/.venv/bin/inrmotion ablations"
    assert f"- Transformer, C60: not run at CPU size (`{run} --only temporal --transformer-rows`)." in text
    assert f"- Transformer, concat: not run at CPU size (`{run} --only composition --transformer-rows`)." in text
    assert f"`{run} --only gmm --gmm-attempts 100`" in text
    assert "| INR (paper, Transformer) | 0.088 | 0.973 | 6.881 | 2.569 |" in text
    full = ablation_markdown(_committed())  # the committed run has them all: nothing is listed as not run
    assert "not run at CPU size" not in full and "--transformer-rows --gmm-attempts 100" in full


def test_the_report_quotes_every_published_row_with_its_interval():
    """reports/ablations.md shows each of the appendix's Tables 4–7 beside ours: every published row, each value
    with its 95% interval, and a trend sentence per table computed from both."""
    from inrmotion.evaluate.paper_tables import ABLATIONS, TABLE_NUMBERS

    text = (REPORTS / "ablations.md").read_text()
    assert "published values not quoted" not in text
    for name, rows in ABLATIONS.items():
        number = TABLE_NUMBERS[name]
        section = text[text.index(f"## Table {number}"):]
        section = section[:section.index("\n## ", 1)]
        assert len(rows) >= 4, name
        for row in rows:
            fid, acc = row["fid"], row["accuracy"]
            assert (f"| {row['label']} — published (HumanAct12) | {fid[0]:.3f} ± {fid[1]:.3f} | "
                    f"{acc[0]:.3f} ± {acc[1]:.3f} |") in section, (name, row["label"])
        assert f"Paper Table {number} (HumanAct12, Cervantes et al., ECCV 2022, arXiv:2203.13694, appendix), " \
               "against our trend:" in section


APPENDIX = Path(__file__).resolve().parents[3] / "shared" / "paper" / "appendix.txt"


@pytest.mark.skipif(not APPENDIX.is_file(), reason="the paper's appendix text is not beside this checkout")
def test_the_published_values_are_the_appendix_tables():
    """paper_tables.ABLATIONS holds Tables 4–7 as the appendix prints them, row by row, value and interval."""
    import re

    from inrmotion.evaluate.paper_tables import ABLATIONS, METRICS

    text = APPENDIX.read_text()
    printed = []  # every table row of the appendix: its (value, interval) pairs
    for line in text.splitlines():
        pairs = re.findall(r"\$([0-9.]+)\^\{\\pm\s*([0-9.]+)\}\$", line)
        if len(pairs) >= 4:
            printed.append([(float(v), float("0" + c)) for v, c in pairs])
    ours = [[row[m] for m in METRICS if m in row] for name in ("logvar", "gmm", "temporal", "composition")
            for row in ABLATIONS[name]]
    assert ours == printed


def test_the_main_comparison_is_typed_once():
    """The README's HumanAct12 context table (report.PAPER_HUMANACT12) shows paper_tables.MAIN_COMPARISON: while
    report.py still carries its own copy, the two may not differ."""
    from inrmotion.evaluate.paper_tables import MAIN_COMPARISON
    from inrmotion.evaluate.report import PAPER_HUMANACT12

    assert [tuple(r) for r in PAPER_HUMANACT12] == [tuple(r) for r in MAIN_COMPARISON]
