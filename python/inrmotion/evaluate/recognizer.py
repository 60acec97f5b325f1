"""Action2Motion-style motion recognizer: the feature extractor of the evaluation protocol.

2-layer GRU (hidden 128) over per-frame joint positions, root-relative to the window's first frame →
``linear1`` (128→30) + tanh = the 30-d feature used by FID / diversity / multimodality / MMS →
``linear2`` (30→classes) = the logits used for accuracy. Module names (``recurrent``, ``linear1``,
``linear2``) match Action2Motion's state dict, so its published HumanAct12 weights load unchanged.

The artifact is one ``torch.save`` file (tensors + plain metadata, loadable with ``weights_only=True``)
plus a JSON sidecar with the same metadata for people to read.
"""

from __future__ import annotations

import contextlib
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
from torch import nn

from inrmotion.atomic import atomic_write_bytes
from inrmotion.errors import UserError

ARTIFACT_KIND = "inrmotion-recognizer"
ARTIFACT_VERSION = 1
FEATURE_DIM = 30
WINDOW_FRAMES = 60  # the reference protocol's fixed clip length


@contextlib.contextmanager
def torch_threads(n: int):
    """Temporarily run torch with n intra-op threads. The GRU's small matmuls are several times faster on
    1 thread than on 2 on the shared 2-core machines (2 threads spin-wait for a busy core)."""
    previous = torch.get_num_threads()
    torch.set_num_threads(n)
    try:
        yield
    finally:
        torch.set_num_threads(previous)


class MotionRecognizer(nn.Module):
    def __init__(self, input_size: int, num_classes: int, hidden_size: int = 128, num_layers: int = 2):
        super().__init__()
        self.recurrent = nn.GRU(input_size, hidden_size, num_layers)  # time-major, as in Action2Motion
        self.linear1 = nn.Linear(hidden_size, FEATURE_DIM)
        self.linear2 = nn.Linear(FEATURE_DIM, num_classes)

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """x [B, T, input_size] → (features [B, 30], logits [B, classes]) from the last frame's state."""
        out, _ = self.recurrent(x.transpose(0, 1))
        feature = torch.tanh(self.linear1(out[-1]))
        return feature, self.linear2(feature)


def recognizer_window(joints: np.ndarray, rng: np.random.Generator | None,
                      num_frames: int = WINDOW_FRAMES) -> np.ndarray:
    """One fixed-length recognizer input [num_frames, J·3] from joints [T, J, 3].

    Longer motions: a random window of consecutive frames (``rng=None``: the first window). Shorter ones:
    the last frame is repeated (ACTOR's padding). Positions are made relative to the window's first root
    position, so the recognizer sees the motion, not where it happens.
    """
    j = np.asarray(joints, dtype=np.float32)
    T = j.shape[0]
    if T >= num_frames:
        start = 0 if rng is None else int(rng.integers(0, T - num_frames + 1))
        w = j[start:start + num_frames]
    else:
        w = np.concatenate([j, np.repeat(j[-1:], num_frames - T, axis=0)], axis=0)
    w = w - w[0, 0]
    return w.reshape(num_frames, -1)


def windows(joint_list: list[np.ndarray], rng: np.random.Generator | None,
            num_frames: int = WINDOW_FRAMES) -> np.ndarray:
    return np.stack([recognizer_window(j, rng, num_frames) for j in joint_list])


