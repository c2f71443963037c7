# Copyright (c) hitask contributors. BSD-3-Clause.
# run_scenario against `hitask run` on the same file.
import csv
import subprocess

import numpy as np

import hitask


def test_run_scenario_matches_the_cli_run_csv(table2, cli, tmp_path):
    result = hitask.run_scenario(table2, duration=1.0)
    subprocess.run([cli, "run", table2, "--duration", "1.0", "--out", str(tmp_path)],
                   check=True, capture_output=True)
    with open(tmp_path / "run.csv", newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    assert header == list(result.columns)
    assert len(body) == len(result) == 500
    q_v_columns = [c for c in header if c.startswith("q_v_")]
    assert len(q_v_columns) == 7
    for name in q_v_columns:
        k = header.index(name)
        # run.csv holds 10 significant digits (%.10g): equal text means equal up to that rounding.
        written = [row[k] for row in body]
        ours = ["%.10g" % v for v in result[name]]
        assert written == ours, name
    # The run moved: a comparison of constant columns would prove nothing.
    assert np.ptp(result["q_v_1"]) > 1e-3


def test_scenario_result_columns_and_summary(table2):
    result = hitask.run_scenario(table2, duration=0.2, rho=0.02)
    assert result.rho == 0.02
    table = result.table()
    assert table.shape == (len(result), len(result.columns))
    np.testing.assert_array_equal(table[:, result.columns.index("q_v_3")], result["q_v_3"])
    assert "contact_force" in result.summary
    assert result.cycle_ns.shape == (len(result),)
