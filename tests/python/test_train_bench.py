"""The benchmark's FLOP accounting (the timings themselves are a benchmark, not a test)."""

import types

import pytest
import torch

from inrmotion.train import bench
from inrmotion.train.bench import _a4_iteration, _flops, matmul_peak
from inrmotion.train.presets import get_preset


def test_a4_mlp_iteration_flops_match_the_layer_sizes():
    step, params = _a4_iteration(get_preset("paper-mlp"))
    assert params == 512 * 1000 + 1000 + 1000 * 500 + 500 + 500 * 500 + 500 + 500 * 200 + 200 + 200 * 100 + 100 \
        + 100 * 93 + 93
    frames, seqs = 32 * 5, 32
    per_frame = 256 * 1000 + 1000 * 500 + 500 * 500 + 500 * 200 + 200 * 100 + 100 * 93  # τ half + hidden + head
    forward = 2 * (frames * per_frame + seqs * 256 * 1000)  # the code half once per sequence
    # Backward: weight gradients for every layer, input gradients for all but the first layer's inputs.
    backward = 2 * forward - 2 * (frames * 256 * 1000 + seqs * 256 * 1000)
    assert _flops(step) == forward + backward


def test_matmul_peak_reports_best_and_median(monkeypatch):
    """The arithmetic on a fake clock (a real clock makes it a benchmark: inrmotion bench train,
    docs/performance.md): the median and the best of the timed repeats, warm-up calls untimed."""
    durations = [0.004, 0.002, 0.003, 0.009, 0.001]  # median 0.003 ≠ mean
    ticks = iter([t for i, d in enumerate(durations) for t in (10.0 * i, 10.0 * i + d)])
    monkeypatch.setattr(bench, "time", types.SimpleNamespace(perf_counter=lambda: next(ticks)))
    p = matmul_peak(n=128, repeats=5)
    assert next(ticks, None) is None, "every repeat timed once"
    flop = 2 * 128**3
    assert p == {"n": 128, "median_s": pytest.approx(0.003), "median_gflops": pytest.approx(flop / 0.003 / 1e9),
                 "gflops": pytest.approx(flop / 0.001 / 1e9)}
