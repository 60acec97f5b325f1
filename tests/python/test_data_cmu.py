"""The real CMU performances in the embedded set (issue 16 §3): the EPMOCAP1 reader, positions_to_humanoid,
the vendored segments (traceable to their sources, well formed, grounded), what they add to the built
dataset, and bad cmu_dir input. Nothing here needs the envpool-assets wheel; the Debian BVH files are
used where installed (scripts/setup.sh), like tests/python/test_data_bvh.py."""

import hashlib
import json
import shutil
import struct
from pathlib import Path

import numpy as np
import pytest

from inrmotion.data import rotations as rot
from inrmotion.data.cmu_vendor import jump_segments, punch_segments
from inrmotion.data.deepmimic import load_clip
from inrmotion.data.embedded import CLASSES, CLIP_DIR, CMU_DIR, build_deepmimic_dataset
from inrmotion.data.envpool_mocap import BODY_INDEX, NUM_BODIES, parse_mocap
from inrmotion.data.retarget import POSITION_JOINTS, positions_to_humanoid
from inrmotion.data.skeleton import deepmimic_skeleton
from inrmotion.data.transforms import heading_angle
from inrmotion.errors import UserError

DEBIAN = Path("/usr/share/assimp/models/BVH")
needs_debian = pytest.mark.skipif(not (DEBIAN / "01_01.bvh").is_file(),
                                  reason="Debian's assimp-testmodels is not installed (scripts/setup.sh mocap "
                                         "installs it: apt-get install assimp-testmodels)")
SK = deepmimic_skeleton()
ENVPOOL_SOURCE = "envpool-assets 0.4.1 mocap_2020.bin (dm_control CMU humanoid fit)"


# --- EPMOCAP1 reader --------------------------------------------------------------------------------------

def _str(s: str) -> bytes:
    b = s.encode()
    return struct.pack("<I", len(b)) + b


def epmocap(clips) -> bytes:
    """Bytes in the layout envpool_mocap's docstring documents; clips = [(name, frame time, {feature: [T, W]})]."""
    out = [b"EPMOCAP1", struct.pack("<I", len(clips))]
    for name, frame_time, features in clips:
        out += [_str(name), struct.pack("<I", len(next(iter(features.values())))), struct.pack("<d", frame_time),
                struct.pack("<I", len(features))]
        for fname, a in features.items():
            a = np.asarray(a, dtype="<f4")
            out += [_str(fname), struct.pack("<I", a.shape[1]), a.tobytes()]
    return b"".join(out)


def _clips(body_width=3 * NUM_BODIES, frames=(4, 5), frame_time=0.03):
    rng = np.random.default_rng(0)
    return [("CMU_016_22", frame_time, {"position": rng.normal(size=(frames[0], 3)),
                                        "body_positions": rng.normal(size=(frames[0], body_width))}),
            ("CMU_069_01", 1 / 33, {"body_positions": rng.normal(size=(frames[1], 3 * NUM_BODIES)),
                                    "joints": rng.normal(size=(frames[1], 56))})]


def test_epmocap_round_trips_names_frame_times_and_features():
    clips = _clips()
    parsed = parse_mocap(epmocap(clips), "mocap.bin")
    assert [c.name for c in parsed] == ["CMU_016_22", "CMU_069_01"]
    assert [c.frame_time for c in parsed] == [0.03, 1 / 33]  # f64, exact
    assert [c.num_frames for c in parsed] == [4, 5]
    for (_, _, features), c in zip(clips, parsed):
        assert list(c.features) == list(features)
        for fname, a in features.items():
            assert c.features[fname].dtype == np.float32
            np.testing.assert_array_equal(c.features[fname], np.asarray(a, dtype=np.float32))
    # joint_positions: the named bodies, Z up → Y up as (x, y, z) → (x, z, −y); the root between the hips
    B = parsed[1].features["body_positions"].reshape(-1, NUM_BODIES, 3).astype(np.float64)
    P = parsed[1].joint_positions()
    for name, i in BODY_INDEX.items():
        np.testing.assert_allclose(P[name], np.stack([B[:, i, 0], B[:, i, 2], -B[:, i, 1]], axis=-1), err_msg=name)
    np.testing.assert_allclose(P["root"], 0.5 * (P["left_hip"] + P["right_hip"]))
    assert set(POSITION_JOINTS) <= set(P)


def _one_line_error(data: bytes, match: str):
    with pytest.raises(UserError, match=match) as err:
        parse_mocap(data, "mocap_2020.bin")
    assert "\n" not in str(err.value)


