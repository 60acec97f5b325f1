"""The slider sweep (evaluate/slider_sweep.py) on the shipped MLP run's jump, with the measure's own checks:
identical motions count as near-identical, distinct ones do not, and the unbounded sampler's codes from
nowhere at 76–80 frames show up in the sweep's plausibility column."""

import warnings
from pathlib import Path

import numpy as np
import pytest

from inrmotion.evaluate import slider_sweep as SW

ROOT = Path(__file__).resolve().parents[2]
RUN = ROOT / "reports" / "shipped-runs" / "default-mlp"


def test_near_identical_share_counts_pairs_below_the_threshold():
    rng = np.random.default_rng(0)
    a = rng.normal(size=(20, 15, 3))
    far = a + np.concatenate([np.zeros((20, 1, 3)), rng.normal(size=(20, 14, 3)) * 0.5], axis=1)
    assert SW.near_identical_share(np.stack([a, a + 0.001, far])) == pytest.approx(1 / 3)  # only (a, a+1 mm)
    # a translated copy is the same motion (root-relative): still near-identical
    assert SW.near_identical_share(np.stack([a, a + np.array([1.0, 0, 2.0])])) == 1.0
    assert SW.near_identical_share(np.stack([a, far])) == 0.0


def test_ranges_text():
    assert SW._ranges([38, 39, 40, 43, 45, 46]) == "38–40, 43, 45–46"
    assert SW._ranges([7]) == "7"


@pytest.fixture(scope="module")
def jump():
    from inrmotion.evaluate.motion_sets import load_run_gmms
    from inrmotion.evaluate.recognizer import load_recognizer
    from inrmotion.train.run import load_run

    run = load_run(RUN)
    a = list(run.dataset.action_names).index("jump")
    gmms = load_run_gmms(RUN, list(run.dataset.action_names), run.dataset.labels())
    rec = load_recognizer(ROOT / "reports" / "recognizer-deepmimic.pt")
    mask = run.dataset.labels() == a
    return run, gmms[a], a, rec, run.sequence_mu.double().numpy()[mask, :gmms[a].beta_dim], run.dataset.lengths()[mask]


def test_sweep_of_the_shipped_jump_covers_every_length_and_sees_the_unbounded_sampler(jump, monkeypatch):
    run, gmm, a, rec, betas, lengths = jump
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = SW.sweep_action(run, gmm, a, rec, betas, lengths, seeds=4)
    assert [r["length"] for r in s["rows"]] == list(range(30, 90))
    assert s["untrained_lengths"] == 60 - len(set(lengths.tolist()))
    assert not set(range(70, 84)) & set(s["plausibility_over_bar"])
    assert 0.5 < s["accuracy_mean"] <= 1.0
    from inrmotion.generative import sampler as S
    monkeypatch.setattr(S, "bounded_offset", lambda iv, k, ell: ell - float(iv["length_means"][k]))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mutant = SW.sweep_action(run, gmm, a, rec, betas, lengths, seeds=4)
    assert set(range(76, 81)) <= set(mutant["plausibility_over_bar"])
    md = SW.render_markdown({"seeds": 4, "near_identical_m": 0.02, "plausibility_bar": 1.5,
                             "actions": {"jump": mutant}}, "mutant")
    assert "| jump | 60 (" in md and "76–" in md


def test_largest_rotation_step_finds_a_pop():
    from scipy.spatial.transform import Rotation

    from inrmotion.evaluate.progress import largest_rotation_step

    angles = np.concatenate([np.linspace(0, 30, 20), [170.0], np.linspace(172, 190, 10)])  # a 140° flip
    R = Rotation.from_euler("y", angles[:, None], degrees=True).as_matrix()
    assert largest_rotation_step(R) == pytest.approx(140.0, abs=1e-6)
    assert largest_rotation_step(R[:20]) == pytest.approx(30 / 19, abs=1e-6)


def test_sweep_counts_pops_against_the_real_fastest_turn(jump):
    run, gmm, a, rec, betas, lengths = jump
    pop = SW.real_pop_threshold(run, a)
    assert 10 < pop < 180  # twice the real jumps' fastest one-frame root turn
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = SW.sweep_action(run, gmm, a, rec, betas, lengths, seeds=2)
    assert s["pop_threshold_deg"] == pop and all(0.0 <= r["pops"] <= 1.0 for r in s["rows"])
