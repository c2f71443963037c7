# Copyright (c) hitask contributors. BSD-3-Clause.
# Module metadata, QP backends on a hand-written QP, robot kinematics and error mapping.
import numpy as np
import pytest

import hitask
from conftest import START


def test_version_matches_the_cmake_project(root):
    cmake = (root / "CMakeLists.txt").read_text()
    assert f"VERSION {hitask.__version__} " in cmake


def test_backends_list_names_and_availability():
    listed = dict(hitask.backends())
    assert "active_set" in listed and listed["active_set"] is True
    for name, available in listed.items():
        if available:
            assert hitask.make_backend(name).name == name
        else:
            with pytest.raises(RuntimeError, match=name):
                hitask.make_backend(name)


def box_qp():
    # min 1/2 |x - c|^2 s.t. x1 + x2 <= 1, 0 <= x <= 2 with c = (2, 0.5): the projection onto
    # the row alone, (1.25, -0.25), leaves the box, so x = (1, 0) with the row and x2 >= 0 active
    # (multipliers y = 1, z2 = -0.5: strictly complementary).
    problem = hitask.QpProblem(2, 1)
    problem.H = np.eye(2)
    problem.g = -np.array([2.0, 0.5])
    problem.C = np.array([[1.0, 1.0]])
    problem.lbC = np.array([-np.inf])
    problem.ubC = np.array([1.0])
    problem.lb = np.zeros(2)
    problem.ub = np.full(2, 2.0)
    return problem


def test_active_set_solves_a_small_qp_and_warm_starts():
    backend = hitask.make_backend("active_set")
    backend.setup(hitask.QpDims(2, 1))
    solution = hitask.QpSolution(2, 1)
    assert backend.solve(box_qp(), solution) == hitask.QpStatus.solved
    np.testing.assert_allclose(solution.x, [1.0, 0.0], atol=1e-12)
    # Multiplier convention: H x + g + C'y + z = 0.
    problem = box_qp()
    residual = problem.H @ solution.x + problem.g + problem.C.T @ solution.row_multipliers
    np.testing.assert_allclose(residual + solution.bound_multipliers, 0.0, atol=1e-12)
    assert solution.active.count() == 2  # the row and x2's lower bound
    np.testing.assert_allclose(solution.bound_multipliers, [0.0, -0.5], atol=1e-12)
    warm = backend.solve(problem, warm_start=solution.active)
    np.testing.assert_array_equal(warm.x, solution.x)
    assert warm.iterations <= solution.iterations


def slack_level_qp():
    # The paper's joint-task level: w = [qd (2); s (2)], H = diag(rho, rho, 1, 1), rows
    # qd_j - s_j = sd_j (equalities on one joint each), |qd| <= 0.3. Its slacks are the kind the
    # in-house solver eliminates.
    problem = hitask.QpProblem(4, 2)
    problem.H = np.diag([0.01, 0.01, 1.0, 1.0])
    problem.g = np.zeros(4)
    problem.C = np.array([[1.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, -1.0]])
    problem.lbC = problem.ubC = np.array([0.5, -0.1])
    problem.lb = np.array([-0.3, -0.3, -np.inf, -np.inf])
    problem.ub = np.array([0.3, 0.3, np.inf, np.inf])
    return problem


def test_active_set_settings_reach_the_solver():
    settings = hitask.ActiveSetSettings()
    assert settings.eliminate_equality_slacks is True
    settings.eliminate_equality_slacks = False
    whole = hitask.ActiveSetSolver(settings)
    assert whole.settings.eliminate_equality_slacks is False
    reduced = hitask.ActiveSetSolver()
    results = []
    for solver in (whole, reduced):
        solver.setup(4, 2)
        solution = solver.solve(slack_level_qp())
        assert solution.status == hitask.QpStatus.solved
        results.append(solution.x)
    # The same minimizer: qd_1 at its bound 0.3 (target 0.5), qd_2 = -0.1 / 1.01.
    np.testing.assert_allclose(results[0], results[1], atol=1e-12)
    np.testing.assert_allclose(results[0][:2], [0.3, -0.1 / 1.01], atol=1e-12)
    bad = hitask.ActiveSetSettings()
    bad.proximal_weight = 0.0
    with pytest.raises(ValueError, match="proximal_weight"):
        hitask.ActiveSetSolver(bad)
    assert hitask.ActiveSetSettings().equilibration_passes == 20
    bad = hitask.ActiveSetSettings()
    bad.equilibration_passes = -1
    with pytest.raises(ValueError, match="equilibration_passes"):
        hitask.ActiveSetSolver(bad)


@pytest.mark.parametrize("name", [n for n, available in hitask.backends() if available])
def test_every_backend_runs_through_the_binding(name):
    backend = hitask.make_backend(name)
    backend.setup(2, 1)
    solution = backend.solve(box_qp())
    assert solution.dims == hitask.QpDims(2, 1)
    assert np.isfinite(solution.x).all()
    if solution.status.usable:
        # Interior-point and NLopt backends stop within their tolerances, not at the vertex.
        assert abs(box_qp().objective(solution.x) - box_qp().objective(np.array([1.0, 0.0]))) < 1e-4
        assert solution.x.sum() <= 1.0 + 1e-6 and (solution.x >= -1e-9).all()


