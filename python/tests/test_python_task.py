# Copyright (c) hitask contributors. BSD-3-Clause.
# A task type written in Python gives the same command as the built-in type it reimplements.
import numpy as np

import hitask
from conftest import START


class PyJointPosition(hitask.Task):
    """sigma = q_v, A = I: the built-in joint_position task, in Python."""

    def __init__(self, name, dof):
        super().__init__(name, dof)

    def evaluate(self, context):
        return context.q_v, np.eye(len(context.q_v))


def make_stack(robot, joint_task):
    position = hitask.CartesianPoseTask("position")
    position.set_subspace(np.eye(6)[:3])
    position.set_target(np.array([0.55, 0.2, 0.4]))
    position.set_gain(3.0)
    joint_task.set_target(np.zeros(robot.dof))
    joint_task.set_gain(0.3)
    return [position, joint_task]


def drive(robot, stack, cycles):
    resolver = hitask.Resolver(robot, 200.0 * np.eye(robot.dof), stack, "active_set")
    q_v = START.copy()
    qd_v = np.zeros(robot.dof)
    commands = []
    for _ in range(cycles):
        qd_v, report = resolver.resolve(q_v, q_v, qd_v)
        assert report.outcome == hitask.ResolveOutcome.ok
        commands.append(qd_v)
        q_v = q_v + resolver.options.period * qd_v
    return np.array(commands)


def test_python_joint_position_task_matches_the_builtin(lbr4):
    builtin = drive(lbr4, make_stack(lbr4, hitask.JointPositionTask("centre", 7)), 100)
    python = drive(lbr4, make_stack(lbr4, PyJointPosition("centre", 7)), 100)
    assert np.abs(builtin).max() > 1e-2  # the joints move
    np.testing.assert_allclose(python, builtin, rtol=0.0, atol=1e-12)


def test_context_exposes_the_cycle_quantities(lbr4):
    seen = {}

    class Recorder(hitask.Task):
        def evaluate(self, context):
            seen["q_v"] = context.q_v
            seen["p"] = context.tool_v_position
            seen["J"] = context.jacobian_v
            seen["K"] = context.stiffness
            seen["context"] = context
            return np.zeros(1), np.zeros((1, 7))

    task = Recorder("recorder", 1)
    resolver = hitask.Resolver(lbr4, 100.0 * np.eye(7), [task])
    resolver.resolve(START, START, np.zeros(7))
    np.testing.assert_array_equal(seen["q_v"], START)
    np.testing.assert_allclose(seen["p"], lbr4.forward_kinematics(START)[0], atol=1e-15)
    np.testing.assert_allclose(seen["J"], lbr4.jacobian(START), atol=1e-15)
    np.testing.assert_array_equal(seen["K"], 100.0 * np.eye(7))
    # The context points into the resolver's workspace: unusable once evaluate() returned.
    try:
        seen["context"].q
    except RuntimeError as e:
        assert "only during the evaluate()" in str(e)
    else:
        raise AssertionError("an expired context must raise")
