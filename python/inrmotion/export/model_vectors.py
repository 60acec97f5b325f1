"""sampling.json, fk.json and decoder.json, computed from an exported model folder only.

Everything here reads what the browser reads (manifest, GMM JSON, skeleton.json, decoder.onnx) so the
TypeScript tests compare against the shipped files, never against a training run.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np

from inrmotion.errors import UserError
from inrmotion.export.onnx_export import onnx_session
from inrmotion.generative.gmm_json import read_gmm_file
from inrmotion.generative.sampler import sample_code

SEEDS = (0, 3, 4294967295)
FIRST_FRAMES = 3


def _floats(a) -> list:
    return np.asarray(a, dtype=np.float64).tolist()


def load_manifest(model: Path) -> dict:
    path = Path(model) / "manifest.json"
    if not path.is_file():
        raise UserError(f"{path}: not found; export a model first (inrmotion export --out {model})")
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as err:
        raise UserError(f"{path}: not valid JSON ({err}); re-export the model") from None


def _skeleton(model: Path):
    from inrmotion.data.skeleton import Skeleton
    return Skeleton.load(Path(model) / "skeleton.json")


def fk_from_motion(skeleton, motion: np.ndarray) -> dict:
    """motion [T, 3 + 6J] → rotations [T, J, 3, 3], joints [T, J, 3], end sites [T, E, 3] (binary64)."""
    from inrmotion.data.rotations import sixd_to_matrix
    import torch

    m = torch.as_tensor(np.asarray(motion, dtype=np.float64))
    rot = sixd_to_matrix(m[:, 3:].reshape(m.shape[0], -1, 6))
    joints, glob = skeleton.fk(rot, m[:, :3], return_global=True)
    joints, glob = joints.numpy(), glob.numpy()
    return {"rotations": rot.numpy(), "joints": joints, "end_sites": skeleton.end_site_positions(joints, glob)}


def repaired_motion(motion: np.ndarray) -> np.ndarray:
    """motion [T, 3 + 6J] (binary64) whose unreliable 6D frames are replaced as the browser's generator does
    before forward kinematics (data/rotations.py, repair_unreliable_rotations)."""
    from inrmotion.data.rotations import repair_unreliable_rotations, sixd_to_matrix

    m = np.array(motion, dtype=np.float64)
    sixd = m[:, 3:].reshape(m.shape[0], -1, 6)
    R = repair_unreliable_rotations(sixd, sixd_to_matrix(sixd))
    m[:, 3:] = R[..., :, :2].reshape(m.shape[0], -1)
    return m


def _cases(manifest: dict) -> list[tuple[str, int]]:
    acts = manifest["actions"]
    picks = [acts[0], acts[len(acts) // 2], acts[-1]]
    out = []
    for i, a in enumerate(picks):
        out += [(a["name"], a["min_length"]), (a["name"], 60 if i != 1 else (a["min_length"] + a["max_length"]) // 2)]
    out.append((acts[-1]["name"], acts[-1]["max_length"] + 25))  # clamped: outside every interval
    return out


def farthest_length(gmm) -> int | None:
    """The trained-range length whose standardised ℓ is most standard deviations from every component's
    length mean: where §4b step 4's bound on d acts most (None for an interval file)."""
    if gmm.conditioning != "length":
        return None
    from inrmotion.generative.sampler import standardised_length

    iv = gmm.intervals[0]
    lo, hi = gmm.spans[0][0], gmm.spans[-1][1]

    def nearest_z(length: int) -> float:
        ell = standardised_length(gmm, length)
        return min(abs(ell - float(m)) / float(s) for m, s in zip(iv["length_means"], iv["length_scales"]))
    return max(range(lo, hi + 1), key=nearest_z)


def _gmm_cases(model: Path, manifest: dict, dec: dict) -> list[tuple[str, int]]:
    """_cases plus, for each action, its farthest length (an untrained length where the bound acts)."""
    extra = []
    for a in manifest["actions"]:
        far = farthest_length(read_gmm_file(Path(model) / dec["gmm"][a["name"]]["file"]))
        if far is not None:
            extra.append((a["name"], far))
    return _cases(manifest) + extra


def sweep_vectors(model: Path, manifest: dict) -> dict:
    """Every integer length of every action's range, two seeds, each GMM decoder: component and β's first
    values, so the browser's sampler is pinned at every slider position, untrained lengths included."""
    rows = []
    for dec in manifest["decoders"]:
        if "prior" in dec:
            continue
        for a in manifest["actions"]:
            gmm = read_gmm_file(Path(model) / dec["gmm"][a["name"]]["file"])
            for length in range(a["min_length"], a["max_length"] + 1):
                for seed in SWEEP_SEEDS:
                    s = sample_code(gmm, length, seed, warn=False)
                    rows.append([dec["id"], a["name"], length, seed, s.component, *_floats(s.beta[:SWEEP_BETA])])
    return {"format_version": 1, "model": manifest["name"],
            "description": "docs/sampling.md §4/§4b at every integer length of every action's slider range: rows "
                           f"[decoder, action, length, seed, component, beta[0..{SWEEP_BETA - 1}]] for seeds "
                           f"{list(SWEEP_SEEDS)}; component exactly, beta to ~1e-9.",
            "rows": rows}


SWEEP_SEEDS = (0, 1)
SWEEP_BETA = 3