def test_epmocap_truncated_anywhere_names_the_file_and_what_was_being_read():
    data = epmocap(_clips())
    _one_line_error(data[:5], r"^mocap_2020\.bin: truncated at byte 0 while reading the tag")
    _one_line_error(data[:10], r"^mocap_2020\.bin: truncated at byte 8 while reading the clip count")
    _one_line_error(data[:-7], r"^mocap_2020\.bin: truncated at byte \d+ while reading CMU_069_01/joints; re-copy")
    for n in range(0, len(data), 97):  # any cut point is a clean error, never a struct/numpy traceback
        _one_line_error(data[:n], r"^mocap_2020\.bin: truncated at byte \d+ while reading ")


def test_epmocap_wrong_tag():
    _one_line_error(b"EPMOCAP2" + epmocap(_clips())[8:], r"^mocap_2020\.bin: not an EPMOCAP1 file .*EPMOCAP2")


def test_epmocap_trailing_bytes():
    _one_line_error(epmocap(_clips()) + b"\0\0\0", r"^mocap_2020\.bin: 3 bytes after the last clip")


def test_epmocap_clip_without_body_positions():
    clips = _clips()
    del clips[1][2]["body_positions"]
    _one_line_error(epmocap(clips), r"^mocap_2020\.bin: clip CMU_069_01 has no body_positions \[frames × 93\]")
    _one_line_error(epmocap(_clips(body_width=90)), r"^mocap_2020\.bin: clip CMU_016_22 has no body_positions")


def test_epmocap_clip_with_one_frame_or_no_frame_time():
    _one_line_error(epmocap(_clips(frames=(1, 5))), r"^mocap_2020\.bin: clip CMU_016_22 has 1 frames")
    _one_line_error(epmocap(_clips(frame_time=0.0)), r"^mocap_2020\.bin: clip CMU_016_22 has 4 frames of 0\.0 s")


# --- positions_to_humanoid on the humanoid's own FK ---------------------------------------------------------

def _humanoid_points(R, root) -> dict[str, np.ndarray]:
    """FK joint positions plus the head and toe end sites, by name."""
    P, G = SK.fk(R, root, return_global=True)
    E = SK.end_site_positions(P, G)
    sites = [s["name"] for s in SK.end_sites]
    return {**{n: P[:, j] for j, n in enumerate(SK.joint_names)},
            **{n: E[:, sites.index(n)] for n in ("head", "left_toe", "right_toe")}}


# Every bone positions_to_humanoid orients: the 14 joint bones, the neck → head and the ankle → toe
BONES = [(SK.joint_names[SK.parents[j]], SK.joint_names[j]) for j in range(1, SK.num_joints)] + \
        [("neck", "head"), ("left_ankle", "left_toe"), ("right_ankle", "right_toe")]
KNEES = [SK.index("left_knee"), SK.index("right_knee")]


def _bone_angles_deg(A: dict, B: dict) -> np.ndarray:
    out = []
    for a, b in BONES:
        u, v = A[b] - A[a], B[b] - B[a]
        cos = (u * v).sum(-1) / np.linalg.norm(u, axis=-1) / np.linalg.norm(v, axis=-1)
        out.append(np.degrees(np.arccos(np.clip(cos, -1, 1))))
    return np.stack(out, axis=1)  # [T, bones]


@pytest.mark.parametrize("name", ["humanoid3d_walk", "humanoid3d_run"])
def test_positions_to_humanoid_reproduces_every_bone_and_keeps_knees_hinges(name):
    clip = load_clip(CLIP_DIR / f"{name}.txt")
    src = _humanoid_points(clip.rotations, clip.root)
    R, root = positions_to_humanoid({n: src[n] for n in POSITION_JOINTS})
    out = _humanoid_points(R, root)
    assert _bone_angles_deg(src, out).max() < 0.01
    np.testing.assert_allclose(root, clip.root, atol=1e-9)  # its own proportions: the leg ratio is 1
    # The knees stay hinges about their local z (DeepMimic's 1-DoF knees) and bend as much as the clip's
    aa, true = rot.matrix_to_axis_angle(R[:, KNEES]), rot.matrix_to_axis_angle(clip.rotations[:, KNEES])
    assert np.degrees(np.abs(aa[..., :2])).max() < 1.5  # measured ≤ 0.94° (walk): the fade near straight
    np.testing.assert_allclose(np.degrees(aa[..., 2]), np.degrees(true[..., 2]), atol=0.5)
    # Bent well past the fade (≥ 25°), the hinge axis comes from the limb's plane: exact
    bent = np.abs(true[..., 2]) > np.deg2rad(25)
    assert bent.sum() > 20 and np.degrees(np.abs(aa[..., :2])[bent]).max() < 1e-6


