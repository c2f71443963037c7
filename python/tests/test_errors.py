# Copyright (c) hitask contributors. BSD-3-Clause.
# C++ errors arrive as ValueError with their message; a Python task's exception inside the
# noexcept resolve() fails its level and is raised once resolve() has returned.
import re

import numpy as np
import pytest

import hitask
from conftest import START


def test_bad_yaml_value_names_file_line_and_column(table2, tmp_path):
    lines = open(table2).read().splitlines()
    bad_line = next(i for i, line in enumerate(lines) if line.startswith("rho:")) + 1
    lines[bad_line - 1] = "rho: lots"
    path = tmp_path / "bad.yaml"
    path.write_text("\n".join(lines) + "\n")
    for load in (hitask.load_stack, hitask.run_scenario):
        with pytest.raises(ValueError) as error:
            load(str(path))
        assert re.match(rf"{re.escape(str(path))}:{bad_line}:\d+: .*rho", str(error.value)), \
            str(error.value)


def test_yaml_syntax_error_names_its_line(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("robot: lbr4\nstiffness: [1, 2\n")
    with pytest.raises(ValueError, match=rf"{re.escape(str(path))}:\d+:\d+"):
        hitask.load_stack(str(path))


class Failing(hitask.Task):
    def __init__(self):
        super().__init__("failing", 7)
        self.fail = True

    def evaluate(self, context):
        if self.fail:
            raise RuntimeError("sensor offline")
        return context.q_v, np.eye(7)


def stack_with_failing_second_level():
    top = hitask.CartesianPoseTask("position")
    top.set_subspace(np.eye(6)[:3])
    top.set_target(np.array([0.55, 0.2, 0.4]))
    top.set_gain(3.0)
    failing = Failing()
    failing.set_target(np.zeros(7))
    failing.set_gain(0.3)
    return [top, failing], failing


def test_python_exception_fails_its_level_and_is_reraised(lbr4):
    stack, failing = stack_with_failing_second_level()
    resolver = hitask.Resolver(lbr4, 200.0 * np.eye(7), stack)
    qd_v = np.full(7, 7.0)
    with pytest.raises(RuntimeError, match="sensor offline"):
        resolver.resolve_into(START, START, np.zeros(7), qd_v)
    report = resolver.report
    assert report.outcome == hitask.ResolveOutcome.level_failed
    assert report.failed_level == 1
    assert report.levels[0].status.usable and not report.levels[1].status.usable
    assert report.command_level == 0
    assert np.isfinite(qd_v).all() and not np.array_equal(qd_v, np.full(7, 7.0))
    # The process lives on and the error is not raised twice.
    failing.fail = False
    qd, report = resolver.resolve(START, START, np.zeros(7))
    assert report.outcome == hitask.ResolveOutcome.ok


def test_wrong_shapes_from_evaluate_raise_value_error(lbr4):
    class WrongShape(hitask.Task):
        def evaluate(self, context):
            return np.zeros(2), np.zeros((2, 7))

    resolver = hitask.Resolver(lbr4, np.eye(7), [WrongShape("wrong", 3)])
    with pytest.raises(ValueError, match="sigma of size 2 and a 2 x 7 jacobian; expected 3"):
        resolver.resolve(START, START, np.zeros(7))
    assert resolver.report.outcome == hitask.ResolveOutcome.top_level_failed


def test_invalid_resolver_arguments_raise_value_error(lbr4):
    with pytest.raises(ValueError, match="Task"):
        hitask.Resolver(lbr4, np.eye(7), ["not a task"])
    task = hitask.JointPositionTask("centre", 7)
    resolver = hitask.Resolver(lbr4, np.eye(7), [task])
    with pytest.raises(ValueError, match="7 entries"):
        resolver.resolve(np.zeros(3), np.zeros(3), np.zeros(3))