def test_solve_rejects_a_problem_beyond_the_capacity():
    backend = hitask.make_backend("active_set")
    backend.setup(1, 0)
    with pytest.raises(ValueError, match="capacity"):
        backend.solve(box_qp())


def test_problem_setters_check_shapes():
    problem = hitask.QpProblem(2, 1)
    with pytest.raises(ValueError, match="H: expected 2 x 2, got 3 x 3"):
        problem.H = np.eye(3)


def test_robot_kinematics_agree_with_a_finite_difference(lbr4):
    assert lbr4.dof == 7 and len(lbr4.joint_names) == 7
    assert lbr4.limits.position_max.shape == (7,)
    p, R = lbr4.forward_kinematics(START)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    J = lbr4.jacobian(START)
    assert J.shape == (6, 7)
    h = 1e-6
    for j in range(7):
        dq = np.zeros(7)
        dq[j] = h
        p_plus, _ = lbr4.forward_kinematics(START + dq)
        np.testing.assert_allclose((p_plus - p) / h, J[:3, j], atol=1e-5)


def test_bad_configuration_and_unknown_robot_raise_value_error(lbr4):
    with pytest.raises(ValueError, match="expected 7 entries, got 3"):
        lbr4.jacobian(np.zeros(3))
    with pytest.raises(ValueError, match="no_such_robot"):
        hitask.load_robot("no_such_robot")


def test_a_massless_moving_link_loads_with_a_warning(root, lbr4):
    assert lbr4.load_warnings == []
    urdf = (root / "tests" / "data" / "slider.urdf").read_text()
    urdf = urdf.replace('<mass value="0.5"/>', '<mass value="0"/>')
    robot = hitask.KdlRobot.from_urdf_string(urdf, source="slider.urdf")
    assert len(robot.load_warnings) == 1
    assert "joint 'wrist' moves link 'hand' with zero mass" in robot.load_warnings[0]


def test_conflict_attribution_names_what_holds_a_task_back(lbr4):
    # The tool asked to go 0.3 m up while its height is frozen by the task above: the
    # higher task takes the whole share, and the shares sum to one.
    hold = hitask.CartesianPoseTask("hold_height")
    hold.set_subspace(np.eye(6)[2:3])
    up = hitask.CartesianPoseTask("go_up")
    up.set_subspace(np.eye(6)[:3])
    q = np.radians([45, -50, 0, 60, 0, -70, 0])
    p, _ = lbr4.forward_kinematics(q)
    hold.set_target(p[2:3])
    up.set_target(p + np.array([0.0, 0.0, 0.3]))
    options = hitask.ResolverOptions()
    options.diagnose_conflicts = True
    resolver = hitask.Resolver(lbr4, 200.0 * np.eye(7), [hold, up], "active_set", options)
    qd, report = resolver.resolve(q, q, np.zeros(7))
    assert report.outcome == hitask.ResolveOutcome.ok
    conflict = report.levels[1].conflicts[0]
    assert conflict.unmet
    assert abs(conflict.total_share() - 1.0) < 1e-9
    top = max(conflict.blockers, key=lambda b: b.share)
    assert top.kind == hitask.BlockerKind.higher_task
    assert resolver.blocker_name(top) == "hold_height"
    assert top.share > 0.99
    assert not report.levels[0].conflicts[0].unmet


def test_split_blocks_solves_independent_arms_as_the_whole_level():
    # Two joint tasks at one level of dual_lbr4, one per arm: the level's QP is two blocks, and
    # solved block by block it gives the command of the level solved whole.
    dual = hitask.KdlRobot.builtin("dual_lbr4")
    q = np.concatenate([np.radians([45, -50, 0, 60, 0, -70, 0])] * 2)

    def stack():
        left = hitask.JointPositionTask("left", 14)
        left.set_subspace(np.eye(14)[:7])
        left.set_target(np.zeros(7))
        right = hitask.JointPositionTask("right", 14)
        right.set_subspace(np.eye(14)[7:])
        right.set_target(np.full(7, 0.2))
        return [[left, right]]

    options = hitask.ResolverOptions()
    assert not options.split_blocks
    commands = []
    for split in (False, True):
        options.split_blocks = split
        tasks = stack()
        resolver = hitask.Resolver(dual, 200.0 * np.eye(14), tasks, "active_set", options)
        qd, report = resolver.resolve(q, q, np.zeros(14))
        assert report.outcome == hitask.ResolveOutcome.ok
        commands.append(qd)
    assert np.max(np.abs(commands[0] - commands[1])) < 1e-10
    assert np.max(np.abs(commands[0])) > 1e-3  # the tasks move the arms