def test_positions_to_humanoid_straight_limbs_keep_a_defined_hinge():
    """A straight knee or elbow has no limb plane: the hinge axis falls back to the body's right axis, so the
    result stays finite, the straight joints unbent, and the leg's twist follows the pelvis."""
    clip = load_clip(CLIP_DIR / "humanoid3d_walk.txt")
    R = clip.rotations.copy()
    for joint in ("left_knee", "right_elbow"):
        R[::3, SK.index(joint)] = np.eye(3)
    src = _humanoid_points(R, clip.root)
    R2, root = positions_to_humanoid({n: src[n] for n in POSITION_JOINTS})
    assert np.isfinite(R2).all()
    assert _bone_angles_deg(src, _humanoid_points(R2, root)).max() < 0.01
    for joint in ("left_knee", "right_elbow"):
        assert np.abs(R2[::3, SK.index(joint)] - np.eye(3)).max() < 1e-6, joint
    # the straight knee's hinge (its z in the world) is the pelvis's right axis, square to the thigh
    _, G = SK.fk(R2[::3], root[::3], return_global=True)
    thigh = src["left_knee"][::3] - src["left_hip"][::3]
    thigh /= np.linalg.norm(thigh, axis=-1, keepdims=True)
    right = G[:, 0, :, 2] - (G[:, 0, :, 2] * thigh).sum(-1, keepdims=True) * thigh
    right /= np.linalg.norm(right, axis=-1, keepdims=True)
    assert (G[:, SK.index("left_knee"), :, 2] * right).sum(-1).min() > np.cos(np.deg2rad(0.1))


def test_positions_to_humanoid_scales_a_taller_body_by_its_legs():
    clip = load_clip(CLIP_DIR / "humanoid3d_walk.txt")
    src = _humanoid_points(clip.rotations, clip.root)
    R, root = positions_to_humanoid({n: 1.3 * src[n] for n in POSITION_JOINTS})
    np.testing.assert_allclose(root, clip.root, atol=1e-9)  # 1.3× the legs: the root path shrinks back
    assert _bone_angles_deg(src, _humanoid_points(R, root)).max() < 0.01


# --- the vendored segments ----------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def index():
    return json.loads((CMU_DIR / "clips.json").read_text())


@pytest.fixture(scope="module")
def arrays():
    with np.load(CMU_DIR / "clips.npz") as z:
        return {k: z[k] for k in z.files}


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@needs_debian
@pytest.mark.parametrize("cut, file", [(jump_segments, "01_01.bvh"), (punch_segments, "Boxing_Toes.bvh")])
def test_vendored_bvh_segments_reproduce_from_debians_files(index, arrays, cut, file):
    assert index["inputs"][f"{file} sha256"] == _sha256(DEBIAN / file)
    fresh = cut(DEBIAN / file)
    vendored = [s for s in index["segments"] if s["source"].endswith(f"models/BVH/{file}")]
    assert len(fresh) == len(vendored) >= 7
    for (seg, R, root), v in zip(fresh, vendored):
        assert {**seg, "frames": len(root)} == v  # id, label, cut points (and flight), description
        q, vq = rot.matrix_to_quat(R), arrays[f"{v['id']}/quaternions"]
        q = q * np.sign((q * vq).sum(-1, keepdims=True))  # q and −q are one rotation
        np.testing.assert_allclose(q, vq, atol=1e-5, err_msg=v["id"])
        np.testing.assert_allclose(root, arrays[f"{v['id']}/root"], atol=1e-5, err_msg=v["id"])


def _lowest_foot(q: np.ndarray, root: np.ndarray) -> np.ndarray:
    """[T] the lowest of the ankles, toes and heels (humanoid FK)."""
    P, G = SK.fk(rot.quat_to_matrix(q.astype(np.float64)), root.astype(np.float64), return_global=True)
    sites, _ = SK.foot_sites()
    ankles = P[:, [SK.index("left_ankle"), SK.index("right_ankle")], 1]
    return np.minimum(SK.end_site_positions(P, G)[:, sites, 1].min(1), ankles.min(1))


# The dm_control fit of 47_01 stands ~4.5 cm higher in its first third than later (its own floor drifts)
# and the vendoring tool grounds whole takes, so that part floats: p5 3.7 cm, never below 2.6 cm.
FLOATING_M = {"CMU_047_01_part1": 0.04}


