"""sixd_repair.json and foot_lock.json: Python's decode-time clean-ups on motions decoded by the exported
decoders (onnxruntime), so the browser's copies (web/src/kinematics/sixd-repair.ts, foot-lock.ts) are pinned.

The cases are picked where the clean-ups act: draws whose root flips between two frames (unreliable 6D),
and motions whose feet stand, skate and dip below the floor.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from inrmotion.export.model_vectors import _floats, _skeleton, load_manifest
from inrmotion.export.onnx_export import onnx_session
from inrmotion.generative.gmm_json import read_gmm_file
from inrmotion.generative.sampler import sample_code

# (action, length, seed): draws of the shipped MLP whose raw root turns > 100° in one frame; motions that stand
REPAIR_CASES = (("spinkick", 147, 0), ("cartwheel", 60, 2))
LOCK_CASES = (("walk", 60, 0), ("run", 45, 1), ("punch", 60, 0), ("jump", 40, 3))


def _decode(model: Path, dec: dict, action: str, length: int, seed: int) -> np.ndarray:
    gmm = read_gmm_file(Path(model) / dec["gmm"][action]["file"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = sample_code(gmm, length, seed, warn=False)
    session = onnx_session(Path(model) / dec["onnx"]["file"])
    t = np.arange(s.length, dtype=np.float32)
    return session.run(["motion"], {"code": s.code.astype(np.float32)[None], "t": t})[0][0]


def _mlp(manifest: dict) -> dict:
    return next(d for d in manifest["decoders"] if d.get("architecture") == "mlp")


def sixd_repair_vectors(model: Path, manifest: dict) -> dict:
    from inrmotion.data.rotations import repair_unreliable_rotations, sixd_to_matrix

    dec, cases = _mlp(manifest), []
    for action, length, seed in REPAIR_CASES:
        motion = _decode(model, dec, action, length, seed)
        sixd = motion[:, 3:].astype(np.float64).reshape(length, -1, 6)
        repaired = repair_unreliable_rotations(sixd, sixd_to_matrix(sixd))
        cases.append({"decoder": dec["id"], "action": action, "length": length, "seed": seed,
                      "motion": _floats(motion), "repaired_sixd": _floats(repaired[..., :, :2].reshape(length, -1, 6))})
    return {"format_version": 1, "model": manifest["name"],
            "description": "data/rotations.py repair_unreliable_rotations: decoded motion [T, 3+6J] (float32 "
                           "from decoder.onnx) → the repaired rotations as 6D [T, J, 6] (their first two columns); compare to ~1e-5.",
            "cases": cases}


def foot_lock_vectors(model: Path, manifest: dict) -> dict:
    from inrmotion.evaluate.motion_metrics import foot_skating
    from inrmotion.export.model_vectors import fk_from_motion
    from inrmotion.generative.foot_lock import FootLockConfig, lock_feet

    skeleton, dec, cases = _skeleton(model), _mlp(manifest), []
    fps = float(manifest["dataset"]["fps"])
    for action, length, seed in LOCK_CASES:
        fk = fk_from_motion(skeleton, _decode(model, dec, action, length, seed))
        joints, sites = fk["joints"].astype(np.float32), fk["end_sites"].astype(np.float32)
        out = lock_feet(joints, sites, skeleton, fps)
        site_idx = skeleton.foot_sites()[0]
        skating = [foot_skating([e[:, site_idx]], fps)["foot_skating_m_s"] for e in (sites, out["end_sites"])]
        cases.append({"decoder": dec["id"], "action": action, "length": length, "seed": seed,
                      "joints": _floats(joints), "end_sites": _floats(sites),
                      "locked_joints": _floats(out["joints"]), "locked_end_sites": _floats(out["end_sites"]),
                      "planted": out["planted"].astype(int).tolist(),
                      "skating_m_s": skating[0], "locked_skating_m_s": skating[1]})
    cfg = FootLockConfig()
    return {"format_version": 1, "model": manifest["name"], "fps": fps,
            "config": {"contact_height": cfg.contact_height, "contact_speed": cfg.contact_speed,
                       "min_contact_frames": cfg.min_contact_frames, "blend_frames": cfg.blend_frames},
            "description": "generative/foot_lock.py lock_feet on FK of decoded motions (float32 joints [T, J, 3] "
                           "and end sites [T, E, 3]) → planted [T, legs] exactly, locked positions to ~1e-5 m; foot skating (evaluate/motion_metrics.py) of the "
                           "raw and locked end sites.",
            "cases": cases}


def write_cleanup_vectors(model: Path, out: Path) -> list[str]:
    from inrmotion.export.vectors import write_json

    manifest = load_manifest(model)
    for name, build in (("sixd_repair.json", sixd_repair_vectors), ("foot_lock.json", foot_lock_vectors)):
        write_json(Path(out) / name, build(Path(model), manifest), indent=None)
    return ["sixd_repair.json", "foot_lock.json"]
