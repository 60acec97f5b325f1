"""The paper presets are the paper's recipe: every field of `paper-mlp` and `paper-transformer` equals the table
"Paper presets: field by field" in docs/training.md (which cites a source per field), and the options the
paper presets switch off (output de-standardisation, sampled vs deterministic action code, root-relative
joints) do what the table says."""

import json
import re
from pathlib import Path

import numpy as np
import onnx
import pytest
import torch

from fitted_run import FAST_FIT
from inrmotion.errors import UserError
from inrmotion.export.bundle import export_model
from inrmotion.export.onnx_export import onnx_session
from inrmotion.generative.fit import FitConfig, fit_run
from inrmotion.generative.gmm import GMMConfig
from inrmotion.model import build_decoder
from inrmotion.train.batches import PackedMotions, temporal_batch
from inrmotion.train.config import TrainConfig
from inrmotion.train.datasets import load_training_dataset
from inrmotion.train.losses import reconstruction_terms
from inrmotion.train.model_state import RunModel
from inrmotion.train.presets import get_preset
from inrmotion.train.run import load_run
from inrmotion.train.trainer import Trainer

DOC = Path(__file__).resolve().parents[2] / "docs" / "training.md"
HEADING = "## Paper presets: field by field"
# Each row names where its value comes from: an appendix section, the authors' code (a file of it), or "our
# choice" (a run setting or a project option the paper presets switch off).
SOURCE = re.compile(r"^(A\.1|B\.[1-4])\b|^authors' code: (configs|models/|train/|data/)|^our choice|^unused")
# The fields the appendix's ablations decide, and the section each must cite.
APPENDIX_SECTION = {"model.logvar_init": "B.1", "temporal": "B.3", "frames": "B.3", "model.composition": "B.4",
                    "model.beta_dim": "B.4", "model.alpha_dim": "B.4", "epochs": "A.1", "loss.kl": "A.1",
                    "optim.decoder_lr": "A.1"}


def _table() -> dict[str, tuple]:
    """field -> (paper-mlp value, paper-transformer value, source), values parsed as JSON."""
    text = DOC.read_text()
    assert HEADING in text, f"{DOC} has no section '{HEADING}'"
    rows = {}
    for line in text[text.index(HEADING):].splitlines()[1:]:
        if line.startswith("## "):
            break
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if not line.startswith("|") or len(cells) != 4 or cells[0] in ("field", "---"):
            continue
        field, mlp, transformer, source = cells
        assert field not in rows, f"{field} is listed twice"
        rows[field] = (json.loads(mlp.strip("`")), json.loads(transformer.strip("`")), source)
    return rows


def _flat(cfg: TrainConfig) -> dict:
    out = {}
    for key, value in cfg.to_dict().items():
        if isinstance(value, dict):
            out.update({f"{key}.{k}": v for k, v in value.items()})
        else:
            out[key] = value
    return out


def test_the_table_lists_every_config_field_with_a_source():
    table = _table()
    assert set(table) == set(_flat(TrainConfig())), "docs/training.md's paper-preset table and TrainConfig differ"
    for field, (_, _, source) in table.items():
        assert SOURCE.search(source), f"{field}: source '{source}' cites no appendix section, authors' code file " \
                                      "or 'our choice'"
    for field, section in APPENDIX_SECTION.items():
        assert table[field][2].startswith(section), f"{field}: the appendix decides it in {section}; cite it"


@pytest.mark.parametrize("column, preset", [(0, "paper-mlp"), (1, "paper-transformer")])
def test_paper_presets_equal_the_table_field_by_field(column, preset):
    got = _flat(get_preset(preset))
    for field, row in _table().items():
        assert got[field] == row[column], f"{preset}: {field} is {got[field]!r}, docs/training.md says {row[column]!r}"


