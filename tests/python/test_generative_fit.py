"""`inrmotion fit` and `inrmotion generate` on a real run folder (fresh decoder, codes set directly)."""

import json
from dataclasses import replace
import warnings

import numpy as np
import pytest

from fitted_run import FAST_FIT, make_run
from inrmotion.cli import main
from inrmotion.errors import UserError
from inrmotion.generative.fit import (SHIPPED_ACTION_BYTES, SHIPPED_COVARIANCE, FitConfig, action_file_name, component_bytes, draw_representations, fit_run,
                                      start_components)
from inrmotion.generative.generate import generate, save_npz
from inrmotion.generative.gmm import GMMConfig, GMMFit
from inrmotion.generative.gmm_json import gmm_file_dict, read_gmm_file
from inrmotion.generative.sampler import sample_code
from inrmotion.train.run import load_run

CFG = FitConfig(**FAST_FIT, gmm=GMMConfig(max_components=4, max_attempts=3))


@pytest.fixture(scope="module")
def fitted(tmp_path_factory):
    path = make_run(tmp_path_factory.mktemp("runs") / "mlp")
    report = fit_run(path, CFG, log=lambda *a: None)
    return path, report


def test_fit_writes_one_valid_gmm_per_action(fitted):
    path, report = fitted
    run = load_run(path)
    lengths, labels = run.dataset.lengths(), run.dataset.labels()
    assert sorted(report["actions"]) == sorted(run.dataset.action_names)
    for a, name in enumerate(run.dataset.action_names):
        g = read_gmm_file(path / "gmm" / action_file_name(name))
        mine = lengths[labels == a]
        assert min(s for s, _ in g.spans) == mine.min() and max(e for _, e in g.spans) == mine.max()
        assert g.beta_dim == run.beta_dim and g.composition == run.composition and g.decoder == "mlp"
        np.testing.assert_allclose(g.alpha_mean, run.action_mu[a].double().numpy(), rtol=1e-12)
        for iv, info in zip(g.intervals, report["actions"][name]["intervals"]):
            inside = int(((mine >= iv["start"]) & (mine <= iv["end"])).sum())
            assert info["sequences"] == inside >= CFG.min_sequences
            assert iv["fit"]["population"] == inside * CFG.samples_per_sequence
            assert 1 <= info["components"] == len(iv["weights"]) <= 4 and info["attempts"] >= 1
    log = json.loads((path / "gmm" / "fit_log.json").read_text())
    assert log["config"]["samples_per_sequence"] == 10 and set(log["actions"]) == set(report["actions"])


def test_representations_are_posterior_samples():
    mu, logvar = np.array([[1.0, -2.0], [0.0, 5.0]]), np.log(np.array([[0.25, 1.0], [4.0, 0.01]]))
    r = draw_representations(mu, logvar, 4000, seed=0)
    assert r.shape == (2, 4000, 2)
    np.testing.assert_allclose(r.mean(1), mu, atol=0.08)
    np.testing.assert_allclose(r.std(1), np.sqrt(np.exp(logvar)), rtol=0.05)


def test_component_budget_matches_real_file_sizes():
    d = 128
    fit = GMMFit(weights=np.full(3, 1 / 3), means=np.random.default_rng(0).normal(size=(3, d)),
                 covariances=np.stack([np.eye(d) * (k + 1) for k in range(3)]), components=3, attempts=1,
                 collapsed=False, population=1000)
    for dtype in ("float16", "float32"):
        one = len(json.dumps(gmm_file_dict("a", "mlp", "add", np.zeros(d), [(30, 60, fit)], dtype=dtype),
                             separators=(",", ":")))
        two = len(json.dumps(gmm_file_dict("a", "mlp", "add", np.zeros(d), [(30, 60, fit), (50, 90, fit)],
                                           dtype=dtype), separators=(",", ":")))
        per_component = (two - one) / 3
        assert abs(per_component - component_bytes(d, dtype)) < 0.01 * per_component
    # diagonal components are small, so compare 3 against 6 components in one interval (no interval overhead)
    three = replace(fit, covariance="diag")
    six = replace(three, weights=np.full(6, 1 / 6), means=np.tile(fit.means, (2, 1)),
                  covariances=np.tile(fit.covariances, (2, 1, 1)), components=6)
    small, large = (len(json.dumps(gmm_file_dict("a", "mlp", "add", np.zeros(d), [(30, 60, f)], dtype="float16"),
                                   separators=(",", ":"))) for f in (three, six))
    assert abs((large - small) / 3 - component_bytes(d, "float16", "diag")) < 0.01 * (large - small) / 3
    cfg = FitConfig(action_bytes=SHIPPED_ACTION_BYTES)
    assert start_components(cfg, 3, 128) == 6 and start_components(cfg, 2, 128) == 9  # 410 kB: docs/artifacts.md
    assert start_components(cfg, 3, 16) == 15  # small codes: the paper's 15
    assert start_components(FitConfig(), 3, 128) == 15  # the library default has no budget
    assert 3 * start_components(cfg, 3, 128) * component_bytes(128, "float16") <= cfg.action_bytes


