"""The shipped default-mlp run is reproducible from its committed config (epoch-true presets, docs/training.md,
"Reproducibility"): a fresh run's first 50 epochs give the losses in reports/shipped-runs/default-mlp/losses.jsonl
bit for bit in the run's determinism context, and within the measured cross-machine tolerance anywhere else."""

import json
from pathlib import Path

import pytest
import torch

from inrmotion.train.config import TrainConfig
from inrmotion.train.datasets import load_training_dataset
from inrmotion.train.determinism import context_differences, determinism_context
from inrmotion.train.trainer import Trainer

SHIPPED = Path(__file__).resolve().parents[2] / "reports" / "shipped-runs" / "default-mlp"
EPOCHS = 50
# Cross-machine bounds, from the drift measured on an AMD EPYC against the Xeon's log (docs/training.md,
# "Reproducibility"; scripts/reproduction_drift.py) under ATEN_CPU_CAPABILITY default / avx2 / avx512 and 1 or 2
# threads. Per epoch e, each loss term within min(CAP, FIRST · 2^(e−1)) relative: the drift starts at one
# rounding (≤ 1.1e-6) and about doubles per epoch; the bound is ≥ 8× every measured epoch's drift up to epoch
# 16, and CAP (measured ≤ 0.25) is all that is left once the runs have decorrelated (~epoch 15). The mean of
# each term over epochs WINDOW within WINDOW_TOLERANCE (measured ≤ 0.023).
FIRST, CAP = 5e-5, 1.0
WINDOW, WINDOW_TOLERANCE = range(31, 51), 0.1
MUTANT_EPOCHS = 4


def tolerance(epoch: int) -> float:
    return min(CAP, FIRST * 2.0 ** (epoch - 1))


def shipped_context() -> tuple[dict, str]:
    """The context the shipped run was trained in: its summary's, or (a run recorded before summaries had
    one) the determinism.json written beside it, which says how each field is known."""
    summary = json.loads((SHIPPED / "summary.json").read_text())
    if "determinism" in summary:
        return summary["determinism"], "summary.json"
    return json.loads((SHIPPED / "determinism.json").read_text())["context"], "determinism.json"


def outside_tolerance(got: dict, want: dict) -> list[str]:
    """The loss terms of one epoch record that differ from the shipped record by more than tolerance()."""
    bound = tolerance(want["epoch"])
    bad = []
    for phase in ("code_pass", "decoder_pass"):
        for term, w in want[phase].items():
            rel = abs(got[phase][term] - w) / abs(w)
            if not rel <= bound:  # NaN fails too
                bad.append(f"epoch {want['epoch']} {phase}.{term}: {got[phase][term]!r} vs {w!r} "
                           f"(relative {rel:.2e} > {bound:.1e})")
    return bad


def _train(dataset, overrides: dict | None = None, epochs: int = EPOCHS, stop_outside: bool = False):
    """The shipped config (with dotted-field overrides), trained epoch by epoch in its own thread count."""
    raw = json.loads((SHIPPED / "config.json").read_text())
    for key, value in (overrides or {}).items():
        node = raw
        *parents, leaf = key.split(".")
        for part in parents:
            node = node[part]
        node[leaf] = value
    cfg = TrainConfig.from_dict(raw)
    want = [json.loads(line) for line in (SHIPPED / "losses.jsonl").read_text().splitlines()[:epochs]]
    previous = torch.get_num_threads()
    torch.set_num_threads(cfg.threads)  # the shipped run's thread count (part of its context)
    try:
        trainer = Trainer(cfg, dataset, None, progress=False)
        got = []
        for w in want:
            got.append(trainer.train_epoch())
            if stop_outside and outside_tolerance(got[-1], w):
                break
        context = determinism_context()
    finally:
        torch.set_num_threads(previous)
    return got, want, context, dataset.content_digest()


@pytest.fixture(scope="module")
def dataset():
    return load_training_dataset(TrainConfig.from_dict(json.loads((SHIPPED / "config.json").read_text())))


@pytest.fixture(scope="module")
def fresh_run(dataset):
    return _train(dataset)


def test_epochs_and_schedule_are_the_shipped_runs(fresh_run):
    """Integer and pure-Python quantities (epoch numbers, the cosine factor) are exact on every machine."""
    got, want, _, _ = fresh_run
    assert [(g["epoch"], g["lr_factor"]) for g in got] == [(w["epoch"], w["lr_factor"]) for w in want]


def test_first_epochs_are_reproduced_bit_for_bit_in_the_shipped_context(fresh_run):
    got, want, context, digest = fresh_run
    recorded, source = shipped_context()
    summary = json.loads((SHIPPED / "summary.json").read_text())
    differences = context_differences(recorded, context)
    if digest != summary["dataset"]["content_digest"]:
        differences.insert(0, f"dataset content digest: {summary['dataset']['content_digest'][:12]}… → {digest[:12]}…")
    if differences:
        pytest.skip(f"bit-exact only in the shipped run's determinism context ({SHIPPED.name}/{source}); here "
                    f"{'; '.join(differences)}. test_first_epochs_are_within_the_cross_machine_tolerance "
                    "checks this machine")
    for g, w in zip(got, want):
        assert (g["code_pass"], g["decoder_pass"]) == (w["code_pass"], w["decoder_pass"]), g["epoch"]


def test_first_epochs_are_within_the_cross_machine_tolerance(fresh_run):
    got, want, _, _ = fresh_run
    bad = [line for g, w in zip(got, want) for line in outside_tolerance(g, w)]
    assert bad == [], "\n".join(bad[:10])
    for phase in ("code_pass", "decoder_pass"):
        for term in want[0][phase]:
            mean = [sum(r[phase][term] for r in runs[WINDOW.start - 1:WINDOW.stop - 1]) / len(WINDOW)
                    for runs in (got, want)]
            assert abs(mean[0] - mean[1]) <= WINDOW_TOLERANCE * abs(mean[1]), \
                f"{phase}.{term}, mean of epochs {WINDOW.start}–{WINDOW.stop - 1}: {mean[0]!r} vs {mean[1]!r}"


@pytest.mark.parametrize("field, value", [("optim.decoder_lr", 0.00202), ("loss.velocity", 101.0)])
def test_the_tolerant_check_catches_a_real_change(dataset, field, value):
    """A 1 % change of the decoder's learning rate or of one loss weight leaves the tolerance within a few
    epochs, so the tolerance does not hide a changed recipe."""
    got, want, _, _ = _train(dataset, {field: value}, epochs=MUTANT_EPOCHS, stop_outside=True)
    assert outside_tolerance(got[-1], want[len(got) - 1]), \
        f"{field} = {value} stayed within the tolerance for {len(got)} epochs"


@pytest.mark.parametrize("preset", ["default-mlp", "default-transformer"])
def test_presets_are_the_shipped_runs_configs(preset):
    """`npm run train` retrains the shipped model: each preset is field for field its shipped run's config."""
    from inrmotion.train.presets import get_preset

    shipped = json.loads((SHIPPED.parent / preset / "config.json").read_text())
    # Fields added after the run (e.g. model.output_standardisation) take their defaults, which keep the
    # behaviour the run had; every field the run recorded must equal the preset's.
    assert get_preset(preset).to_dict() == TrainConfig.from_dict(shipped).to_dict()
