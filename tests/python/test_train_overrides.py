"""`--set FIELD=VALUE`: every value is parsed and type-checked against the config field (one-line errors)."""

import pytest

from inrmotion.errors import UserError
from inrmotion.train.cli import apply_overrides
from inrmotion.train.presets import get_preset


@pytest.mark.parametrize("pair,message", [
    ("loss.kl=abc", r"field 'loss.kl' expects float, got 'abc' \(str\)"),
    ("model.hidden=3", r"field 'model.hidden' expects list\[int\], got 3"),
    ("model.hidden=[1,\"a\"]", r"field 'model.hidden' expects list\[int\]"),
    ("optim.decoder_batch=1.5", r"field 'optim.decoder_batch' expects int \| None, got 1.5"),
    ("deterministic=1", r"field 'deterministic' expects bool, got 1"),
    ("epochs=null", r"field 'epochs' cannot be null"),
    ("loss=3", r"config has no field 'loss'"),
    ("nosuch.kl=1", r"config has no section 'nosuch'"),
    ("loss.nosuch=1", r"config has no field 'loss.nosuch'"),
    ("loss.kl", r"expected FIELD=VALUE"),
])
def test_bad_values_name_field_value_and_type(pair, message):
    with pytest.raises(UserError, match=message):
        apply_overrides(get_preset("tiny"), [pair])


@pytest.mark.parametrize("pair,message", [
    ("loss.kl=-1", r"field 'loss.kl' is -1.0; use a weight >= 0"),
    ("loss.contact=-2", r"field 'loss.contact' is -2.0"),
    ("frames=0", r"field 'frames' is 0"),
    ("model.architecture=rnn", r"field 'model.architecture' is 'rnn'; use one of"),
])
def test_out_of_range_values_fail_validation(pair, message):
    cfg = apply_overrides(get_preset("tiny"), [pair])
    with pytest.raises(UserError, match=message):
        cfg.validate()


def test_good_values_are_typed():
    cfg = apply_overrides(get_preset("tiny"), ["loss.kl=1", "time_budget_s=null", "model.hidden=[8,8]",
                                               "optim.decoder_batch=16", "temporal=consecutive"])
    assert cfg.loss.kl == 1.0 and isinstance(cfg.loss.kl, float)
    assert cfg.time_budget_s is None and cfg.model.hidden == [8, 8] and cfg.optim.decoder_batch == 16
    assert cfg.temporal == "consecutive"
    cfg.validate()
