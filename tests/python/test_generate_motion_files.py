"""`inrmotion generate --out motion.bvh|.glb|.npz [--count N]`, checked by parsers we did not write: PyPI's
`bvh` reader for BVH, pygltflib and the Khronos validator (npm gltf-validator, through node) for GLB. Joint
positions recomputed from each parsed file must match our FK within 1 mm on every frame."""

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from bvh import Bvh
from pygltflib import GLTF2
from scipy.spatial.transform import Rotation

from fitted_run import FAST_FIT, make_run
from inrmotion.cli import main
from inrmotion.generative.fit import FitConfig, fit_run
from inrmotion.generative.gmm import GMMConfig

ROOT = Path(__file__).resolve().parents[2]
MM = 1e-3


@pytest.fixture(scope="module")
def fitted(tmp_path_factory):
    path = make_run(tmp_path_factory.mktemp("runs") / "mlp")
    fit_run(path, FitConfig(**FAST_FIT, gmm=GMMConfig(max_components=2, max_attempts=2)), actions=["walk"],
            log=lambda *a: None)
    return path


def bvh_joint_positions(text: str) -> tuple[list[str], np.ndarray]:
    """FK from the `bvh` package's parse: channels in their listed order, root offset + position channels."""
    doc = Bvh(text)
    names = doc.get_joints_names()
    parents = [doc.joint_parent_index(n) for n in names]
    values = np.array(doc.frames, dtype=np.float64)
    F = values.shape[0]
    assert F == doc.nframes
    pos = np.zeros((F, len(names), 3))
    glob = np.zeros((F, len(names), 3, 3))
    col = 0
    for j, name in enumerate(names):
        R = np.tile(np.eye(3), (F, 1, 1))
        translation = np.zeros((F, 3))
        for ch in doc.joint_channels(name):
            if ch.endswith("rotation"):
                R = R @ Rotation.from_euler(ch[0].lower(), values[:, col, None], degrees=True).as_matrix()
            else:
                translation[:, "XYZ".index(ch[0])] = values[:, col]
            col += 1
        offset = np.array(doc.joint_offset(name))
        if parents[j] < 0:
            pos[:, j], glob[:, j] = offset + translation, R
        else:
            p = parents[j]
            pos[:, j] = pos[:, p] + glob[:, p] @ offset
            glob[:, j] = glob[:, p] @ R
    return names, pos


