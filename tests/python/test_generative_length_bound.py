"""§4b step 4's bound on the length offset, §4.1's one rounding rule, and the shipped files' codes at every
slider length (docs/sampling.md §4b; the code-plausibility measure of evaluate/plausibility.py)."""

import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from inrmotion.evaluate.plausibility import RATIO_BAR, run_plausibility
from inrmotion.generative import sampler as S
from inrmotion.generative.gmm import GMMFit
from inrmotion.generative.gmm_json import gmm_file_dict, parse_gmm_dict, read_gmm_file

ROOT = Path(__file__).resolve().parents[2]
MODEL = ROOT / "public" / "models" / "default"
RUNS = ROOT / "reports" / "shipped-runs"


def _length_file(slope_scale=1.0):
    dim = 4
    fit = GMMFit(weights=np.array([0.5, 0.5]), means=np.array([[1.0, 0, 0, 0], [-1.0, 0, 0, 0]]),
                 covariances=np.stack([np.eye(dim) * 1e-4] * 2), components=2, attempts=1, collapsed=False,
                 population=10, covariance="diag", length_means=np.array([-1.0, 1.0]),
                 length_scales=np.array([0.25, 0.25]), slopes=np.ones((2, dim)) * slope_scale)
    d = gmm_file_dict("jump", "mlp", "concat", np.zeros(2), [(30, 90, fit)], dtype="float64",
                      length_standardisation={"mean": 60.0, "scale": 10.0})
    return parse_gmm_dict(d)


def test_the_offset_is_bounded_at_sqrt3_length_scales():
    g = _length_file()
    iv = g.intervals[0]
    bound = math.sqrt(3) * 0.25
    assert S.EXTRAPOLATION_BOUND == math.sqrt(3)
    for length in range(30, 91):
        ell = S.standardised_length(g, length)
        for k in range(2):
            d = S.bounded_offset(iv, k, ell)
            raw = ell - iv["length_means"][k]
            assert d == (raw if abs(raw) <= bound else math.copysign(bound, raw))
    # L = 60 lies 4 length scales from both components: the mean moves by √3·σ_ℓ·b, not 4·σ_ℓ·b
    s = S.sample_code(g, 60, 0)
    shift = s.beta[1:] - iv["means"][s.component][1:]  # coordinates 1..3 have mean 0, slope 1
    np.testing.assert_allclose(np.abs(shift), bound, atol=0.05)


def test_non_integer_lengths_round_half_up_in_one_rule():
    assert [S.round_length(v) for v in (59.5, 60.49, 60.5, 0.5, -0.5, 59.999, 61)] == [60, 60, 61, 1, 0, 60, 61]
    for bad in (float("nan"), float("inf")):
        with pytest.raises(ValueError, match="not a finite number"):
            S.round_length(bad)
    g = _length_file()
    assert S.sample_code(g, 59.5, 3).length == 60
    assert np.array_equal(S.sample_code(g, 59.5, 3).beta, S.sample_code(g, 60, 3).beta)


def _unbounded(gmm, length, seed, warn=True):
    """The sampler before the bound (a mutant the measure must catch)."""
    original = S.bounded_offset
    S.bounded_offset = lambda iv, k, ell: ell - float(iv["length_means"][k])
    try:
        return S.sample_code(gmm, length, seed, warn=warn)
    finally:
        S.bounded_offset = original


def _neighbour_ratio(sweep, n):
    """The larger ratio of the nearest trained length below and above n (either one at the range's ends)."""
    trained = [L for L, t in zip(sweep.lengths, sweep.trained) if t]
    near = [max((L for L in trained if L < n), default=None), min((L for L in trained if L > n), default=None)]
    return max(sweep.ratios[sweep.lengths.index(L)] for L in near if L is not None)


def _from_nowhere(sweep):
    return [(n, round(r, 2)) for n, r, t in zip(sweep.lengths, sweep.ratios, sweep.trained)
            if not t and r > max(RATIO_BAR, 1.1 * _neighbour_ratio(sweep, n))]


@pytest.fixture(scope="module", params=["mlp", "transformer"])
def shipped(request):
    from inrmotion.train.run import load_run

    run = load_run(RUNS / f"default-{request.param}")
    gmms = {p.stem: read_gmm_file(p) for p in (MODEL / request.param / "gmm").glob("*.json")}
    return request.param, run, gmms


def test_untrained_lengths_draw_codes_as_near_the_data_as_trained_ones(shipped):
    """At every integer slider length no training sequence has, the median distance of drawn codes to the
    nearest training code is within the 1.5× bar of the trained lengths' — or no worse than the trained
    lengths on either side (within 10 %), whose spread is the fit's, not the sampler's (docs/sampling.md
    §4b, "What the bound does not fix")."""
    name, run, gmms = shipped
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sweeps = run_plausibility(run, gmms, seeds=12)
    assert len(sweeps) == 15
    bad = {a: _from_nowhere(s) for a, s in sweeps.items()}
    assert not any(bad.values()), f"{name}: codes from nowhere at {bad}"


def test_the_measure_catches_the_unbounded_sampler():
    """The same measure on the sampler without the bound: the MLP's jump at 76–80 frames (no training jump
    has 70–83 frames) draws codes 2–4× farther from the data than at trained lengths."""
    from inrmotion.train.run import load_run

    run = load_run(RUNS / "default-mlp")
    g = {"jump": read_gmm_file(MODEL / "mlp" / "gmm" / "jump.json")}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sweep = run_plausibility(run, g, seeds=12, sample=_unbounded)["jump"]
        bounded = run_plausibility(run, g, seeds=12)["jump"]
    at = {n: r for n, r in zip(sweep.lengths, sweep.ratios)}
    assert min(at[n] for n in range(76, 81)) > 2.0 and max(at[n] for n in range(76, 81)) > 3.0
    assert {n for n, _ in _from_nowhere(sweep)} >= set(range(76, 81))
    assert not _from_nowhere(bounded)
    assert max(r for n, r in zip(bounded.lengths, bounded.ratios) if 70 <= n <= 83) < RATIO_BAR
