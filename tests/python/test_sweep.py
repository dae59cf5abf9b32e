"""sweep(): the numbers of the command's runs.csv, and the GIL released while it runs."""
import threading
import time

import numpy as np
import pytest

import nhtrack
from conftest import read_csv_columns, run_cli

STRINGS = ("status", "outcome", "warnings", "message")


def test_sweep_columns_equal_the_cli_runs_csv(cli, tmp_path):
    # a uniform mass down to -5 kg: some runs are rejected as bad input (empty metrics)
    vary = {"robot.mass_kg": "uniform(-5, 20)", "velocity_controller.k1_per_s": "grid(2, 4)"}
    args = ["sweep", "circle", "--set", "duration_s=2", "--runs", "12", "--seed", "3"]
    for k, v in vary.items():
        args += ["--vary", f"{k}={v}"]
    p = run_cli(cli, args + ["--out", str(tmp_path / "s"), "--threads", "2"], tmp_path, check=False)
    assert p.returncode == 2, p.stderr  # the rejected runs
    want = read_csv_columns(tmp_path / "s" / "runs.csv")
    got = nhtrack.sweep("circle", runs=12, seed=3, vary=vary, set={"duration_s": 2}, threads=1)
    assert list(got) == list(want)
    assert 0 < np.sum(got["status"] == "invalid_input") < 12
    assert np.sum(got["status"] == "ok") > 0
    for k, text in want.items():
        a = got[k]
        assert len(a) == 12, k
        if k in STRINGS:
            assert a.tolist() == text, k
        elif k in ("run", "seed"):
            assert a.dtype == (np.int64 if k == "run" else np.uint64)
            assert a.tolist() == [int(x) for x in text], k
        else:
            assert a.dtype == np.float64
            np.testing.assert_array_equal(a, [float(x) if x else np.nan for x in text], err_msg=k)


def test_sweep_grid_defaults_runs_and_warns_about_rel_without_percent():
    cols = nhtrack.sweep("circle", vary={"velocity_controller.k1_per_s": "grid(2, 3, 4)"},
                         set={"duration_s": 1})
    assert cols["velocity_controller.k1_per_s"].tolist() == [2.0, 3.0, 4.0]
    with pytest.warns(UserWarning, match=r"did you mean rel\(50%\)"):
        nhtrack.sweep("circle", runs=1, seed=1, vary={"robot.mass_kg": "rel(50)"}, set={"duration_s": 1})


def test_sweep_releases_the_gil():
    count = [0]
    stop = threading.Event()

    def spin():
        while not stop.is_set():
            count[0] += 1

    th = threading.Thread(target=spin)
    th.start()
    try:
        # the spinner's rate while the main thread only sleeps (the GIL is free)
        c0, t0 = count[0], time.perf_counter()
        time.sleep(0.3)
        free_rate = (count[0] - c0) / (time.perf_counter() - t0)
        base = nhtrack.load("parallel")  # not timed below
        c0, t0 = count[0], time.perf_counter()
        nhtrack.sweep(base, runs=80, seed=1, vary={"robot.mass_kg": "rel(20%)"}, threads=1)
        elapsed = time.perf_counter() - t0
        during = count[0] - c0
    finally:
        stop.set()
        th.join()
    assert elapsed > 0.1, f"the sweep took only {elapsed:.3f} s: too short to tell"
    # holding the GIL, the sweep would leave the spinner at most a few 5 ms switch intervals
    ratio = during / (free_rate * elapsed)
    print(f"spinner ran at {ratio:.2f} of its free rate during a {elapsed:.2f} s sweep")
    assert ratio > 0.2, f"the spinner ran at only {ratio:.3f} of its free rate during the sweep"


def test_sweep_refuses_more_runs_than_one_process_keeps():
    # 1e9 rows would take the host's memory: rejected before anything runs, naming --runs
    t0 = time.perf_counter()
    with pytest.raises(nhtrack.InvalidInput, match=r"--runs: 1000000000: .*at most 2000000 runs"):
        nhtrack.sweep("circle", runs=10**9, seed=1, vary={"robot.mass_kg": "rel(10%)"})
    assert time.perf_counter() - t0 < 5


def test_sweep_is_a_dataframe_when_pandas_imports(monkeypatch):
    pd = pytest.importorskip("pandas")
    kw = dict(vary={"velocity_controller.k1_per_s": "grid(2, 3)"}, set={"duration_s": 0.5})
    df = nhtrack.sweep("circle", **kw)
    assert isinstance(df, pd.DataFrame)
    assert df["velocity_controller.k1_per_s"].tolist() == [2.0, 3.0]
    assert df["seed"].dtype == np.uint64 and df["run"].tolist() == [0, 1]
    # without pandas: the dict of arrays, with the same numbers
    monkeypatch.setitem(__import__("sys").modules, "pandas", None)
    d = nhtrack.sweep("circle", **kw)
    assert isinstance(d, dict) and list(d) == list(df.columns)
    for k in d:
        np.testing.assert_array_equal(d[k], df[k].to_numpy(), err_msg=k)


def test_the_namespace_exports_no_typing_names():
    for name in ("Any", "Dict", "Optional", "Mapping", "Sequence", "Union", "TYPE_CHECKING"):
        assert not hasattr(nhtrack, name), name