@dataclass
class Recognizer:
    model: MotionRecognizer
    meta: dict = field(default_factory=dict)

    @property
    def num_frames(self) -> int:
        return int(self.meta.get("num_frames", WINDOW_FRAMES))

    @torch.no_grad()
    def features(self, x: np.ndarray, batch: int = 512) -> tuple[np.ndarray, np.ndarray]:
        """Recognizer inputs [N, T, J·3] → (features [N, 30], logits [N, classes]) as float64 numpy."""
        self.model.eval()
        feats, logits = [], []
        with torch_threads(1):
            for s in range(0, len(x), batch):
                f, logit = self.model(torch.as_tensor(x[s:s + batch], dtype=torch.float32))
                feats.append(f.double().numpy())
                logits.append(logit.double().numpy())
        return np.concatenate(feats), np.concatenate(logits)

    def check_dataset(self, dataset, where: str = "recognizer", run_path=None) -> list[str]:
        """Raise UserError unless the recognizer fits the dataset; returns warnings for unverifiable cases.
        ``run_path``: the run being evaluated, so the fix names `--run` (right for subset runs too)."""
        m = self.meta
        J = dataset.skeleton.num_joints
        if m.get("input_size") != 3 * J:
            raise UserError(f"{where}: expects {m.get('input_size')} inputs per frame but dataset "
                            f"'{dataset.name}' has {J} joints ({3 * J} inputs); use a recognizer for this skeleton")
        if m.get("num_classes") != len(dataset.action_names):
            raise UserError(f"{where}: has {m.get('num_classes')} classes but dataset '{dataset.name}' has "
                            f"{len(dataset.action_names)}; retrain with `inrmotion recognizer train`")
        if m.get("source") == "published":
            return [f"{where}: published weights carry no dataset fingerprint; the match with "
                    f"'{dataset.name}' is checked by shape only"]
        fp = dataset.fingerprint()
        if m.get("dataset_fingerprint") != fp:
            raise UserError(
                f"{where}: was trained on dataset '{m.get('dataset_name')}' with fingerprint "
                f"{str(m.get('dataset_fingerprint'))[:12]}…, but the run's dataset '{dataset.name}' has "
                f"{fp[:12]}…; features would not be comparable. Train one for it: "
                + (f"`inrmotion recognizer train --run {run_path} --out {where}`" if run_path is not None else
                   f"`inrmotion recognizer train --dataset {dataset.name} --out {where}`"))
        if list(m.get("action_names", [])) != list(dataset.action_names):
            raise UserError(f"{where}: class names {m.get('action_names')} differ from the dataset's "
                            f"{dataset.action_names}; retrain it")
        return []


def save_recognizer(rec: Recognizer, path: str | Path) -> Path:
    path = Path(path)
    payload = {"kind": ARTIFACT_KIND, "format_version": ARTIFACT_VERSION, "meta": rec.meta,
               "state_dict": {k: v.detach().cpu() for k, v in rec.model.state_dict().items()}}
    atomic_write_bytes(path, lambda fh: torch.save(payload, fh))
    sidecar = path.with_suffix(".json")
    text = json.dumps({"kind": ARTIFACT_KIND, "format_version": ARTIFACT_VERSION, **rec.meta}, indent=2)
    atomic_write_bytes(sidecar, lambda fh: fh.write((text + "\n").encode()))
    return path


def _model_from_state(sd: dict, where: str) -> MotionRecognizer:
    try:
        w_ih = sd["recurrent.weight_ih_l0"]
        hidden = sd["recurrent.weight_hh_l0"].shape[1]
        layers = len([k for k in sd if k.startswith("recurrent.weight_ih_l")])
        classes = sd["linear2.weight"].shape[0]
    except KeyError as err:
        raise UserError(f"{where}: state dict lacks {err}; expected Action2Motion keys "
                        "(recurrent.*, linear1.*, linear2.*)") from None
    model = MotionRecognizer(int(w_ih.shape[1]), int(classes), int(hidden), int(layers))
    try:
        model.load_state_dict(sd)
    except RuntimeError as err:
        raise UserError(f"{where}: weights do not fit a GRU recognizer: {err}") from None
    return model.eval()


def load_recognizer(path: str | Path) -> Recognizer:
    """Load our artifact, or Action2Motion's published file (``{'model': state_dict}`` or a bare state dict)."""
    path = Path(path)
    if not path.is_file():
        raise UserError(f"{path}: recognizer not found; train one with "
                        f"`inrmotion recognizer train --out {path}` (about a minute on 2 cores)")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:  # torch raises several types for a corrupt / foreign file
        raise UserError(f"{path}: not a readable recognizer file ({type(err).__name__}: {err})") from None
    if not isinstance(payload, dict):
        raise UserError(f"{path}: expected a dict in the file, got {type(payload).__name__}")
    if payload.get("kind") == ARTIFACT_KIND:
        if payload.get("format_version") != ARTIFACT_VERSION:
            raise UserError(f"{path}: recognizer format_version {payload.get('format_version')} is not supported "
                            f"(expected {ARTIFACT_VERSION}); retrain it")
        return Recognizer(_model_from_state(payload["state_dict"], str(path)), {**payload["meta"], "file": str(path)})
    sd = payload.get("model", payload)
    if not isinstance(sd, dict):
        raise UserError(f"{path}: field 'model' is not a state dict")
    model = _model_from_state(sd, str(path))
    meta = {"source": "published", "file": str(path), "input_size": model.recurrent.input_size,
            "num_classes": model.linear2.out_features, "num_frames": WINDOW_FRAMES,
            "dataset_name": None, "dataset_fingerprint": None}
    return Recognizer(model, meta)