def test_every_vendored_segment_is_well_formed_and_grounded(index, arrays):
    segments = index["segments"]
    assert index["fps"] == 30.0 and len(segments) == 57
    ids = [s["id"] for s in segments]
    assert len(set(ids)) == len(ids)
    assert set(arrays) == {f"{i}/{k}" for i in ids for k in ("quaternions", "root")}
    for s in segments:
        q, root = arrays[f"{s['id']}/quaternions"], arrays[f"{s['id']}/root"]
        assert 30 <= s["frames"] <= 150 and s["label"] in CLASSES, s["id"]
        assert s["frames_30fps"][1] - s["frames_30fps"][0] == s["frames"], s["id"]
        assert q.shape == (s["frames"], 15, 4) and root.shape == (s["frames"], 3), s["id"]
        assert q.dtype == root.dtype == np.float32 and np.isfinite(q).all() and np.isfinite(root).all()
        np.testing.assert_allclose(np.linalg.norm(q, axis=-1), 1.0, atol=1e-6, err_msg=s["id"])
        floor = np.percentile(_lowest_foot(q, root), 5)
        assert -0.02 <= floor <= FLOATING_M.get(s["id"], 0.02), (s["id"], floor)


def test_walking_takes_are_cut_whole_grounded_and_labelled_by_their_heading(index, arrays):
    takes: dict[str, list[dict]] = {}
    for s in index["segments"]:
        if s["source"] == ENVPOOL_SOURCE:
            takes.setdefault(s["take"], []).append(s)
    assert len(takes) == 36
    for take, parts in takes.items():
        # whole takes or equal consecutive parts, from frame 0 on
        edges = [p["frames_30fps"] for p in parts]
        assert edges[0][0] == 0 and all(a[1] == b[0] for a, b in zip(edges, edges[1:])), take
        assert max(e - s for s, e in edges) - min(e - s for s, e in edges) <= 1, take
        q = np.concatenate([arrays[f"{p['id']}/quaternions"] for p in parts])
        root = np.concatenate([arrays[f"{p['id']}/root"] for p in parts])
        assert abs(np.percentile(_lowest_foot(q, root), 5)) < 2e-3, take  # the take's floor is y = 0
        for p in parts:
            R = rot.quat_to_matrix(arrays[f"{p['id']}/quaternions"].astype(np.float64))
            h = np.unwrap(heading_angle(R[:, 0]))
            turn = np.degrees(h[-1] - h[0])
            assert abs(turn - p["heading_change_deg"]) < 0.06, p["id"]
            assert p["label"] == ("walk" if abs(turn) < 60 else "turn_left" if turn > 0 else "turn_right"), p["id"]


def test_cmu_walkers_face_where_they_walk(index, arrays):
    """The fitted bodies' left and right chains (BODY_INDEX) are the right way round: a swapped pair would
    turn the humanoid's hip axis over, so it would face backwards while walking forwards."""
    for s in index["segments"]:
        if s["source"] != ENVPOOL_SOURCE:
            continue
        R = rot.quat_to_matrix(arrays[f"{s['id']}/quaternions"].astype(np.float64))
        root = arrays[f"{s['id']}/root"].astype(np.float64)
        v = (root[10:, [0, 2]] - root[:-10, [0, 2]]) * 3.0  # m/s over 1/3 s
        h = heading_angle(R[5:-5, 0])
        moving = np.linalg.norm(v, axis=-1) > 0.3
        cos = (v[:, 0] * np.sin(h) + v[:, 1] * np.cos(h)) / np.maximum(np.linalg.norm(v, axis=-1), 1e-9)
        assert moving.sum() > 10 and np.median(cos[moving]) > 0.9, s["id"]


# --- the built dataset ---------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def ds():
    return build_deepmimic_dataset(0)


def _real_cmu(ds, action: str):
    a = ds.action_names.index(action)
    return [s for s in ds.sequences if s.action == a and s.source.endswith("| real (CMU, retargeted)")]


def _turn_deg(s) -> float:
    h = np.unwrap(heading_angle(s.rotations[:, 0].astype(np.float64)))
    return float(np.degrees(h[-1] - h[0]))


def test_real_sequences_per_class(ds, index):
    real = {name: sum("| real" in s.source for s in ds.sequences if s.action == a)
            for a, name in enumerate(ds.action_names)}
    # docs/dataset.md's table: the DeepMimic clips plus each CMU segment of the class once
    assert real == {"walk": 19, "run": 1, "jump": 11, "kick": 1, "punch": 8, "spin": 1, "spinkick": 1,
                    "backflip": 1, "cartwheel": 1, "crawl": 1, "roll": 1, "dance": 2, "getup": 2,
                    "turn_left": 16, "turn_right": 11}
    for name, views in CLASSES.items():
        cmu = [s for s in index["segments"] if s["label"] == name]
        assert real[name] == sum(not m for _, m in views) + len(cmu), name
        # each real CMU sequence is its vendored segment, whole (only canonicalised)
        assert sorted((s.source.split(" | ")[0], s.length) for s in _real_cmu(ds, name)) == \
            sorted((c["id"], c["frames"]) for c in cmu)


