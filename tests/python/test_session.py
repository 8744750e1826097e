# Covers: python/seabed_module.cc
# The Python module against the CLI it wraps: the same run gives the same
# metrics and, bit for bit, the same time series as `seabed run`; errors are
# the loader's; live parameters, pushes, threads and sweeps behave as on the
# server and the command line.
import csv
import math
import subprocess
import threading

import numpy as np
import pytest

import seabed

# Metrics that measure the machine, not the run.
WALL_CLOCK = {"wall_time_s", "real_time_factor"}


def without_wall_clock(metrics):
    return {k: v for k, v in metrics.items() if k not in WALL_CLOCK}


def test_a_python_session_runs_pick_as_seabed_run_does(root, seabed_binary, tmp_path):
    scenario = root / "assets/scenarios/pick.json"
    subprocess.run([seabed_binary, "run", str(scenario), "--out", str(tmp_path / "cli")], check=True,
                   capture_output=True)
    session = seabed.Session(scenario)
    metrics = session.run()
    import json
    cli = json.loads((tmp_path / "cli/metrics.json").read_text())
    assert without_wall_clock(metrics) == without_wall_clock(cli)

    series = session.timeseries()
    with open(tmp_path / "cli/timeseries.csv", newline="") as f:
        rows = list(csv.reader(f))
    header, rows = rows[0], rows[1:]
    assert list(series.keys()) == header
    assert len(rows) == len(series["t_s"]) == session.periods
    for c, name in enumerate(header):
        column = series[name]
        if column.dtype.kind == "U":
            assert [r[c] for r in rows] == list(column), name
        else:
            # The CSV holds the shortest text that reads back to the same double.
            cli_values = np.array([float(r[c]) for r in rows])
            assert np.array_equal(cli_values, column), name


def test_a_bad_override_raises_input_error_naming_the_field(root):
    with pytest.raises(seabed.InputError) as error:
        seabed.Session(root / "assets/scenarios/pick.json", set={"physics.substeps": 100})
    assert error.value.field == "/physics/substeps"
    assert "expected an integer in [1, 64]" in error.value.problem
    assert error.value.file.endswith("pick.json")
    assert isinstance(error.value, ValueError)


MINIMAL = {"name": "minimal", "duration_s": 2,
           "trajectory": {"start_q_deg": [0, 30, 60, 90], "waypoints": [{"q_deg": [0, 40, 60, 80]}]}}


def test_a_dict_scenario_goes_through_the_same_checks():
    with pytest.raises(seabed.InputError) as error:
        seabed.validate({**MINIMAL, "duraton_s": 1})
    assert error.value.field == "/duraton_s"
    checked = seabed.validate(MINIMAL, set={"duration_s": 0.5})
    assert checked["name"] == "minimal"
    assert checked["duration_s"] == 0.5
    s = seabed.Session(MINIMAL, set=["duration_s=0.1"])
    assert s.step(1000) == 100


def test_steps_count_periods_and_stop_at_the_end(root):
    s = seabed.Session(root / "tests/data/scenarios/pick_short.json", set={"duration_s": 0.25})
    assert s.step() == 1
    assert s.step(99) == 99
    assert s.periods == 100
    assert math.isclose(s.time_s, 100 * s.control_period_s, rel_tol=1e-12)
    assert s.step(1000) == 150  # 250 periods in all
    assert s.over
    assert s.step(10) == 0
    assert s.metrics()["incomplete"] is False
    with pytest.raises(ValueError):
        s.step(0)


def test_live_parameters_apply_as_the_server_applies_them(root):
    s = seabed.Session(root / "assets/scenarios/table_contact.json")
    s.step(10)
    applied = s.set({"control.contact_threshold_N": 12.5, "control.gains.k_q_Nm_per_rad": 50})
    assert applied["control.contact_threshold_N"] == 12.5
    assert applied["control.gains.k_q_Nm_per_rad"] == [50, 50, 50, 50]
    assert "control.contact_threshold_N=12.5" in s.overrides
    # A bad value changes nothing.
    with pytest.raises(seabed.InputError):
        s.set({"control.contact_threshold_N": -3})
    assert "control.contact_threshold_N=12.5" in s.overrides
    # A path that restarts the run on the server needs a new Session here.
    with pytest.raises(ValueError, match="needs a new Session"):
        s.set({"model_errors.gravity_scale": 1.2})
    s.run()
    assert s.metrics()["incomplete"] is False


