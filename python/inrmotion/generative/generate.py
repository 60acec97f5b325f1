"""`inrmotion generate`: one motion for (action, length, seed) with the reference sampler and the run's decoder."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np

from inrmotion.errors import UserError
from inrmotion.generative.fit import action_file_name
from inrmotion.generative.gmm_json import read_gmm_file
from inrmotion.generative.sampler import LengthClampedWarning, sample_code


def fitted_actions(run_path: Path, action_names: list[str]) -> list[str]:
    return [n for n in action_names if (Path(run_path) / "gmm" / action_file_name(n)).is_file()]


def load_action_gmm(run_path: Path, action: str, action_names: list[str], run=None):
    """The action's GMM file; a missing one says why (no training sequence, or not fitted) and what to run.
    ``run``: the loaded run, whose training set and config tell the two apart."""
    fitted = fitted_actions(run_path, action_names)
    offer = (f"this run can generate: {', '.join(fitted)}" if fitted else
             f"no action is fitted yet; run `inrmotion fit --run {run_path}` first")
    if action not in action_names:
        raise UserError(f"--action '{action}' is not an action of {run_path}; {offer}")
    path = Path(run_path) / "gmm" / action_file_name(action)
    if path.is_file():
        return read_gmm_file(path)
    if run is not None and not (run.dataset.labels() == action_names.index(action)).any():
        subset = run.config.max_sequences
        cause = (f"the '{run.config.preset}' preset trained on the first {subset} sequences only "
                 "(--set max_sequences=null trains on all)" if subset is not None else
                 "its dataset has no sequence of it")
        raise UserError(f"--action '{action}': {run_path} had no training sequence of '{action}' ({cause}), so fit "
                        f"made no GMM for it; {offer}")
    raise UserError(f"{path}: no GMM for action '{action}'; run `inrmotion fit --run {run_path}` first")


def generate(run_path: Path, action: str, length: int, seed: int, log=print, run=None) -> dict:
    """Sample a code and decode it. Returns arrays + metadata (what `generate --out` stores).
    ``run``: the already loaded run at ``run_path`` (``--count`` loads it once)."""
    from inrmotion.train.run import load_run

    if length < 1:
        raise UserError(f"--length {length}: use a positive number of frames")
    if not 0 <= seed <= 0xFFFFFFFF:
        raise UserError(f"--seed {seed}: use an integer in [0, 4294967295]")
    run = run if run is not None else load_run(run_path)
    gmm = load_action_gmm(run_path, action, list(run.dataset.action_names), run=run)
    if gmm.beta_dim != run.beta_dim or gmm.alpha_dim != run.alpha_dim:
        raise UserError(f"{gmm.source}: beta/alpha dims {gmm.beta_dim}/{gmm.alpha_dim} do not match the run's "
                        f"{run.beta_dim}/{run.alpha_dim}; re-run `inrmotion fit --run {run_path}`")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", LengthClampedWarning)
        s = sample_code(gmm, length, seed)
    for w in caught:
        log(f"warning: {w.message}")
    out = run.decode(np.asarray(s.code, dtype=np.float32)[None], s.length)
    iv = gmm.intervals[s.interval]
    return {
        "joints": out["joints"][0].numpy().astype(np.float32),
        "rotations": out["rotations"][0].numpy().astype(np.float32),
        "root": out["root"][0].numpy().astype(np.float32),
        "motion": out["motion"][0].numpy().astype(np.float32),
        "beta": s.beta, "code": s.code,
        "fps": float(run.dataset.fps),
        "metadata": {"run": str(run_path), "action": action, "requested_length": s.requested_length,
                     "length": s.length, "seed": seed, "interval": [iv["start"], iv["end"]],
                     "interval_index": s.interval, "component": s.component, "decoder": gmm.decoder,
                     "conditioning": gmm.conditioning,
                     "joint_names": list(run.dataset.skeleton.joint_names),
                     "parents": [int(p) for p in run.dataset.skeleton.parents]},
    }


def save_npz(path: Path, result: dict) -> None:
    """Atomic .npz: the arrays plus metadata as a JSON string."""
    path = Path(path)
    if path.suffix != ".npz":
        raise UserError(f"--out {path}: use a .npz file name")
    from inrmotion.atomic import atomic_write_bytes

    arrays = {k: v for k, v in result.items() if isinstance(v, np.ndarray)}
    atomic_write_bytes(path, lambda f: np.savez(f, fps=np.float64(result["fps"]),
                                                metadata=np.array(json.dumps(result["metadata"])), **arrays))
