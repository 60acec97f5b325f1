"""`inrmotion complete`: a sequence code fitted to a clip's observed frames (decoder frozen) on the shipped MLP run
(reports/shipped-runs/default-mlp), tried on held-out real sequences (the dataset rebuilt with another seed: other
windows, speeds and style noise the run never saw). Few optimisation steps: the measured numbers with the default
steps are in docs/evaluation.md ("Completion from a clip")."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

from inrmotion.cli import main
from inrmotion.data.bvh import read_bvh, write_bvh
from inrmotion.data.transforms import apply_yaw
from inrmotion.errors import UserError
from inrmotion.evaluate.completion import evaluate_completion, held_out_sequences, mpjpe, spread
from inrmotion.generative.complete import complete, observed_from_bvh, observed_from_dataset

ROOT = Path(__file__).resolve().parents[2]
RUN = ROOT / "reports" / "shipped-runs" / "default-mlp"
STEPS = 100


@pytest.fixture(scope="module")
def run():
    from inrmotion.train.run import load_run

    return load_run(RUN)


@pytest.fixture(scope="module")
def held_out(run):
    ds, pool = held_out_sequences(run, seed=1, min_length=90)
    return ds, spread(ds, pool, 2)


def test_held_out_sequences_are_not_training_sequences(run, held_out):
    ds, picked = held_out
    seen = {s.source for s in run.dataset.sequences}
    assert len(picked) == 2 and all(ds.sequences[i].source not in seen for i in picked)
    assert len({ds.sequences[i].action for i in picked}) == 2  # the actions in turn


def test_the_fit_explains_the_observed_frames_of_held_out_sequences(run, held_out):
    ds, picked = held_out
    rows = evaluate_completion(run, ds, picked, observed=30, steps=STEPS)
    for r in rows:
        real = ds.joints(r["index"])
        alpha = run.action_mu[run.dataset.action_names.index(r["action"])]
        prior_mean = run.decode(run.compose(torch.zeros(run.beta_dim), alpha)[None], 30)["joints"][0].numpy()
        start = mpjpe(prior_mean, real[:30])  # where the fit starts: β at the prior's mean
        # the fitted code explains the observed frames far better than the prior's mean (the fit's start); with
        # 300 steps these two reach 7.6 / 14.7 cm (docs/evaluation.md), the training codes 8.3 cm (summary.json)
        assert r["inr"]["observed_m"] < 0.5 * start, (r, start)
        assert r["inr"]["observed_m"] < 0.2, r
        assert np.isfinite(r["inr"]["remainder_m"]) and np.isfinite(r["nearest"]["remainder_m"])
        assert r["nearest"]["observed_m"] > 0  # the baseline is a different, training sequence


def test_a_bvh_clip_anywhere_in_the_world_completes_in_its_own_frame(run, held_out, tmp_path):
    ds, picked = held_out
    i = picked[0]
    s = ds.sequences[i]
    yaw, shift = 0.7, np.array([1.5, 0.0, -2.0])
    R, root = apply_yaw(s.rotations.astype(np.float64), s.root.astype(np.float64), yaw, shift)
    clip = tmp_path / "clip.bvh"
    clip.write_text(write_bvh(ds.skeleton, R, root, ds.fps))
    obs = observed_from_bvh(clip, run.dataset.skeleton, run.dataset.fps, "0:30")
    assert (obs.start, obs.end, len(obs.root)) == (0, 30, s.length)
    moved = complete(run, obs, 90, action=ds.action_names[s.action], steps=5)
    canonical = complete(run, observed_from_dataset(ds, i, "0:30"), 90, action=ds.action_names[s.action], steps=5)
    # the same fit (the clip is canonicalised like the training set), its result moved back onto the clip
    expect_R, expect_root = apply_yaw(canonical["rotations"].astype(np.float64),
                                      canonical["root"].astype(np.float64), yaw, shift)
    assert np.abs(moved["root"] - expect_root).max() < 2e-3
    assert np.abs(moved["joints"] - run.dataset.skeleton.fk(expect_R, expect_root)).max() < 2e-3


def test_the_cli_writes_a_bvh_of_the_requested_length(run, held_out, tmp_path, capsys):
    ds, picked = held_out
    out = tmp_path / "done.bvh"
    argv = ["complete", "--run", str(RUN), "--sequence", str(picked[1]), "--dataset-seed", "1", "--frames", "0:20",
            "--length", "75", "--steps", "3", "--out", str(out)]
    assert main(argv) == 0
    written = read_bvh(out)
    assert written.num_frames == 75 and [j.name for j in written.joints][0] == run.dataset.skeleton.joint_names[0]
    assert "frames 0:20 of sequence" in capsys.readouterr().out
    before = out.read_bytes()
    assert main(argv) == 2  # an existing --out needs --force; nothing is touched
    assert "already exists; pass --force" in capsys.readouterr().err and out.read_bytes() == before


@pytest.mark.parametrize("frames, message", [
    ("0:500", r"clip\.bvh has {n} frames \(0:{n}\); choose an end <= {n}"),
    ("30:10", r"needs 0 <= START < END"),
    ("5:6", r"at least 2 frames"),
    ("a:b", r"expected START:END"),
])
def test_a_frame_range_outside_the_clip_is_refused(run, held_out, tmp_path, frames, message):
    ds, picked = held_out
    clip = tmp_path / "clip.bvh"
    s = ds.sequences[picked[0]]
    clip.write_text(write_bvh(ds.skeleton, s.rotations, s.root, ds.fps))
    with pytest.raises(UserError, match=message.format(n=s.length)):
        observed_from_bvh(clip, run.dataset.skeleton, run.dataset.fps, frames)


def test_a_clip_on_another_skeleton_is_refused(run, held_out, tmp_path):
    ds, _ = held_out
    s = ds.sequences[held_out[1][0]]
    clip = tmp_path / "other.bvh"
    clip.write_text(write_bvh(ds.skeleton, s.rotations, s.root, ds.fps).replace("JOINT neck", "JOINT Neck"))
    with pytest.raises(UserError, match=r"other\.bvh: not the run's skeleton \(missing joints \['neck'\]; unknown "
                                        r"joints \['Neck'\].*retarget the clip first"):
        observed_from_bvh(clip, run.dataset.skeleton, run.dataset.fps, "0:30")


def test_the_cli_needs_exactly_one_observed_motion_and_a_known_action(run, held_out, tmp_path, capsys):
    base = ["complete", "--run", str(RUN), "--length", "60", "--out", str(tmp_path / "x.bvh")]
    assert main(base) == 2
    assert "--bvh CLIP.bvh or --sequence INDEX" in capsys.readouterr().err
    assert main(base + ["--sequence", "0", "--action", "moonwalk", "--steps", "1"]) == 2
    assert "--action moonwalk: the run has no such action" in capsys.readouterr().err
    assert not (tmp_path / "x.bvh").exists()