@pytest.mark.parametrize("architecture", ["mlp", "transformer"])
def test_without_output_standardisation_the_head_output_is_the_motion(architecture):
    cfg = get_preset("tiny").model
    cfg.architecture, cfg.composition, cfg.d_model, cfg.layers, cfg.heads, cfg.feedforward = \
        architecture, "add", 32, 1, 2, 64
    bias = torch.linspace(-1, 1, 3 + 6 * 15)
    outputs = {}
    for standardised in (True, False):
        cfg.output_standardisation = standardised
        dec = build_decoder(cfg, 15).eval()
        assert any(k.startswith("output.") for k in dec.state_dict()) == standardised
        if standardised:
            dec.output.set_statistics(torch.full((93,), 0.5), torch.full((93,), 2.0), torch.full((93,), 0.1))
        with torch.no_grad():
            dec.head.weight.zero_()
            dec.head.bias.copy_(bias)
            outputs[standardised] = dec(torch.randn(2, cfg.beta_dim), torch.arange(5, dtype=torch.float32))
    assert torch.equal(outputs[False], bias.expand(2, 5, -1))  # the head's output, unscaled
    t = torch.arange(5, dtype=torch.float32)[:, None]
    assert torch.allclose(outputs[True], bias * 2.0 + 0.5 + 0.1 * t)


def test_standardised_loss_space_needs_the_output_scaling():
    cfg = get_preset("tiny")
    cfg.model.output_standardisation = False
    with pytest.raises(UserError, match=r"loss.space.*output_standardisation"):
        cfg.validate()
    cfg.loss.space = "physical"
    cfg.validate()


def _tiny_model(action_code: str):
    cfg = get_preset("tiny")
    cfg.model.action_code = action_code
    torch.manual_seed(0)
    model = RunModel(cfg, num_sequences=6, num_actions=3, num_joints=15)
    with torch.no_grad():
        model.action_codes.mu.copy_(torch.randn(model.action_codes.mu.shape))
        model.action_codes.logvar.fill_(0.0)  # σ = 1: a sampled α is far from its mean
    return cfg, model


@pytest.mark.parametrize("action_code", ["variational", "deterministic"])
def test_action_code_is_its_mean_and_has_no_kl_when_deterministic(action_code):
    cfg, model = _tiny_model(action_code)
    labels = torch.tensor([0, 1, 2, 0, 1, 2])
    code, kl = model.sample_code(torch.arange(6), labels, torch.Generator().manual_seed(1))
    alpha = code[:, cfg.model.beta_dim:]  # concat: [β, α]
    deterministic = action_code == "deterministic"
    assert torch.equal(alpha, model.action_codes.mu[labels]) == deterministic
    assert ("kl_action" in kl) != deterministic and "kl_sequence" in kl


def test_root_relative_joints_leave_the_root_to_its_own_term():
    cfg = get_preset("tiny")
    ds = load_training_dataset(cfg)
    packed = PackedMotions.from_dataset(ds)
    batch = temporal_batch(packed, torch.arange(packed.count), "random", 4, torch.Generator().manual_seed(0))
    pred = batch["motion"].clone()
    pred[..., :3] += torch.tensor([0.3, 0.0, -0.4])  # every frame's root 0.5 m off, the pose exact
    cfg.loss.space = "physical"
    terms = {}
    for frame in ("global", "root_relative"):
        cfg.loss.joint_frame = frame
        terms[frame] = reconstruction_terms(pred, batch, ds.skeleton, cfg.loss, None)
    for t in terms.values():
        assert float(t["root"]) == pytest.approx(0.25 / 3, rel=1e-5) and float(t["rotation"]) == 0.0
    assert float(terms["global"]["joints"]) == pytest.approx(0.25 / 3, rel=1e-4)  # the root counted again
    assert float(terms["root_relative"]["joints"]) < 1e-10


