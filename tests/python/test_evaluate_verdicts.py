"""Per-sample completion verdicts (evaluate/verdicts.py), calibrated: every real sequence completes its action
at its own length, and a frozen copy of it (its first frame held) completes none."""

import numpy as np
import pytest

from inrmotion.data import load_dataset
from inrmotion.evaluate.verdicts import CRITERIA, judge_for


@pytest.fixture(scope="module")
def data():
    return load_dataset("deepmimic")


@pytest.mark.parametrize("name", sorted(CRITERIA))
def test_real_sequences_complete_and_frozen_copies_do_not(data, name):
    a = data.action_names.index(name)
    judge = judge_for(data, a)
    seqs = [s for s in data.sequences if int(s.action) == a]
    for s in seqs[:6]:
        T = s.root.shape[0]
        joints = data.skeleton.fk(s.rotations.astype(np.float64), s.root.astype(np.float64))
        assert judge.share(T, [joints], [s.rotations[:, 0]]) == 1.0
        frozen = np.repeat(joints[:1], T, axis=0)
        assert judge.share(T, [frozen], [np.repeat(s.rotations[:1, 0], T, axis=0)]) == 0.0


def test_a_length_no_real_sequence_is_near_cannot_be_judged(data):
    judge = judge_for(data, data.action_names.index("getup"))
    assert judge.threshold(5) is None
    assert judge.share(5, [np.zeros((5, 15, 3))], [np.tile(np.eye(3), (5, 1, 1))]) is None
    assert judge_for(data, data.action_names.index("kick")) is None