def test_bvh_and_npz_with_count_round_trip_through_pypi_bvh(fitted, tmp_path):
    out = tmp_path / "walk.bvh"
    assert main(["generate", "--run", str(fitted), "--action", "walk", "--length", "45", "--seed", "4",
                 "--count", "2", "--out", str(out)]) == 0
    assert main(["generate", "--run", str(fitted), "--action", "walk", "--length", "45", "--seed", "4",
                 "--count", "2", "--out", str(tmp_path / "walk.npz")]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["walk_000.bvh", "walk_000.npz", "walk_001.bvh",
                                                          "walk_001.npz"]
    for i in range(2):
        ref = np.load(tmp_path / f"walk_{i:03d}.npz")
        meta = json.loads(str(ref["metadata"]))
        assert meta["seed"] == 4 + i
        text = (tmp_path / f"walk_{i:03d}.bvh").read_text()
        assert Bvh(text).frame_time == pytest.approx(1 / float(ref["fps"]), abs=1e-8)
        names, pos = bvh_joint_positions(text)
        perm = [names.index(n) for n in meta["joint_names"]]
        err = np.linalg.norm(pos[:, perm] - ref["joints"], axis=-1)
        assert err.shape == ref["joints"].shape[:2] and err.max() < MM
    a, b = (np.load(tmp_path / f"walk_{i:03d}.npz")["joints"] for i in range(2))
    assert np.abs(a - b).max() > 0.01  # two seeds, two motions


def test_one_motion_keeps_the_name_and_a_bad_extension_is_refused(fitted, tmp_path, capsys):
    assert main(["generate", "--run", str(fitted), "--action", "walk", "--length", "40",
                 "--out", str(tmp_path / "one.bvh")]) == 0
    assert [p.name for p in tmp_path.iterdir()] == ["one.bvh"]
    assert main(["generate", "--run", str(fitted), "--action", "walk", "--length", "40",
                 "--out", str(tmp_path / "one.fbx")]) == 2
    err = capsys.readouterr().err
    assert "one.fbx: unknown file type '.fbx'" in err and ".bvh" in err and "Traceback" not in err
    assert main(["generate", "--run", str(fitted), "--action", "walk", "--length", "40", "--count", "0",
                 "--out", str(tmp_path / "x.bvh")]) == 2
    assert "--count 0" in capsys.readouterr().err


def glb_joint_positions(data: bytes) -> tuple[list[str], np.ndarray]:
    """Play the GLB as pygltflib reads it: node translations, the animation's keys, parents from `children`."""
    doc = GLTF2.load_from_bytes(data)
    blob = doc.binary_blob()

    def read(index, width):
        acc = doc.accessors[index]
        view = doc.bufferViews[acc.bufferView]
        raw = blob[view.byteOffset + (acc.byteOffset or 0): view.byteOffset + view.byteLength]
        return np.frombuffer(raw, dtype=np.float32, count=acc.count * width).reshape(acc.count, width)

    (skin,) = doc.skins
    names = [doc.nodes[n].name for n in skin.joints]
    parent = {c: i for i, node in enumerate(doc.nodes) for c in (node.children or [])}
    (anim,) = doc.animations
    T = doc.accessors[anim.samplers[0].input].count
    rotation = {c.target.node: read(anim.samplers[c.sampler].output, 4) for c in anim.channels if c.target.path == "rotation"}
    (moved,) = [c for c in anim.channels if c.target.path == "translation"]
    translation = {moved.target.node: read(anim.samplers[moved.sampler].output, 3)}
    pos, glob = {}, {}
    for n in skin.joints:  # parents before children (the skin lists joints in skeleton order)
        t = translation.get(n, np.tile(doc.nodes[n].translation, (T, 1)))
        R = Rotation.from_quat(rotation[n]).as_matrix()
        p = parent.get(n)
        pos[n] = t if p is None else pos[p] + np.einsum("tij,tj->ti", glob[p], t)
        glob[n] = R if p is None else glob[p] @ R
    return names, np.stack([pos[n] for n in skin.joints], axis=1)


def test_glb_round_trips_through_pygltflib_and_the_khronos_validator(fitted, tmp_path):
    assert main(["generate", "--run", str(fitted), "--action", "walk", "--length", "50", "--seed", "2",
                 "--out", str(tmp_path / "walk.glb")]) == 0
    assert main(["generate", "--run", str(fitted), "--action", "walk", "--length", "50", "--seed", "2",
                 "--out", str(tmp_path / "walk.npz")]) == 0
    ref = np.load(tmp_path / "walk.npz")
    data = (tmp_path / "walk.glb").read_bytes()
    assert data[:4] == b"glTF"
    names, pos = glb_joint_positions(data)
    meta = json.loads(str(ref["metadata"]))
    assert names == meta["joint_names"]
    assert np.linalg.norm(pos - ref["joints"], axis=-1).max() < MM
    node, validator = shutil.which("node"), ROOT / "node_modules" / "gltf-validator"
    if node is None or not validator.is_dir():
        pytest.skip("node or node_modules/gltf-validator missing (scripts/setup.sh node installs it)")
    script = ("require('gltf-validator').validateBytes(new Uint8Array(require('fs').readFileSync(process.argv[1])))"
              ".then(r => console.log(JSON.stringify(r)))")
    out = subprocess.run([node, "-e", script, str(tmp_path / "walk.glb")], cwd=ROOT, capture_output=True, text=True,
                         check=True)
    report = json.loads(out.stdout)
    assert report["issues"]["numErrors"] == 0 and report["issues"]["numWarnings"] == 0, report["issues"]["messages"]
    assert report["info"]["animationCount"] == 1 and report["info"]["hasSkins"]


def test_png_is_one_contact_sheet_of_every_motion_raw_and_cleaned(fitted, tmp_path, capsys):
    out = tmp_path / "sheet.png"
    assert main(["generate", "--run", str(fitted), "--action", "walk", "--length", "30", "--count", "2",
                 "--out", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob("sheet_*.png"))  # one sheet, not one file per seed
    from PIL import Image

    with Image.open(out) as im:  # four rows: two seeds, each raw and cleaned
        assert im.height > 4 * 100
    assert "raw and cleaned" in capsys.readouterr().out
