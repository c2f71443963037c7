# Copyright (c) hitask contributors. BSD-3-Clause.
# A resolver holds its robot, tasks and backend: they outlive the caller's names.
import gc
import weakref

import numpy as np

import hitask
from conftest import START


class PyJointPosition(hitask.Task):
    def evaluate(self, context):
        return context.q_v, np.eye(7)


def test_task_robot_and_backend_referenced_only_by_the_resolver_survive():
    robot = hitask.load_robot("lbr4")
    task = PyJointPosition("centre", 7)
    task.set_target(np.zeros(7))
    task.set_gain(1.0)
    builtin = hitask.JointPositionTask("also_centre", 7)
    builtin.set_target(np.zeros(7))
    builtin.set_gain(1.0)
    backend = hitask.make_backend("active_set")
    resolver = hitask.Resolver(robot, np.eye(7), [task, builtin], backend)
    alive = [weakref.ref(o) for o in (robot, task, builtin, backend)]
    del robot, task, builtin, backend
    gc.collect()
    assert all(ref() is not None for ref in alive)
    qd_v, report = resolver.resolve(START, START, np.zeros(7))
    assert report.outcome == hitask.ResolveOutcome.ok
    assert np.isfinite(qd_v).all() and np.abs(qd_v).max() > 1e-3
    # And the resolver gives them up when it goes.
    del resolver
    gc.collect()
    assert all(ref() is None for ref in alive)


def test_stack_tasks_keep_their_stack_alive(table2):
    stack = hitask.load_stack(table2)
    tasks = stack.tasks
    stack_ref = weakref.ref(stack)
    del stack
    gc.collect()
    assert stack_ref() is not None
    assert [t.name for t in tasks] == ["contact_force", "orientation", "position", "joint_centre"]
