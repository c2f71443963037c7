# Copyright (c) hitask contributors. BSD-3-Clause.
# Task-stack files and QP recordings.
import numpy as np

import hitask
from conftest import START


def test_load_stack_reads_the_file(table2):
    stack = hitask.load_stack(table2)
    assert stack.robot_name == "lbr4"
    np.testing.assert_array_equal(stack.stiffness, 200.0 * np.eye(7))
    np.testing.assert_allclose(stack.limits.velocity_max, np.deg2rad(20.0) * np.ones(7))
    assert stack.resolver_options.rho == 0.01
    assert stack.period == 0.002
    assert [name for name, _ in stack.levels] == [t.name for t in stack.tasks]
    assert [t.type for t in stack.tasks] == ["wrench", "cartesian_pose", "cartesian_pose",
                                             "joint_position"]
    np.testing.assert_array_equal(stack.tasks[2].sigma_min, [0.8, 0.0, 0.3])


def test_stack_resolver_runs(table2):
    stack = hitask.load_stack(table2)
    resolver = stack.make_resolver()
    assert resolver.level_count == 4
    qd_v, report = resolver.resolve(START, START, np.zeros(7))
    assert report.outcome == hitask.ResolveOutcome.ok
    assert len(report.levels) == 4
    assert np.abs(qd_v).max() <= np.deg2rad(20.0) + 1e-9


def test_recording_replays_through_every_backend(table2, tmp_path):
    path = tmp_path / "qps.jsonl"
    hitask.run_scenario(table2, duration=0.1, record_qps=str(path))
    recording = hitask.read_qp_recording(str(path))
    assert recording.cycles == 50 and recording.max_level == 3
    first = recording[0]
    assert first.problem.variables == first.x.size
    for name in [n for n, available in hitask.backends() if available]:
        replayed = hitask.replay(recording, name)
        assert replayed.qps == len(recording)
        assert replayed.cycle_times.shape == (recording.cycles,)
        if name == "active_set":
            # The recording came from this backend: the replay finds the same optima.
            assert replayed.compared == len(recording)
            assert replayed.max_dx < 1e-6
    summary = hitask.replay_summary(recording, [hitask.replay(recording, "active_set")])
    assert "active_set" in summary
