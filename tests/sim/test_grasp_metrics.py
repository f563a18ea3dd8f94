"""FGS and TPC on constructed hold states and keypoints."""
from __future__ import annotations

import numpy as np
import pytest

from mka_sim.grasp_metrics import (FgsConfig, HoldSample, contact_consistency,
                                               functional_grasp_success)


def hold(lifts, contacts, period=0.1):
    return [HoldSample(i * period, lift, contact) for i, (lift, contact) in enumerate(zip(lifts, contacts))]


def test_a_stable_hold_with_functional_contact_succeeds():
    result = functional_grasp_success(hold([0.1] * 101, [True] * 101))
    assert result.success and result.reason == "" and result.held_s == pytest.approx(10.0)
    assert (result.lifted, result.held, result.pressed) == (True, True, True)


def test_a_short_hold_fails():
    result = functional_grasp_success(hold([0.1] * 50, [True] * 50))
    assert not result.success and "held 4.90 s" in result.reason
    assert (result.lifted, result.held, result.pressed) == (True, False, True)


def test_a_dropped_tool_fails():
    lifts = [0.1] * 60 + [0.0] * 41
    result = functional_grasp_success(hold(lifts, [True] * 101))
    assert not result.success and "dropped" in result.reason and result.min_lift_m == 0.0
    assert (result.lifted, result.held, result.pressed) == (False, False, True)


def test_a_slipping_tool_fails():
    lifts = list(np.linspace(0.1, 0.07, 101))
    result = functional_grasp_success(hold(lifts, [True] * 101), FgsConfig(min_lift_m=0.05))
    assert not result.success and "slipped" in result.reason
    assert (result.lifted, result.held, result.pressed) == (True, False, True)


def test_holding_without_the_functional_finger_fails():
    contacts = [True] * 50 + [False] * 51
    result = functional_grasp_success(hold([0.1] * 101, contacts))
    assert not result.success and "functional finger" in result.reason
    assert result.contact_fraction == pytest.approx(50 / 101)
    assert (result.lifted, result.held, result.pressed) == (True, True, False)


def test_no_samples_is_a_failure():
    result = functional_grasp_success([])
    assert not result.success and (result.lifted, result.held, result.pressed) == (False,) * 3


def test_tpc_counts_keypoints_inside_their_contact_regions():
    truth = np.array([[0.5, 0.0, 0.1], [0.5, 0.07, 0.1], [0.4, 0.03, 0.2]])
    assert contact_consistency(truth, truth) == 1.0
    moved = truth + [[0.01, 0, 0], [0.0, 0.03, 0], [0, 0, 0]]
    assert contact_consistency(moved, truth, 0.02) == pytest.approx(2 / 3)
    moved[2] = np.nan
    assert contact_consistency(moved, truth, 0.02) == pytest.approx(1 / 3)
    with pytest.raises(ValueError, match=r"\(3, 3\)"):
        contact_consistency(truth[:2], truth)
