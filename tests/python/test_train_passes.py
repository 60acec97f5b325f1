"""Alternating scheme: the code pass moves only the codes, the decoder pass only the decoder; NaN guard."""

import copy

import pytest
import torch

from inrmotion.train.presets import get_preset
from inrmotion.train.synthetic import synthetic_dataset
from inrmotion.train.trainer import Trainer, TrainingDiverged
from inrmotion.train.checkpoint import load_checkpoint


def _cfg(architecture="mlp"):
    cfg = get_preset("tiny")
    cfg.max_sequences = None
    if architecture == "transformer":
        cfg.model.architecture, cfg.model.composition = "transformer", "add"
        cfg.model.d_model, cfg.model.layers, cfg.model.heads, cfg.model.feedforward = 32, 1, 4, 64
        cfg.model.logvar_init, cfg.temporal, cfg.frames = -10.0, "consecutive", 12
        cfg.optim.decoder_batch = 2
    return cfg


def _snapshot(module):
    return {k: v.detach().clone() for k, v in module.state_dict().items()}


def _same(a, b):
    return all(torch.equal(a[k], b[k]) for k in a)


@pytest.mark.parametrize("architecture", ["mlp", "transformer"])
def test_code_pass_fixes_decoder_and_decoder_pass_fixes_codes(architecture):
    tr = Trainer(_cfg(architecture), synthetic_dataset(6), None, progress=False)
    m = tr.model
    dec0, seq0, act0 = _snapshot(m.decoder), _snapshot(m.sequence_codes), _snapshot(m.action_codes)
    tr._code_pass()
    assert _same(dec0, _snapshot(m.decoder)), "the code pass changed decoder weights"
    assert not _same(seq0, _snapshot(m.sequence_codes)) and not _same(act0, _snapshot(m.action_codes))
    assert all(p.requires_grad for p in m.decoder.parameters())  # restored for the decoder pass
    seq1, act1 = _snapshot(m.sequence_codes), _snapshot(m.action_codes)
    tr._decoder_pass()
    assert _same(seq1, _snapshot(m.sequence_codes)) and _same(act1, _snapshot(m.action_codes)), \
        "the decoder pass changed codes"
    assert not _same(dec0, _snapshot(m.decoder))


def test_nan_stops_with_epoch_and_term_and_keeps_last_checkpoint(tmp_path):
    cfg = _cfg()
    cfg.epochs, cfg.checkpoint_every = 4, 2
    tr = Trainer(cfg, synthetic_dataset(6), tmp_path / "run", progress=False, plot=False)
    tr.run()
    good = load_checkpoint(tmp_path / "run" / "checkpoint.pt")
    tr.cfg.epochs = 8
    with torch.no_grad():
        tr.model.decoder.head.bias[3] = float("nan")  # one rotation channel
    with pytest.raises(TrainingDiverged, match=r"epoch 5: loss term 'rotation' is nan in the code pass"):
        tr.run()
    after = load_checkpoint(tmp_path / "run" / "checkpoint.pt")
    assert after["epoch"] == good["epoch"] == 4
    assert all(torch.equal(after["decoder"][k], good["decoder"][k]) for k in good["decoder"])
    assert all(torch.isfinite(v).all() for v in after["decoder"].values())


def test_tiny_model_reconstructs_four_sequences():
    """Tiny preset (small MLP, 4 sequences) on the embedded set.

    Threshold: relative to the trivial decoder that outputs the training set's mean frame (7.6 cm
    root-relative, 89 cm global here). The four walks differ by only a few cm per joint, so the bar is set
    at 35 % / 15 % of the trivial errors (~2.7 cm / ~13 cm): reaching it needs the codes to separate the
    sequences and the time embedding to resolve the gait phase. Measured: 1.1 cm / 4.0 cm in ~6 s CPU.
    """
    from inrmotion.train.datasets import load_training_dataset

    cfg = get_preset("tiny")
    ds = load_training_dataset(cfg)
    assert len(ds.sequences) == 4
    tr = Trainer(cfg, ds, None, progress=False)
    with torch.no_grad():  # the trivial decoder: every frame is the mean frame
        tr.model.decoder.head.weight.zero_()
        tr.model.decoder.head.bias.zero_()
    start = tr.evaluate()
    summary = tr.run()
    end = summary["reconstruction"]
    assert end["mpjpe_root_relative_m"] < 0.35 * start["mpjpe_root_relative_m"], (start, end)
    assert end["mpjpe_global_m"] < 0.15 * start["mpjpe_global_m"], (start, end)


