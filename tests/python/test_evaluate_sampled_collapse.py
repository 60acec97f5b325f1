"""Collapse tests on the sampled distribution (evaluate/sampled_collapse.py), on files whose answer is known."""

import numpy as np

from inrmotion.evaluate.sampled_collapse import sampled_collapse
from inrmotion.generative.gmm import GMMFit
from inrmotion.generative.gmm_json import gmm_file_dict, parse_gmm_dict

D = 4


def _file(means, slopes, length_means, scale=0.3):
    m = len(means)
    fit = GMMFit(weights=np.full(m, 1 / m), means=np.asarray(means, float), covariances=np.stack([np.eye(D) * scale ** 2] * m),
                 components=m, attempts=1, collapsed=False, population=10, covariance="diag",
                 length_means=np.asarray(length_means, float), length_scales=np.full(m, 0.5),
                 slopes=np.asarray(slopes, float))
    return parse_gmm_dict(gmm_file_dict("walk", "mlp", "concat", np.zeros(2), [(40, 80, fit)], dtype="float64",
                                        length_standardisation={"mean": 60.0, "scale": 10.0}))


def test_a_line_through_two_training_codes_collapses_at_their_lengths():
    """Component 0's conditional mean moves along the line through codes A (50 frames) and B (70 frames): at
    those lengths it is the training code (the copy the fitted mixture's test cannot see); component 1 sits
    far from every code."""
    a, b = np.array([2.0, 0, 0, 0]), np.array([4.0, 0, 0, 0])
    far = np.array([0, 9.0, 0, 0])
    g = _file(means=[(a + b) / 2, far], slopes=[(b - a) / 2, np.zeros(D)], length_means=[0.0, 0.0])
    codes, lengths = np.stack([a, b, far + np.array([0, 0, 5.0, 0])]), np.array([50, 70, 60])
    r = sampled_collapse(g, codes, lengths, ["clipA", "clipA", "clipB"])
    assert r["mean_collapsed_components"] == [0]
    lo, hi, count = r["mean_collapsed_lengths"]["0"]
    assert lo <= 50 and hi >= 70 and count >= 2
    # A and B are one performance (a clip and its mirror): component 0 is dominated by it
    assert r["judgeable"] and 0 in r["dominated_components"]
    # With A and B from different performances, component 0 holds half from each: still ≥ 0.5 → dominated
    # (the fit's strict > let exactly this pass); three performances sharing it would not be
    r3 = sampled_collapse(g, np.stack([a, b, (a + b) / 2]), np.array([50, 70, 60]), ["p1", "p2", "p3"])
    assert 0 not in r3["dominated_components"]


def test_one_performance_cannot_be_judged_and_interval_files_are_skipped():
    g = _file(means=[np.zeros(D)], slopes=[np.zeros(D)], length_means=[0.0])
    codes = np.array([[5.0, 0, 0, 0], [0, 5.0, 0, 0]])
    r = sampled_collapse(g, codes, np.array([50, 60]), ["solo", "solo"])
    assert not r["judgeable"] and r["dominated_components"] is None and r["mean_collapsed_components"] == []

    class Intervals:
        conditioning = "intervals"
    assert sampled_collapse(Intervals(), codes, np.array([50, 60]), ["a", "b"]) == {"conditioning": "intervals",
                                                                                    "tested": False}
