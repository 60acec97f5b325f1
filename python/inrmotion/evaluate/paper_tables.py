"""The paper's published numbers (HumanAct12) that reports/ablations.md shows beside ours: the one place they are
typed in.

Source: P. Cervantes, Y. Sekikawa, I. Sato, K. Shinoda, "Implicit Neural Representations for Variable Length
Human Motion Generation", ECCV 2022, arXiv:2203.13694 — the main comparison table and the appendix's ablation
Tables 4–7 (appendix B.1–B.4), all on HumanAct12 with the Action2Motion recognizer.

Only numbers read from the paper belong here, as it prints them: each value with its 95% confidence interval,
(mean, ci), three decimals. Rows are labelled like our ablation rows ("MLP, log σ² init 1", "Transformer, C60",
"MLP, 15 components", …), with the metrics the paper reports (keys of ``METRICS``); Tables 4, 6 and 7 report no
MMS. Table 6's R10 MLP accuracy interval is printed as ±.065 (its diversity's value); it is quoted as printed.
After a change, re-render the report without re-running anything:
``inrmotion ablations --from-json reports/ablations.json --force``.
"""

from __future__ import annotations

CITATION = "Cervantes et al., ECCV 2022, arXiv:2203.13694"
METRICS = ("fid", "accuracy", "diversity", "multimodality", "mms")

# Our table key -> the paper's table number (appendix).
TABLE_NUMBERS = {"logvar": 4, "gmm": 5, "temporal": 6, "composition": 7}

# Our table key -> published rows: [{"label": ..., "fid": (mean, ci95), ...}]. Empty: not quoted.
def _row(label: str, fid, accuracy, diversity, multimodality, mms=None) -> dict:
    row = {"label": label, "fid": fid, "accuracy": accuracy, "diversity": diversity, "multimodality": multimodality}
    return row if mms is None else {**row, "mms": mms}


ABLATIONS: dict[str, list[dict]] = {
    # Table 4 (B.1): log-variance initialisation of the codes.
    "logvar": [
        _row("MLP, log σ² init 1", (0.114, 0.001), (0.970, 0.001), (6.786, 0.057), (2.507, 0.034)),
        _row("MLP, log σ² init 0", (0.163, 0.002), (0.955, 0.001), (6.868, 0.063), (2.706, 0.034)),
        _row("MLP, log σ² init -10", (0.277, 0.004), (0.881, 0.002), (6.794, 0.059), (3.340, 0.036)),
        _row("Transformer, log σ² init 1", (4.355, 0.022), (0.536, 0.002), (6.195, 0.053), (3.619, 0.049)),
        _row("Transformer, log σ² init 0", (1.812, 0.016), (0.709, 0.003), (6.559, 0.054), (3.540, 0.037)),
        _row("Transformer, log σ² init -10", (0.088, 0.003), (0.973, 0.001), (6.881, 0.048), (2.569, 0.040)),
    ],
    # Table 5 (B.2): number of GMM components, MLP.
    "gmm": [
        _row("MLP, 1 component", (0.351, 0.004), (0.915, 0.002), (6.761, 0.048), (2.985, 0.040), (1.155, 0.005)),
        _row("MLP, 3 components", (0.209, 0.002), (0.943, 0.001), (6.755, 0.043), (2.753, 0.044), (1.015, 0.004)),
        _row("MLP, 5 components", (0.172, 0.003), (0.965, 0.001), (6.792, 0.041), (2.625, 0.031), (0.924, 0.005)),
        _row("MLP, 10 components", (0.125, 0.002), (0.971, 0.001), (6.792, 0.043), (2.698, 0.033), (0.902, 0.003)),
        _row("MLP, 15 components", (0.114, 0.001), (0.970, 0.001), (6.786, 0.057), (2.507, 0.034), (0.884, 0.004)),
    ],
    # Table 6 (B.3): temporal mini-batch, R-N random or C-N consecutive frames.
    "temporal": [
        _row("MLP, R5", (0.114, 0.001), (0.970, 0.001), (6.786, 0.057), (2.507, 0.034)),
        _row("MLP, R10", (0.141, 0.003), (0.965, 0.065), (6.856, 0.065), (2.634, 0.040)),
        _row("Transformer, R5", (0.214, 0.004), (0.938, 0.001), (6.755, 0.061), (2.877, 0.031)),
        _row("Transformer, C5", (0.498, 0.009), (0.877, 0.002), (6.674, 0.055), (3.208, 0.041)),
        _row("Transformer, C60", (0.088, 0.003), (0.973, 0.001), (6.881, 0.048), (2.569, 0.040)),
    ],
    # Table 7 (B.4): composition of sequence and action code.
    "composition": [
        _row("MLP, concat", (0.114, 0.001), (0.970, 0.001), (6.786, 0.057), (2.507, 0.034)),
        _row("MLP, add", (0.123, 0.003), (0.960, 0.001), (6.798, 0.058), (2.642, 0.042)),
        _row("Transformer, concat", (0.090, 0.002), (0.959, 0.001), (6.861, 0.045), (2.737, 0.026)),
        _row("Transformer, add", (0.088, 0.003), (0.973, 0.001), (6.881, 0.048), (2.569, 0.040)),
    ],
}

NOT_QUOTED = "the paper's appendix gives no values for this table"

# The main comparison on HumanAct12 (Action2Motion recognizer, 60 frames), as published and as the project's
# specification quotes it, digits as printed: (row, FID, accuracy, diversity, multimodality).
# evaluate/report.py's PAPER_HUMANACT12 (the README's context table) still types the same strings once more; it
# should become `from inrmotion.evaluate.paper_tables import MAIN_COMPARISON as PAPER_HUMANACT12`.
MAIN_COMPARISON = [
    ("Real data", "0.020", "0.997", "6.85", "2.45"),
    ("ACTOR", "0.12", "0.955", "6.84", "2.53"),
    ("INR (paper, Transformer)", "0.088", "0.973", "6.881", "2.569"),
]
