"""A run's summary records its determinism context, read from the process itself, and contexts compare key by
key (an unknown field never counts as equal)."""

import json

import torch

from inrmotion.train.determinism import EXACT_KEYS, context_differences, determinism_context, flush_denormal_active
from inrmotion.train.presets import get_preset
from inrmotion.train.synthetic import synthetic_dataset
from inrmotion.train.trainer import Trainer


def test_a_finished_run_records_the_context_it_ran_in(tmp_path, monkeypatch):
    monkeypatch.setenv("MKL_CBWR", "COMPATIBLE")  # read at the summary, not at import
    cfg = get_preset("tiny")
    cfg.max_sequences, cfg.epochs = None, 2
    tr = Trainer(cfg, synthetic_dataset(4), tmp_path / "run", progress=False, plot=False)
    tr.run()
    got = json.loads((tmp_path / "run" / "summary.json").read_text())["determinism"]
    assert set(EXACT_KEYS) <= set(got)
    assert got["torch"] == torch.__version__ and got["aten_cpu_capability"] == torch.backends.cpu.get_cpu_capability()
    assert got["intra_op_threads"] == torch.get_num_threads()
    assert got["flush_denormal"] is True  # conftest.py flushes, as `inrmotion train` does
    assert got["deterministic_algorithms"] is True  # the tiny preset is deterministic
    assert got["kernel_env"]["MKL_CBWR"] == "COMPATIBLE"
    assert got["cpu_vendor"] and isinstance(got["cpu_isa"], list)  # /proc/cpuinfo (Linux)
    assert context_differences(got, got) == []


def test_flush_denormal_is_read_from_the_cpu_state():
    try:
        torch.set_flush_denormal(False)
        assert flush_denormal_active() is False
    finally:
        torch.set_flush_denormal(True)
    assert flush_denormal_active() is True


def test_contexts_differ_on_any_exact_key_and_on_unknown_fields():
    here = determinism_context()
    other = dict(here, intra_op_threads=here["intra_op_threads"] + 1)
    assert context_differences(here, other) == [f"intra_op_threads: {here['intra_op_threads']!r} → "
                                                f"{here['intra_op_threads'] + 1!r}"]
    unknown = dict(here, aten_cpu_capability=None)
    assert [d.split(":")[0] for d in context_differences(unknown, here)] == ["aten_cpu_capability"]
    # python and numpy reach the losses only through the dataset's bytes (its content digest): not compared
    assert context_differences(dict(here, python="0.0"), here) == []
