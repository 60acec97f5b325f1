"""The close-up measures (evaluate/detail.py) on motions whose answer is known: a sinusoid's band, a damped
copy, a one-frame flip, a real jump's flight and a grounded mutant of it."""

import numpy as np
import pytest

from inrmotion.data import load_dataset
from inrmotion.data.rotations import axis_angle_to_matrix
from inrmotion.evaluate import detail as D

FPS = 30.0


def _swinging(freq_hz, amplitude=0.1, T=120, J=4):
    t = np.arange(T) / FPS
    j = np.zeros((T, J, 3))
    j[:, 1:, 0] = amplitude * np.sin(2 * np.pi * freq_hz * t)[:, None]
    return j


def test_a_gait_rhythm_lands_in_the_gait_band_and_jitter_above_it():
    gait, high = D.band_power(_swinging(1.5), FPS)
    assert gait > 100 * high
    gait, high = D.band_power(_swinging(6.0), FPS)
    assert high > 100 * gait


def test_damping_to_half_the_amplitude_quarters_the_gait_band():
    full, _ = D.band_power(_swinging(1.5, 0.1), FPS)
    damped, _ = D.band_power(_swinging(1.5, 0.05), FPS)
    assert damped / full == pytest.approx(0.25, rel=1e-6)


def test_a_one_frame_flip_is_the_largest_root_step():
    T = 30
    angles = np.radians(np.r_[np.arange(15) * 2.0, 120 + np.arange(15) * 2.0])
    v = np.zeros((T, 3))
    v[:, 1] = angles
    R = axis_angle_to_matrix(v)
    joints = np.zeros((T, 2, 3))
    ext = D.extremes(joints, joints, R, FPS)
    assert ext["root_step_deg"] == pytest.approx(120 - 28, abs=1e-6)
    sunk = joints.copy()
    sunk[7, 1, 1] = -0.05
    assert D.extremes(sunk, sunk, R, FPS)["deepest_m"] == pytest.approx(0.05)


def test_close_up_bar_fails_a_known_failure_and_passes_the_real_data_against_itself():
    rows = {"real": {"foot_skating_m_s": 0.5, "jerk_m_s3": 400.0},
            "generated": {"foot_skating_m_s": 1.0, "jerk_m_s3": 560.0},
            "generated_clean": {"foot_skating_m_s": 0.55, "jerk_m_s3": 600.0}}
    ext = {"real": {"spin": {"root_step_deg": 20.0, "joint_speed_m_s": 10.0, "deepest_m": 0.01}},
           "generated": {"spin": {"root_step_deg": 90.0, "joint_speed_m_s": 10.0, "deepest_m": 0.05}},
           "generated_clean": {"spin": {"root_step_deg": 90.0, "joint_speed_m_s": 10.0, "deepest_m": 0.0}}}
    detail = {"rows": rows, "extremes_per_action": ext,
              "rotation_travelled": {"spin": [{"length": 60, "ratio": 0.5}]}, "flight": None}
    verdict = {c: ok for c, _, ok in D.close_up_bar(detail)}
    assert [ok for c, ok in verdict.items() if "skating" in c] == [False, True]  # raw 2×, locked 1.1×
    assert verdict["jerk 0.8–1.2× real"] is False
    assert not any(ok for c, ok in verdict.items() if "root rotation above" in c or "travelled" in c)
    same = {"rows": {"real": rows["real"], "generated": rows["real"], "generated_clean": rows["real"]},
            "extremes_per_action": {"real": ext["real"], "generated": ext["real"], "generated_clean": ext["real"]},
            "rotation_travelled": {"spin": [{"length": 60, "ratio": 1.0}]}, "flight": None}
    assert all(ok for _, _, ok in D.close_up_bar(same))


def test_every_real_jump_flies_and_a_grounded_copy_does_not():
    ds = load_dataset("deepmimic")
    sk = ds.skeleton
    site_idx, _ = sk.foot_sites()
    jump = ds.action_names.index("jump")

    def flight(rot, root):
        P, G = sk.fk(rot.astype(np.float64), root.astype(np.float64), return_global=True)
        return sk.end_site_positions(P, G)[:, site_idx][..., 1].min(axis=1).max()

    seqs = [s for s in ds.sequences if s.action == jump]
    assert min(flight(s.rotations, s.root) for s in seqs) >= D.FLIGHT_M
    s = seqs[0]
    P, G = sk.fk(s.rotations.astype(np.float64), s.root.astype(np.float64), return_global=True)
    feet = sk.end_site_positions(P, G)[:, site_idx]
    grounded = s.root - np.c_[np.zeros(len(s.root)), feet[..., 1].min(axis=1), np.zeros(len(s.root))]
    assert flight(s.rotations, grounded) < 1e-9