def test_generate_decodes_the_sampled_code(fitted, tmp_path):
    path, _ = fitted
    r = generate(path, "walk", 60, seed=3, log=lambda *a: None)
    assert r["joints"].shape == (60, 15, 3) and r["rotations"].shape == (60, 15, 3, 3) and r["root"].shape == (60, 3)
    run = load_run(path)
    s = sample_code(read_gmm_file(path / "gmm" / "walk.json"), 60, 3)
    np.testing.assert_array_equal(r["beta"], s.beta)
    ref = run.decode(s.code.astype(np.float32)[None], 60)
    np.testing.assert_allclose(r["joints"], ref["joints"][0].numpy(), atol=1e-6)
    np.testing.assert_allclose(r["joints"], run.dataset.skeleton.fk(r["rotations"], r["root"]), atol=1e-5)
    save_npz(tmp_path / "m.npz", r)
    z = np.load(tmp_path / "m.npz")
    meta = json.loads(str(z["metadata"]))
    assert meta["action"] == "walk" and meta["length"] == 60 and meta["seed"] == 3 and float(z["fps"]) == 30.0
    assert meta["component"] == s.component and meta["interval"] == list(s_interval(path, s))
    np.testing.assert_array_equal(z["joints"], r["joints"])


def s_interval(path, s):
    iv = read_gmm_file(path / "gmm" / "walk.json").intervals[s.interval]
    return iv["start"], iv["end"]


def test_generate_cli_clamps_long_lengths_with_a_warning(fitted, tmp_path, capsys):
    path, _ = fitted
    out = tmp_path / "long.npz"
    assert main(["generate", "--run", str(path), "--action", "kick", "--length", "900", "--seed", "1",
                 "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "length 900 is outside the trained range" in printed
    meta = json.loads(str(np.load(out)["metadata"]))
    assert meta["requested_length"] == 900 and meta["length"] == read_gmm_file(path / "gmm" / "kick.json").spans[-1][1]


@pytest.mark.parametrize("argv,message", [
    (["--action", "fly", "--length", "60"], "--action 'fly' is not an action"),
    (["--action", "walk", "--length", "0"], "--length 0"),
    (["--action", "walk", "--length", "60", "--seed", "-1"], "--seed -1"),
])
def test_generate_bad_input(fitted, tmp_path, capsys, argv, message):
    path, _ = fitted
    assert main(["generate", "--run", str(path), *argv, "--out", str(tmp_path / "x.npz")]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "x.npz").exists()


def test_generate_without_fit_and_fit_bad_input(tmp_path, capsys):
    path = make_run(tmp_path / "unfitted")
    with pytest.raises(UserError, match="no GMM for action 'walk'.*inrmotion fit"):
        generate(path, "walk", 60, 0)
    with pytest.raises(UserError, match="not in run"):
        fit_run(path, CFG, actions=["fly"], log=lambda *a: None)
    assert main(["fit", "--run", str(path), "--d-min", "5", "--d-overlap", "9"]) == 2
    assert "--d-overlap" in capsys.readouterr().err
    assert not (path / "gmm").exists()
    assert main(["fit", "--run", str(tmp_path / "nothing")]) == 2
    assert "not a run folder" in capsys.readouterr().err


@pytest.mark.parametrize("flags, expected", [([], SHIPPED_COVARIANCE), (["--covariance", "full"], "full")])
def test_fit_cli_covariance(tmp_path, flags, expected):
    """`inrmotion fit` fits the shipped covariance type unless --covariance says otherwise, for either decoder."""
    for architecture in ("mlp", "transformer"):
        path = make_run(tmp_path / architecture, architecture=architecture)
        assert main(["fit", "--run", str(path), "--action", "walk", "--samples", "10", "--min-sequences", "10",
                     "--max-components", "3", "--max-attempts", "2", *flags]) == 0
        assert read_gmm_file(path / "gmm" / "walk.json").covariance == expected
        fit_log = json.loads((path / "gmm" / "fit_log.json").read_text())
        assert fit_log["config"]["gmm"]["covariance"] == expected  # the log records what was fitted