def test_a_push_shows_in_the_external_force_estimate(root):
    # Contact mode off so that nothing reacts; a 15 N push down on the tool
    # point while the arm holds its last pose: the estimate follows it (the
    # observer's estimate against the force the plant applies), and a push
    # elsewhere moves the joint-space estimate.
    s = seabed.Session(MINIMAL, set={"control.contact_mode": False, "duration_s": 6,
                                     "control.controller": "extended"})
    s.step(3000)
    before = s.state()["f_ext_hat_N"].copy()
    s.push_tool([0.0, 0.0, -15.0])
    s.step(1000)
    after = s.state()
    assert after["f_ext_valid"]
    change = after["f_ext_hat_N"] - before
    assert np.linalg.norm(change - [0.0, 0.0, -15.0]) < 15.0 * 0.3, change
    s.clear_push()
    s.step(1000)
    assert np.linalg.norm(s.state()["f_ext_hat_N"] - before) < 15.0 * 0.3
    tau_before = s.state()["tau_ext_hat_Nm"].copy()
    s.push("link3", [0.0, 0.0, -15.0])  # at the elbow: about 0.3 m of lever on joint 2
    s.step(1000)
    assert np.linalg.norm(s.state()["tau_ext_hat_Nm"] - tau_before) > 1.0


def test_two_threads_run_sessions_in_parallel_with_the_results_of_one(root):
    scenario = root / "tests/data/scenarios/pick_short.json"
    alone = without_wall_clock(seabed.Session(scenario).run())
    results = [None, None]

    def run(k):
        results[k] = without_wall_clock(seabed.Session(scenario).run())

    threads = [threading.Thread(target=run, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results[0] == alone
    assert results[1] == alone


def test_a_sweep_returns_the_rows_of_its_csv(root, tmp_path):
    code, rows = seabed.sweep(root / "tests/data/sweeps/grid4.json", jobs=2, out=tmp_path / "s")
    assert code == 0
    assert [r["run"] for r in rows] == [0, 1, 2, 3]
    assert [r["control.controller"] for r in rows] == ["basic", "extended", "basic", "extended"]
    assert all(r["verdict"] == "pass" for r in rows)
    assert isinstance(rows[0]["joint_error_rms_norm_rad"], float)


def test_help_says_what_each_call_does_with_units():
    text = seabed.Session.__doc__ + seabed.Session.state.__doc__ + seabed.Session.push.__doc__
    for phrase in ["InputError", "q_rad", "[N, world frame]", "[Nm]"]:
        assert phrase in text


def test_the_example_scripts_run(root, tmp_path):
    import os
    import sys
    env = dict(os.environ)
    out = subprocess.run([sys.executable, str(root / "examples/python/live_params.py")], env=env,
                         capture_output=True, text=True, check=True).stdout
    assert "contact threshold 8 N" in out and "verdict" in out
    sweep = tmp_path / "window.json"
    sweep.write_text('{"scenario": "%s", "overrides": {"control.controller": "extended"},'
                     ' "grid": {"control.contact_threshold_N": [5, 15]}}' % (root / "assets/scenarios/hand_clamp.json"))
    out = subprocess.run([sys.executable, str(root / "examples/python/threshold_window.py"), "--sweep", str(sweep),
                          "--out", str(tmp_path / "o"), "--plot", str(tmp_path / "w.png")], env=env,
                         capture_output=True, text=True).stdout
    assert "threshold [N]" in out
    assert len([line for line in out.splitlines() if line.strip().startswith(("5 ", "15 "))]) == 2, out