def sampling_vectors(model: Path, manifest: dict) -> dict:
    skeleton = _skeleton(model)
    cases = []
    for dec in manifest["decoders"]:
        if "prior" in dec:  # ACTOR samples no GMM: its draws are actor_prior.json's (docs/sampling.md §6)
            continue
        session = onnx_session(Path(model) / dec["onnx"]["file"])
        for n, (action, length) in enumerate(_gmm_cases(model, manifest, dec)):
            gmm = read_gmm_file(Path(model) / dec["gmm"][action]["file"])
            seed = SEEDS[n % len(SEEDS)]
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                s = sample_code(gmm, length, seed)
            code32 = s.code.astype(np.float32)
            t = np.arange(s.length, dtype=np.float32)
            motion = session.run(["motion"], {"code": code32[None], "t": t})[0][0]
            fk = fk_from_motion(skeleton, repaired_motion(motion)[:FIRST_FRAMES])
            cases.append({"decoder": dec["id"], "action": action, "length": length, "seed": seed,
                          "clamped_length": s.length, "interval": s.interval, "component": s.component,
                          "u": s.u, "weights": _floats(s.weights), "epsilon_first": _floats(s.epsilon[:8]),
                          "beta": _floats(s.beta),
                          "code": _floats(s.code), "motion_first_frames": _floats(motion[:FIRST_FRAMES]),
                          "joints_first_frames": _floats(fk["joints"])})
    return {"format_version": 1, "model": manifest["name"],
            "description": "docs/sampling.md §4 on the exported GMM files. interval/component must match exactly; "
                           "u exactly; epsilon/beta/code to ~1e-12; motion (decoder.onnx on float32 code, "
                           f"t = 0..L-1, first {FIRST_FRAMES} frames) to ~1e-4; joints (FK of those frames after the "
                           "repair of unreliable 6D frames over the whole motion) to ~1e-4.",
            "cases": cases}


def fk_vectors(model: Path, manifest: dict) -> dict:
    skeleton = _skeleton(model)
    J = skeleton.num_joints
    rng = np.random.default_rng(7)
    identity = np.tile(np.concatenate([[0.0, 0.9, 0.0], np.tile([1.0, 0, 0, 1.0, 0, 0], J)]), (1, 1))
    noisy = np.concatenate([rng.normal(size=(4, 3)), rng.normal(size=(4, 6 * J))], axis=1)  # not orthonormal
    dec = manifest["decoders"][0]
    session = onnx_session(Path(model) / dec["onnx"]["file"])
    code = np.random.default_rng(8).normal(size=(1, dec["code_dim"])).astype(np.float32)
    decoded = session.run(["motion"], {"code": code, "t": np.arange(5, dtype=np.float32)})[0][0].astype(np.float64)
    cases = []
    for name, motion in (("identity", identity), ("random_6d", noisy), ("decoded", decoded)):
        fk = fk_from_motion(skeleton, motion)
        cases.append({"name": name, "motion": _floats(motion), "rotations": _floats(fk["rotations"]),
                      "joints": _floats(fk["joints"]), "end_sites": _floats(fk["end_sites"])})
    return {"format_version": 1, "model": manifest["name"],
            "description": "skeleton.json FK (docs/artifacts.md): motion [T, 3+6J] (root, then 6D per joint) → "
                           "rotations [T, J, 3, 3] by Gram-Schmidt, joints [T, J, 3] and end sites [T, E, 3] "
                           "(manifest order of skeleton.end_sites). binary64; compare to ~1e-9.",
            "cases": cases}


def decoder_vectors(model: Path, manifest: dict) -> dict:
    cases = []
    for dec in manifest["decoders"]:
        session = onnx_session(Path(model) / dec["onnx"]["file"])
        rng = np.random.default_rng(11)
        code = rng.normal(size=(2, dec["code_dim"])).astype(np.float32)
        for frames in (1, 17, 60):
            t = np.arange(frames, dtype=np.float32)
            motion = session.run(["motion"], {"code": code, "t": t})[0]
            keep = sorted({0, 1, frames - 2, frames - 1} & set(range(frames)))
            cases.append({"decoder": dec["id"], "code": _floats(code), "frames": frames, "frame_indices": keep,
                          "motion": _floats(motion[:, keep])})
        # arbitrary absolute frame indices, not starting at 0; fractions and frames past the MLP's τ table
        # (onnx_export.TAU_TABLE_FRAMES) take the graph's per-frame branch
        for t in ([5, 6, 100], [0.5, 1.5, 299.25], [254, 255, 256, 300]):
            t = np.array(t, dtype=np.float32)
            cases.append({"decoder": dec["id"], "code": _floats(code), "t": t.tolist(), "frames": len(t),
                          "frame_indices": list(range(len(t))),
                          "motion": _floats(session.run(["motion"], {"code": code, "t": t})[0])})
    return {"format_version": 1, "model": manifest["name"],
            "description": "decoder.onnx (onnxruntime, Python): code [B, C] float32 and t = 0..frames-1 (or the "
                           "given t) → motion [B, T, 3+6J]; only frame_indices are stored. Compare to ~1e-4.",
            "cases": cases}


def write_model_vectors(model: Path, out: Path) -> list[str]:
    from inrmotion.export.vectors import write_json

    manifest = load_manifest(model)
    written = []
    for name, build in (("sampling.json", sampling_vectors), ("sampling_sweep.json", sweep_vectors),
                        ("fk.json", fk_vectors), ("decoder.json", decoder_vectors)):
        write_json(Path(out) / name, build(Path(model), manifest), indent=None)
        written.append(name)
    return written