def test_walk_has_real_performances_of_several_people(ds):
    def subjects(actions):
        return {s.source.split("_")[1] for a in actions for s in _real_cmu(ds, a)}

    # Walk: subjects 16, 56 and 69 (47's one take turns throughout) beside DeepMimic's performer;
    # all four CMU walkers across the walking classes.
    assert subjects(["walk"]) == {"016", "056", "069"}
    assert sum(s.source.startswith(("humanoid3d_walk | real", "walker_0walk_forward | real"))
               for s in ds.sequences) == 2
    assert subjects(["walk", "turn_left", "turn_right"]) == {"016", "047", "056", "069"}


def test_real_cmu_turns_turn_their_way_and_walks_do_not(ds):
    for action, ok in (("turn_left", lambda t: t > 60), ("turn_right", lambda t: t < -60),
                       ("walk", lambda t: abs(t) < 60)):
        turns = [_turn_deg(s) for s in _real_cmu(ds, action)]
        assert len(turns) >= 9 and all(ok(t) for t in turns), (action, np.round(turns))


def test_mirrored_cmu_right_turns_are_left_turns(ds, index):
    right = {s["id"] for s in index["segments"] if s["label"] == "turn_right"}
    a = ds.action_names.index("turn_left")
    mirrored = [s for s in ds.sequences if s.action == a and s.source.split(" | ")[0] in right]
    assert mirrored and all("| mirror |" in s.source for s in mirrored)
    assert all(_turn_deg(s) > 60 for s in mirrored), [round(_turn_deg(s)) for s in mirrored]


# --- bad cmu_dir --------------------------------------------------------------------------------------------

def _broken_copy(tmp_path) -> Path:
    d = tmp_path / "cmu_clips"
    shutil.copytree(CMU_DIR, d)
    return d


@pytest.mark.parametrize("missing", ["clips.json", "clips.npz"])
def test_cmu_dir_without_its_files(tmp_path, missing):
    d = _broken_copy(tmp_path)
    (d / missing).unlink()
    with pytest.raises(UserError, match=r"cmu_clips: clips\.json / clips\.npz not found; re-create them with "
                                        r"python -m inrmotion\.data\.cmu_vendor") as err:
        build_deepmimic_dataset(0, cmu_dir=d)
    assert "\n" not in str(err.value)


def test_cmu_index_with_an_unknown_label(tmp_path):
    d = _broken_copy(tmp_path)
    index = json.loads((d / "clips.json").read_text())
    index["segments"][3]["label"] = "moonwalk"
    (d / "clips.json").write_text(json.dumps(index))
    with pytest.raises(UserError, match=r"clips\.json: segment label\(s\) \['moonwalk'\] are not embedded "
                                        r"classes; use \['walk', ") as err:
        build_deepmimic_dataset(0, cmu_dir=d)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("text, problem", [
    ("{not json", r"not readable as JSON"),
    ('{"fps": 30}', r"expected \{'segments': .*missing 'segments'"),
    ('{"segments": [{"label": "walk"}]}', r"expected \{'segments': .*missing 'id'"),
])
def test_cmu_index_that_is_not_the_vendored_layout(tmp_path, text, problem):
    d = _broken_copy(tmp_path)
    (d / "clips.json").write_text(text)
    with pytest.raises(UserError, match=r"clips\.json: " + problem) as err:
        build_deepmimic_dataset(0, cmu_dir=d)
    assert "\n" not in str(err.value) and "cmu_vendor" in str(err.value)


def test_cmu_index_naming_a_segment_the_arrays_lack(tmp_path):
    d = _broken_copy(tmp_path)
    index = json.loads((d / "clips.json").read_text())
    index["segments"][0]["id"] = "CMU_099_99"
    (d / "clips.json").write_text(json.dumps(index))
    with pytest.raises(UserError, match=r"clips\.npz: no arrays for segment\(s\) \['CMU_099_99'\]") as err:
        build_deepmimic_dataset(0, cmu_dir=d)
    assert "\n" not in str(err.value)


def test_epmocap_clip_name_that_is_not_utf8():
    data = epmocap(_clips())
    at = data.index(b"CMU_")
    _one_line_error(data[:at] + b"\xff" + data[at + 1:], r"^mocap_2020\.bin: clip 0's name at byte \d+ is not UTF-8")
