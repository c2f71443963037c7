# Copyright (c) hitask contributors. BSD-3-Clause.
# Named frames of robot trees from Python: the frame list, the joints on a frame's path, and a
# frame's pose and Jacobian against finite differences.
import numpy as np
import pytest

import hitask


def gripper(root, **frames):
    options = hitask.ChainOptions()
    for name, (link, position) in frames.items():
        options.add_frame(name, link, np.asarray(position, dtype=float))
    return hitask.KdlRobot.from_urdf_file(str(root / "tests" / "data" / "lbr4_gripper.urdf"), options)


def test_branching_urdf_lists_its_frames_and_has_no_tool(root):
    robot = gripper(root, lens=("camera", [0.0, 0.0, 0.02]))
    assert robot.dof == 9
    assert not robot.has_tool_frame
    assert not robot.is_chain
    names = robot.frame_names
    assert "tool" not in names
    assert {"camera", "finger_left", "lens"} <= set(names)
    assert robot.frame_joints("finger_right") == [0, 1, 2, 3, 4, 5, 6, 8]
    with pytest.raises(ValueError, match="unknown frame 'palm'"):
        robot.frame_joints("palm")


def test_frame_jacobian_matches_finite_differences(root):
    robot = gripper(root, lens=("camera", [0.01, 0.0, 0.02]))
    q = np.linspace(-0.4, 0.5, 9)
    q[7:] = 0.01
    position, rotation, jacobian = robot.frame_pose_and_jacobian(q, "lens")
    h = 1e-6
    for j in range(9):
        step = np.zeros(9)
        step[j] = h
        plus = robot.frame_pose_and_jacobian(q + step, "lens")[0]
        minus = robot.frame_pose_and_jacobian(q - step, "lens")[0]
        assert np.allclose((plus - minus) / (2 * h), jacobian[:3, j], atol=1e-7)
    assert np.all(jacobian[:, 7:] == 0.0)  # the fingers are not on the lens's path
    assert np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)


def test_dual_lbr4_is_two_lbr4(root):
    dual = hitask.KdlRobot.builtin("dual_lbr4")
    single = hitask.KdlRobot.builtin("lbr4")
    q = np.linspace(-0.5, 0.6, 14)
    left = dual.frame_pose_and_jacobian(q, "left_tool")
    right = dual.frame_pose_and_jacobian(q, "right_tool")
    assert np.allclose(left[0], single.forward_kinematics(q[:7])[0], atol=1e-12)
    assert np.allclose(right[0], single.forward_kinematics(q[7:])[0] + [0.0, -1.0, 0.0], atol=1e-12)
    assert np.allclose(right[2][:, 7:], single.jacobian(q[7:]), atol=1e-12)
