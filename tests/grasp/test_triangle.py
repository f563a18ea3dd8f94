"""The paper's triangle frame and relative transform (Sec. III-B), and degenerate input."""
from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import given, settings

from grasp_helpers import apply, poses, triangles
from mka_grasp.errors import KeypointError
from mka_grasp.fit import fit_triangle
from mka_grasp.triangle import ShapeLimits, check_shape, relative_transform, triangle_frame
from mka_grasp.wrist_target import wrist_targets
from mka_msgs_py.poses import invert


@settings(max_examples=100, deadline=None)
@given(triangles())
def test_frame_follows_the_paper_definition(points):
    f, l, w = points
    frame = triangle_frame(check_shape(points))
    x, y, z, origin = frame[:3, 0], frame[:3, 1], frame[:3, 2], frame[:3, 3]
    np.testing.assert_allclose(x, (f - w) / np.linalg.norm(f - w), atol=1e-12)
    normal = np.cross(f - w, l - w)
    np.testing.assert_allclose(z, normal / np.linalg.norm(normal), atol=1e-12)
    np.testing.assert_allclose(y, np.cross(z, x), atol=1e-12)
    np.testing.assert_allclose(origin, w)
    np.testing.assert_allclose(frame[:3, :3].T @ frame[:3, :3], np.eye(3), atol=1e-12)
    assert np.linalg.det(frame[:3, :3]) == pytest.approx(1.0)
    np.testing.assert_array_equal(frame[3], [0, 0, 0, 1])


@settings(max_examples=100, deadline=None)
@given(triangles(), poses())
def test_frame_moves_with_the_triangle(points, pose):
    np.testing.assert_allclose(triangle_frame(apply(pose, points)),
                               pose @ triangle_frame(points), atol=1e-12)


def test_hand_derived_example_paper_equations_and_flange_chain_agree():
    # Hand triangle in tool0: W at the flange origin, F 0.1 m along x, L 0.1 m along y,
    # so H = identity and T_flange_H = I. Current flange pose: identity (hand points
    # in the base frame equal the tool0 points).
    hand = np.array([[0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.0]])
    # Object keypoints: the same triangle turned 90 deg about z and moved to (0.5, 0, 0.2).
    #   x_o = (F_o - W_o)/|.| = (0, 1, 0); L_o - W_o = (-0.1, 0, 0);
    #   z_o = (0,1,0) x (-1,0,0) = (0, 0, 1); y_o = z_o x x_o = (-1, 0, 0).
    obj = np.array([[0.5, 0.1, 0.2], [0.4, 0.0, 0.2], [0.5, 0.0, 0.2]])
    r_o = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    np.testing.assert_allclose(triangle_frame(obj)[:3, :3], r_o, atol=1e-15)
    # Paper: R = R_O^-1 R_H = R_O^T; T = R_O^T (W - W_o) = R_O^T (-0.5, 0, -0.2)
    #        = (x_o.v, y_o.v, z_o.v) = (0, 0.5, -0.2).
    rotation, translation = relative_transform(obj, hand)
    np.testing.assert_allclose(rotation, r_o.T, atol=1e-15)
    np.testing.assert_allclose(translation, [0.0, 0.5, -0.2], atol=1e-15)
    # (R, T) is the hand in the object frame; bringing H onto O moves the flange to
    # [R T]^-1 = [R^T, -R^T T] = [R_O, (0.5, 0, 0.2)].
    expected = np.array([[0.0, -1.0, 0.0, 0.5], [1.0, 0.0, 0.0, 0.0],
                         [0.0, 0.0, 1.0, 0.2], [0.0, 0.0, 0.0, 1.0]])
    relative = np.eye(4)
    relative[:3, :3], relative[:3, 3] = rotation, translation
    np.testing.assert_allclose(invert(relative), expected, atol=1e-15)
    # Flange chain: T_base_flange = T_base_O (T_flange_H)^-1 on the fitted points.
    fit = fit_triangle(hand, obj)
    wrist = wrist_targets(triangle_frame(fit.adjusted), triangle_frame(hand)).wrist
    np.testing.assert_allclose(wrist, expected, atol=1e-12)


@settings(max_examples=100, deadline=None)
@given(triangles(), poses(), poses())
def test_paper_relative_pose_and_flange_chain_agree_for_any_current_pose(hand, current, target):
    # Hand triangle p (tool0), current flange pose C, object keypoints = target G . p.
    # Paper: X = T_O^-1 T_H with T_H the hand frame at C; moving H onto O gives the
    # flange C T_flange_H X^-1 T_flange_H^-1, which must equal the chain's result G.
    obj = apply(target, hand)
    rotation, translation = relative_transform(obj, apply(current, hand))
    relative = np.eye(4)
    relative[:3, :3], relative[:3, 3] = rotation, translation
    flange_from_hand = triangle_frame(hand)
    via_paper = current @ flange_from_hand @ invert(relative) @ invert(flange_from_hand)
    fit = fit_triangle(hand, obj)
    via_chain = wrist_targets(triangle_frame(fit.adjusted), flange_from_hand).wrist
    np.testing.assert_allclose(via_paper, target, atol=1e-9)
    np.testing.assert_allclose(via_chain, target, atol=1e-9)


@pytest.mark.parametrize("points, reason", [
    (np.zeros((2, 3)), KeypointError.WRONG_SHAPE),
    (np.zeros((3, 2)), KeypointError.WRONG_SHAPE),
    (np.zeros((4, 3)), KeypointError.WRONG_SHAPE),
    ([[0.1, 0, 0], [0, np.nan, 0], [0, 0, 0]], KeypointError.NON_FINITE),
    ([[0.1, 0, 0], [0, 0.1, 0], [np.inf, 0, 0]], KeypointError.NON_FINITE),
    ([[0.1, 0, 0], [0, 0.1, 0], [1e200, 0, 0]], KeypointError.OUT_OF_RANGE),
    ([[0.1, 0, -2e3], [0, 0.1, 0], [0, 0, 0]], KeypointError.OUT_OF_RANGE),
    ([[0.1, 0, 0], [0.1, 0.001, 0], [0, 0, 0]], KeypointError.COINCIDENT),
    ([[0, 0, 0], [0.1, 0.1, 0], [0, 0, 0]], KeypointError.COINCIDENT),
    ([[0.1, 0, 0], [0.2, 0.0005, 0], [0, 0, 0]], KeypointError.COLLINEAR),
])
def test_degenerate_triangles_are_rejected_with_their_reason(points, reason):
    with warnings.catch_warnings(), pytest.raises(KeypointError) as caught:
        warnings.simplefilter("error")                   # no overflow on the way to the error
        check_shape(points, ShapeLimits(min_side_m=0.005, min_height_m=0.002))
    assert caught.value.reason == reason
    assert str(caught.value).startswith(reason)


def test_non_finite_message_names_the_role():
    with pytest.raises(KeypointError, match="little_finger"):
        check_shape([[0.1, 0, 0], [0, np.nan, 0], [0, 0, 0]])
