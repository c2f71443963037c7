# Copyright (c) hitask contributors. BSD-3-Clause.
# Shared fixtures: the repository root, the scenario files and the CLI binary of the same build
# (ctest sets HITASK_CLI; the module itself comes from PYTHONPATH).
import os
import pathlib

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture
def root():
    return ROOT


@pytest.fixture
def table2():
    return str(ROOT / "scenarios" / "table2_point_to_point.yaml")


@pytest.fixture
def cli():
    path = os.environ.get("HITASK_CLI")
    if not path:
        pytest.skip("HITASK_CLI (the hitask binary of this build) is not set")
    return path


@pytest.fixture
def lbr4():
    import hitask

    return hitask.load_robot("lbr4")


# Start pose of the Table II scenario: tool away from singularities and joint limits.
START = np.deg2rad([45.0, -50.0, 0.0, 60.0, 0.0, -70.0, 0.0])