def test_whole_set_pass_in_length_buckets_equals_one_batch():
    """decoder_batch None with C-N crops: the gradient summed over length buckets (each weighted by its share
    of frames, KL by its share of sequences) is the gradient of one loss over the whole set."""
    cfg = _cfg("transformer")
    cfg.frames, cfg.optim.decoder_batch, cfg.optim.code_batch = 200, None, None  # whole sequences: no crop noise
    cfg.model.logvar_init, cfg.model.dropout = -40.0, 0.0  # code noise e^-20: the two runs see the same codes
    grads = []
    for chunk in (2, 1000):
        tr = Trainer(cfg, synthetic_dataset(7, lengths=(30, 8, 47)), None, progress=False)
        tr.WHOLE_SET_CHUNK = chunk
        captured = []
        tr._step = lambda groups: captured.append([p.grad.clone() for _, ps in groups for p in ps])
        tr._decoder_pass()
        tr._code_pass()
        assert len(captured) == 2  # one step per pass however many chunks
        grads.append(captured)
    for a, b in zip(grads[0], grads[1]):
        for ga, gb in zip(a, b):
            torch.testing.assert_close(ga, gb, rtol=1e-4, atol=1e-6)


@pytest.mark.parametrize("architecture", ["mlp", "transformer"])
def test_velocity_loss_trains_and_is_logged_with_its_frame_share(architecture):
    cfg = _cfg(architecture)
    cfg.loss.velocity = 5.0
    tr = Trainer(cfg, synthetic_dataset(6), None, progress=False)
    if architecture == "mlp":  # R-N with successors: 2N frames per sequence in the pass's frame count
        assert tr._pass_frames() == 2 * cfg.frames * tr.packed.count
    before = _snapshot(tr.model.decoder)
    terms = tr._decoder_pass()
    assert terms["velocity"] > 0 and not _same(before, _snapshot(tr.model.decoder))


def test_contact_term_prices_only_feet_that_stand_in_the_real_motion():
    from inrmotion.train.losses import _contact_term

    # 2 foot points over 3 frames: point 0 stands on the ground (y = 0.02), point 1 is in the air (y = 0.3)
    real = torch.zeros(1, 3, 2, 3)
    real[..., 0, 1], real[..., 1, 1] = 0.02, 0.3
    batch = {"feet": real, "pairs": torch.tensor([[0, 1], [1, 2]]), "mask": torch.ones(1, 3, dtype=torch.bool)}
    assert float(_contact_term(real.clone(), batch)) == 0.0
    flying = real.clone()
    flying[0, :, 1, 0] = torch.tensor([0.0, 0.5, 1.0])  # the airborne point moves: no cost
    assert float(_contact_term(flying, batch)) == 0.0
    sliding = real.clone()
    sliding[0, :, 0, 0] = torch.tensor([0.0, 0.1, 0.2])  # the standing point slides 0.1 m per frame in x
    assert float(_contact_term(sliding, batch)) == pytest.approx(0.1 ** 2 / 2)  # mean over x and z
    lifted = real.clone()
    lifted[0, :, 0, 1] = torch.tensor([0.0, 0.1, 0.2])  # vertical motion is not skating
    assert float(_contact_term(lifted, batch)) == 0.0


def test_contact_term_trains_and_needs_frame_pairs():
    cfg = _cfg("mlp")
    cfg.loss.contact = 10.0
    assert cfg.needs_frame_pairs
    tr = Trainer(cfg, synthetic_dataset(6), None, progress=False)
    assert tr.packed.feet is not None and tr._pass_frames() == 2 * cfg.frames * tr.packed.count
    terms = tr._decoder_pass()
    assert "contact" in terms and terms["contact"] >= 0


def test_two_runs_of_a_preset_give_the_same_losses():
    """Epoch-true presets: the learning-rate path depends on epochs only, so two runs agree exactly."""
    logs = []
    for _ in range(2):
        cfg = get_preset("tiny")
        cfg.epochs = 30
        tr = Trainer(cfg, synthetic_dataset(6), None, progress=False)
        logs.append([(r["lr_factor"], r["decoder_pass"], r["code_pass"]) for r in
                     (tr.train_epoch() for _ in range(cfg.epochs))])
    assert logs[0] == logs[1]


@pytest.mark.parametrize("preset", ["default-mlp", "default-transformer"])
def test_cpu_presets_are_epoch_true(preset):
    """No wall-clock budget: the epoch count and the cosine schedule do not depend on machine load."""
    cfg = get_preset(preset)
    assert cfg.time_budget_s is None and cfg.deterministic and cfg.epochs in (600, 1400)