def test_a_run_without_output_standardisation_trains_fits_and_exports(tmp_path):
    """The browser contract holds with the paper's decoders: ONNX outputs the motion (no scaling in the
    graph) and matches torch."""
    cfg = get_preset("tiny")
    cfg.max_sequences, cfg.epochs = None, 3  # all 15 actions, so every action gets a GMM
    cfg.model.output_standardisation, cfg.loss.space = False, "physical"
    run = tmp_path / "run"
    Trainer(cfg, load_training_dataset(cfg), run, progress=False, plot=False).run()
    fit_run(run, FitConfig(**FAST_FIT, gmm=GMMConfig(max_components=2, max_attempts=1)), log=lambda *a: None)
    manifest = export_model([run], tmp_path / "model", log=lambda *a: None)
    path = tmp_path / "model" / manifest["decoders"][0]["onnx"]["file"]
    graph = onnx.load(str(path)).graph
    assert not [i.name for i in graph.initializer if "output" in i.name]
    decoder = load_run(run).decoder
    assert decoder.output is None
    code = np.random.default_rng(3).normal(size=(2, decoder.code_dim)).astype(np.float32)
    t = np.arange(40, dtype=np.float32)
    got = onnx_session(path).run(["motion"], {"code": code, "t": t})[0]
    with torch.no_grad():
        ref = decoder(torch.from_numpy(code), torch.from_numpy(t)).numpy()
    assert got.shape == (2, 40, 93) and np.abs(got - ref).max() <= 1e-4


def _tiny_packed():
    cfg = get_preset("tiny")
    ds = load_training_dataset(cfg)
    return ds, PackedMotions.from_dataset(ds)


def test_repeat_last_fills_short_crops_with_the_last_pose_at_later_times():
    _, packed = _tiny_packed()
    lengths, idx = packed.lengths, torch.arange(packed.count)
    n = int(lengths.max()) + 3  # every sequence is shorter than N
    b = temporal_batch(packed, idx, "consecutive", n, torch.Generator().manual_seed(0), padding="repeat_last")
    assert b["t"].shape == (packed.count, n) and bool(b["mask"].all())
    assert torch.equal(b["t"], torch.arange(n, dtype=torch.float32).expand(packed.count, -1))
    for i, length in enumerate(lengths.tolist()):
        assert torch.equal(b["motion"][i, length:], packed.motion[i, length - 1].expand(n - length, -1))
    masked = temporal_batch(packed, idx, "consecutive", n, torch.Generator().manual_seed(0))
    assert masked["t"].shape == (packed.count, int(lengths.max()))
    assert int(masked["mask"].sum()) == int(lengths.sum())


def _trainer(**optim):
    cfg = get_preset("tiny")
    cfg.temporal, cfg.frames = "consecutive", 1000  # whole sequences: the crops are not random
    cfg.model.logvar_init = -30.0  # σ = 3e-7: the codes are their means
    for k, v in optim.items():
        setattr(cfg.optim, k, v)
    return cfg, Trainer(cfg, load_training_dataset(cfg), None, progress=False)


def test_shuffled_batch_order_is_a_random_permutation():
    cfg, trainer = _trainer(batch_order="shuffled")
    g = torch.Generator()
    g.set_state(trainer.generator.get_state())
    want = torch.randperm(trainer.packed.count, generator=g).split(2)
    assert [c.tolist() for c in trainer._chunks(2)] == [c.tolist() for c in want]


def test_epoch_gradient_sum_adds_the_mean_losses_of_code_batch_mini_batches():
    from inrmotion.train.losses import total_loss

    cfg, trainer = _trainer(code_batch=1, decoder_batch=None, epoch_gradient="sum")
    params = list(trainer.model.decoder.parameters())

    def grads():
        out = torch.cat([p.grad.flatten() for p in params])
        for p in params:
            p.grad = None
        return out

    trainer._pass("decoder pass", None, [], codes=False)  # no optimiser: the gradient stays on the weights
    summed = grads()
    for i in range(trainer.packed.count):  # each sequence its own mini-batch of code_batch = 1
        terms, _ = trainer._forward(torch.tensor([i]), with_grad_codes=False)
        total_loss(terms, cfg.loss).backward()
    manual = grads()
    assert torch.allclose(summed, manual, rtol=1e-4, atol=1e-5 * float(manual.abs().max()))
    cfg.optim.epoch_gradient = "mean"
    trainer._pass("decoder pass", None, [], codes=False)
    mean = grads()
    assert float(summed.norm() / mean.norm()) > 2  # four sequences: about 4× the mean's gradient
