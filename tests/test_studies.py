"""Studies: the Wilson interval, sampling designs, and small studies end to end (resumable)."""

from __future__ import annotations

import csv
import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from vrcatch_web import cli, studies


@pytest.mark.parametrize(
    ("successes", "trials", "low", "high"),
    [
        (81, 263, 0.2553, 0.3662),  # Newcombe (1998), Stat. Med. 17:857, table I
        (15, 148, 0.0624, 0.1605),  # ibid.
        (0, 10, 0.0, 0.2775),  # upper bound z^2 / (n + z^2)
        (10, 10, 0.7225, 1.0),
        (5, 10, 0.2366, 0.7634),
    ],
)
def test_wilson_interval_known_values(successes, trials, low, high) -> None:
    lo, hi = studies.wilson_interval(successes, trials)
    assert lo == pytest.approx(low, abs=5e-5) and hi == pytest.approx(high, abs=5e-5)


def _closed_form_wilson(k: int, n: int, z: float) -> tuple[float, float]:
    """The Wilson interval written out (the formula studies.py carried before scipy's)."""
    z2, p = z * z, k / n
    denom = 1.0 + z2 / n
    centre = (p + z2 / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


def test_wilson_interval_is_the_closed_form() -> None:
    """scipy's binomtest(k, n).proportion_ci(method="wilson") equals the formula to 1e-12, for
    every k of small n, the studies' sizes (a seed's ~940 reachable throws, 10 seeds pooled) and
    other confidence levels."""
    cases = [(k, n) for n in range(1, 21) for k in range(n + 1)]
    cases += [(k, n) for n in (940, 9400) for k in (0, 1, n // 10, n // 2, 9 * n // 10, n - 1, n)]
    for z in (studies.Z95, 1.0, 2.5758293035489004):
        for k, n in cases:
            got = studies.wilson_interval(k, n, z)
            want = _closed_form_wilson(k, n, z)
            assert got == pytest.approx(want, abs=1e-12, rel=0), (k, n, z)


def test_wilson_interval_edges_and_bad_counts() -> None:
    """0 successes: lower bound 0; all successes: upper bound 1; 0 trials: (nan, nan)."""
    assert studies.wilson_interval(0, 7)[0] == 0.0 and studies.wilson_interval(7, 7)[1] == 1.0
    assert all(math.isnan(x) for x in studies.wilson_interval(0, 0))
    for args in ((11, 10), (-1, 10), (1.5, 10), (True, 10)):
        with pytest.raises(ValueError, match="successes"):
            studies.wilson_interval(*args)
    with pytest.raises(ValueError, match="confidence_z"):
        studies.wilson_interval(3, 10, 0.0)


def test_designs_fill_the_box() -> None:
    rng = np.random.default_rng(0)
    lhs = studies.lhs_unit(20, 3, rng)
    # one point in each of the 20 strata of every axis
    for axis in range(3):
        np.testing.assert_array_equal(np.sort(np.floor(lhs[:, axis] * 20)), np.arange(20))
    np.testing.assert_array_equal(
        studies.lhs_unit(20, 3, np.random.default_rng(0)), lhs
    )  # drawn from the generator alone
    sobol = studies.sobol_unit(16, 3, seed=1)
    assert sobol.shape == (16, 3) and np.all((sobol >= 0) & (sobol < 1))
    np.testing.assert_array_equal(sobol, studies.sobol_unit(16, 3, seed=1))
    # a (0, m, 3)-net in base 2: 16 points, one in each sixteenth of every axis, and one in each
    # of the 16 boxes of 1/4 x 1/4 (any two axes)
    for axis in range(3):
        np.testing.assert_array_equal(np.sort(np.floor(sobol[:, axis] * 16)), np.arange(16))
    cells = np.floor(sobol[:, 0] * 4) * 4 + np.floor(sobol[:, 1] * 4)
    np.testing.assert_array_equal(np.sort(cells), np.arange(16))
    # n not a power of two: the first n points of the same sequence
    np.testing.assert_array_equal(studies.sobol_unit(10, 3, seed=1), sobol[:10])
    assert not np.array_equal(studies.sobol_unit(16, 3, seed=2), sobol)
    # nearest recorded throw, each used once
    low, high = np.zeros(3), np.ones(3) * 2
    pool = np.array([[0.1, 0.1, 0.1], [1.9, 1.9, 1.9], [1.0, 1.0, 1.0], [0.2, 0.2, 0.2]])
    design = np.array([[0.0, 0.0, 0.0], [0.01, 0.01, 0.01], [0.99, 0.99, 0.99]])
    idx = studies.select_equally_distributed(pool, design, low, high)
    np.testing.assert_array_equal(idx, [0, 3, 1])
    with pytest.raises(ValueError, match="recorded catches"):
        studies.select_equally_distributed(pool[:2], design, low, high)


def test_unknown_study_and_option(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="unknown study"):
        studies.run_study("nope", tmp_path)
    with pytest.raises(ValueError, match="unknown option"):
        studies.run_study("min-demos", tmp_path, options={"bogus": 1})
    with pytest.raises(ValueError, match="unknown option"):  # a folder it would have made
        studies.run_study("min-demos", tmp_path / "new", options={"bogus": 1})
    assert not (tmp_path / "new").exists()  # (it was left behind, with its lock)
    with pytest.raises(ValueError, match="jobs"):
        studies.run_study("min-demos", tmp_path, jobs=0)
    with pytest.raises(ValueError, match="unknown backend 'spark'"):
        studies.run_study("min-demos", tmp_path, backend="spark")
    with pytest.raises(ValueError, match="scheduler is for the dask and ray"):
        studies.run_study("min-demos", tmp_path, backend="loky", scheduler="tcp://x:8786")
    with pytest.raises(ValueError, match="needs scheduler"):
        studies.run_study("min-demos", tmp_path, seeds=1, options=TINY, backend="dask")
    assert not (tmp_path / "points").exists()  # refused before any point ran


def test_ray_backend_without_ray_names_the_package(tmp_path: Path) -> None:
    try:
        import ray  # noqa: F401
    except ImportError:
        pass
    else:
        pytest.skip("ray is installed")
    with pytest.raises(ValueError, match="needs the ray package"):
        studies.run_study("min-demos", tmp_path, seeds=1, options=TINY, backend="ray")


#: a tiny min-demos grid: 2 values x 2 seeds, 100 training evaluations, 100 Experiment-2 throws
TINY = {"ns": [5, 10], "throws": 100, "train_evaluations": 100}


def _point_files(out: Path) -> dict[str, dict]:
    """Every stored point of ``out`` without its timings (which differ from run to run)."""
    stored = {}
    for path in sorted((out / "points").glob("*.json")):
        data = json.loads(path.read_text())
        data.pop("seconds")
        data["result"].pop("seconds")
        data.pop("sha256")  # of the result with its timing
        stored[path.name] = data
    return stored


def test_a_worker_runs_torch_on_one_thread_without_importing_it() -> None:
    """The worker set-up: torch (fast-mode training) on one thread, not imported by it."""
    import os
    import subprocess
    import sys

    root = Path(__file__).resolve().parents[1]
    code = (
        "import sys; from vrcatch_web import studies; studies._worker_init()\n"
        "before = 'torch' in sys.modules\n"
        "import torch\n"
        "print(before, torch.get_num_threads())"
    )
    env = {k: v for k, v in os.environ.items() if k not in studies.WORKER_THREAD_VARIABLES}
    out = subprocess.run(
        [sys.executable, "-c", code],
        cwd=root,
        env={**env, "PYTHONPATH": str(root)},
        capture_output=True,
        text=True,
        timeout=300,
        check=True,
    )
    assert out.stdout.split() == ["False", "1"]


def test_joblib_loky_gives_the_pool_runners_points_stops_and_resumes(tmp_path: Path) -> None:
    """The runner before joblib (backend "pool") and joblib/loky, 2 processes each, write the
    same JSON for every point; Stop after the first point keeps that point alone and a rerun
    computes only the others."""
    pool = studies.run_study("min-demos", tmp_path / "pool", seeds=2, jobs=2, options=TINY,
                             backend="pool")  # fmt: skip
    assert (pool.computed, pool.reused) == (4, 0)

    seen: list[tuple[int, int, object]] = []

    def on_progress(done: int, total: int, point: object) -> None:
        seen.append((done, total, point))

    with pytest.raises(InterruptedError, match="1 points kept"):
        studies.run_study("min-demos", tmp_path / "loky", seeds=2, jobs=2, options=TINY,
                          on_progress=on_progress, should_stop=lambda: len(seen) > 1)  # fmt: skip
    assert [(d, t) for d, t, _ in seen] == [(0, 4), (1, 4)] and seen[1][2] is not None
    assert len(_point_files(tmp_path / "loky")) == 1
    loky = studies.run_study("min-demos", tmp_path / "loky", seeds=2, jobs=2, options=TINY,
                             backend="loky")  # fmt: skip
    assert (loky.computed, loky.reused) == (3, 1)

    expected = _point_files(tmp_path / "pool")
    assert len(expected) == 4 and _point_files(tmp_path / "loky") == expected
    assert loky.summary["rows"] == pool.summary["rows"]


@pytest.mark.slow
def test_dask_backend_on_a_local_cluster(tmp_path: Path) -> None:
    """The path to a cluster: the points go to the two worker processes of a dask LocalCluster
    through its scheduler's address, and come back as the points of a run here."""
    distributed = pytest.importorskip("distributed")

    options = {"ns": [5], "throws": 100, "train_evaluations": 100}
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        done: list[int] = []
        dask = studies.run_study("min-demos", tmp_path / "dask", seeds=2, options=options,
                                 backend="dask", scheduler=cluster.scheduler_address,
                                 on_progress=lambda d, t, p: done.append(d))  # fmt: skip
        with distributed.Client(cluster.scheduler_address) as client:
            # the workers ran the points: the study code is imported there
            ran = client.run(lambda: __import__("sys").modules["vrcatch_web"].__file__)
    assert (dask.computed, dask.reused) == (2, 0) and done == [0, 1, 2]
    assert len(ran) == 2 and set(ran.values()) == {
        studies.__file__.replace("studies.py", "__init__.py")
    }
    studies.run_study("min-demos", tmp_path / "here", seeds=2, jobs=1, options=options)
    assert _point_files(tmp_path / "dask") == _point_files(tmp_path / "here")


def test_studies_train_on_the_scaling_reproduce_uses() -> None:
    """3 inputs: learning.domains_for (the trajectory box, as reproduce and the Train tab);
    6 inputs: the study's start box beside the velocity box, outputs on the torus cube."""
    from vrcatch_web import learning, world

    scenario = world.DEFAULT_SCENARIO
    catches = studies.simulated_catches(12, seed=3, scenario=scenario)
    model = studies._train(catches.velocity, catches.tcp, 0, scenario, max_iterations=5)
    expected = learning.domains_for(learning.Dataset.from_arrays(catches.velocity, catches.tcp))
    assert model.scaling.output_domain == "trajectories"
    np.testing.assert_array_equal(model.scaling.output_low, expected.output_low)
    np.testing.assert_array_equal(model.scaling.output_high, expected.output_high)
    np.testing.assert_array_equal(model.scaling.input_low, scenario.velocity_min)

    cube = studies._train(
        catches.velocity, catches.tcp, 0, scenario, max_iterations=5, output_domain="torus"
    )
    assert cube.scaling.output_domain == "torus"
    assert cube.scaling.output_low[2] < model.scaling.output_low[2]

    radius = studies._scenario_from({"detection_radius": 0.1})  # the sphere study's scenario
    wide = studies._train(catches.velocity, catches.tcp, 0, radius, max_iterations=5)
    assert np.all(wide.scaling.output_low <= model.scaling.output_low)
    assert wide.scaling.output_low[2] < model.scaling.output_low[2]  # margin = radius + slack

    box = studies.START_BOX
    varied = studies.simulated_catches(12, seed=3, scenario=scenario, start_box=box)
    inputs = np.hstack([varied.start, varied.velocity])
    six = studies._train(inputs, varied.tcp, 0, scenario, start_box=box, max_iterations=5)
    np.testing.assert_array_equal(six.scaling.input_low[:3], box[0])
    np.testing.assert_array_equal(six.scaling.input_high[:3], box[1])
    assert six.scaling.output_domain == "torus"
    assert studies.TRAIN_EVALUATIONS == learning.FAST_MAX_EVALUATIONS  # reproduce's budget
    np.testing.assert_allclose(
        np.ptp([six.scaling.output_low, six.scaling.output_high], 0), 2.262, atol=1e-3
    )


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open() as fh:
        return list(csv.DictReader(fh))


def test_min_demos_end_to_end_and_resume(tmp_path: Path, capsys) -> None:
    """The CLI on a small grid in 2 processes; a second run reuses every point."""
    argv = ["study", "min-demos", "--seeds", "2", "--jobs", "2", "--out", str(tmp_path),
            "--values", "5,30", "--throws", "200"]  # fmt: skip
    assert cli.main(argv) == 0
    out = capsys.readouterr().out
    assert "4 points computed, 0 reused" in out
    points = sorted((tmp_path / "points").glob("*.json"))
    assert len(points) == 4
    summary = json.loads((tmp_path / "min-demos.json").read_text())
    assert [r["n"] for r in summary["rows"]] == [5, 30]
    for row in summary["rows"]:
        assert row["seeds"] == 2
        assert 0.0 <= row["wilson_low"] <= row["pooled"] <= row["wilson_high"] <= 1.0
        assert row["oracle_coverage"] == 1.0  # the ideal ceiling
        assert row["fraction_of_oracle"] == pytest.approx(row["mean"])
    stored = [json.loads(p.read_text())["result"] for p in points]
    assert {r["output_domain"] for r in stored} == {"trajectories"}
    for row in summary["rows"]:  # the operator's catch ratio has its interval: n catches pooled
        throws = sum(
            json.loads(p.read_text())["result"]["demo_throws"]
            for p in points
            if json.loads(p.read_text())["point"]["params"]["n"] == row["n"]
        )
        want = studies.wilson_interval(2 * row["n"], throws)
        assert (row["demo_wilson_low"], row["demo_wilson_high"]) == pytest.approx(want)
        assert row["demo_wilson_low"] < row["demo_ratio"] < row["demo_wilson_high"]
    for r in stored:
        assert r["throws"] == 200 and r["coverage"] == pytest.approx(
            r["grasps"] / (r["throws"] - r["unreachable"])
        )
    assert [r["n"] for r in _rows(tmp_path / "min-demos.csv")] == ["5", "30"]
    assert (tmp_path / "min-demos.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

    # resume: nothing is recomputed -- a point's stored result is what the summary uses
    mtimes = [p.stat().st_mtime_ns for p in points]
    tampered = json.loads(points[0].read_text())
    key_n = tampered["point"]["params"]["n"]
    tampered["result"]["grasps"] = 0
    tampered["result"]["coverage"] = 0.0
    tampered["sha256"] = studies._result_digest(tampered["result"])  # a result written so
    points[0].write_text(json.dumps(tampered))
    mtimes[0] = points[0].stat().st_mtime_ns
    result = studies.run_study(
        "min-demos", tmp_path, seeds=2, jobs=1, options={"ns": [5, 30], "throws": 200}
    )
    assert (result.computed, result.reused) == (0, 4)
    assert [p.stat().st_mtime_ns for p in points] == mtimes
    row = next(r for r in result.summary["rows"] if r["n"] == key_n)
    assert row["min"] == 0.0
    # the worst seed's interval is its own: no catch of its reachable throws
    reach = tampered["result"]["throws"] - tampered["result"]["unreachable"]
    assert (row["min_wilson_low"], row["min_wilson_high"]) == studies.wilson_interval(0, reach)
    assert row["min_wilson_high"] > 0.0

    # a missing, malformed or changed point is recomputed, and said; a different
    # configuration is a new point
    points[1].unlink()
    points[2].write_text("{ torn")
    changed = json.loads(points[3].read_text())
    changed["result"]["grasps"] = 10**6  # a damaged count once crashed the summary
    points[3].write_text(json.dumps(changed))
    result = studies.run_study(
        "min-demos", tmp_path, seeds=2, jobs=1, options={"ns": [5, 30], "throws": 200}
    )
    assert (result.computed, result.reused) == (3, 1)
    said = {why.split(": ", 1)[0]: why for why in result.not_reused}
    assert sorted(said) == sorted([str(points[2]), str(points[3])])  # each file named
    assert "unreadable" in said[str(points[2])]
    assert "its result is not the one written" in said[str(points[3])]
    assert json.loads(points[3].read_text())["result"]["grasps"] <= 200  # computed again
    result = studies.run_study(
        "min-demos", tmp_path, seeds=1, jobs=1, options={"ns": [5], "throws": 150}
    )
    assert (result.computed, result.reused) == (1, 0)


def test_small_sampling_and_ceiling(tmp_path: Path) -> None:
    result = studies.run_study(
        "sampling",
        tmp_path,
        seeds=1,
        options={
            "sizes": [5, 10],
            "pool": 40,
            "throws": 150,
            "ensemble": 2,
            "batch": 5,
            "candidates": 40,
        },
    )
    rows = result.summary["rows"]
    assert {r["strategy"] for r in rows} == {"random", "sobol", "lhs", "active"}
    active = [r for r in rows if r["strategy"] == "active"]
    # the operator needs at least one throw per catch
    assert all(r["demo_throws"] >= r["n"] for r in active)
    assert (tmp_path / "sampling.png").exists()

    result = studies.run_study(
        "ceiling", tmp_path, seeds=1, options={"n": 30, "throws": 200, "delays": [0.0, 0.4]}
    )
    rows = {(r["series"], r["mode"], r["delay"]): r for r in result.summary["rows"]}
    assert rows[("oracle", "ideal", None)]["mean"] == 1.0
    # the printed table has the learned rows' columns: its header came from the first row
    # alone, the oracle's, and left out learned / oracle and the median arrival
    header, cells = studies.table_rows(result.summary)
    assert {"fraction_of_oracle", "median_arrival"} <= set(header)
    assert all(len(row) == len(header) for row in cells)
    assert rows[("oracle", "realistic", 0.4)]["mean"] < rows[("oracle", "realistic", 0.0)]["mean"]
    learned_ideal = rows[("learned", "ideal", None)]["mean"]
    assert rows[("learned", "realistic", 0.4)]["mean"] <= learned_ideal
    assert rows[("learned", "realistic", 0.0)]["mean"] <= learned_ideal
    # the learned realistic interval counts the catches of reachable throws only (the stored
    # point says how many catches were of throws that never enter the workspace)
    (stored,) = result.points
    point = stored[1]
    reach = int(point["learned_ideal"]["throws"]) - int(point["learned_ideal"]["unreachable"])
    for cell in point["delays"]:
        counts = cell["learned_realistic"]
        reachable = counts["grasps"] - counts["grasps_of_unreachable"]
        row = rows[("learned", "realistic", cell["delay"])]
        want = studies.wilson_interval(reachable, reach)
        assert (row["wilson_low"], row["wilson_high"]) == pytest.approx(want)


def test_studies_tab_runs_a_study_and_shows_it(tmp_path: Path, monkeypatch) -> None:
    """The real viser server: the tab runs a (tiny) study in its thread, then shows plot and table."""
    import viser

    from vrcatch_web.app import studies_tab

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        tab = server.gui.add_tab_group().add_tab("Studies")
        panel = studies_tab.build_studies_tab(server, tab, out_dir=tmp_path)
        panel.study.value = "ceiling"
        assert panel.seeds.value == studies_tab.QUICK_SEEDS
        assert "not run yet" in panel.table.content
        tiny = {"n": 20, "throws": 100, "delays": [0.0]}
        monkeypatch.setitem(studies_tab.QUICK_OPTIONS, "ceiling", tiny)
        panel.seeds.value = 1
        thread = panel.start()
        assert thread is not None and panel.start() is None  # one run at a time
        # the study and the size stay the run's (a toggle showed the other size's folder)
        assert panel.study.disabled and panel.quick.disabled
        thread.join()  # the study's end (pytest-timeout is the backstop)
        assert panel.error is None, panel.error
        assert not panel.study.disabled and not panel.quick.disabled
        assert panel.progress.value == 100.0 and "1 points computed" in panel.status.content
        assert panel.image.image.shape[2] == 3 and panel.image.image.shape[0] > 100
        assert "| series |" in panel.table.content
        assert (tmp_path / "quick" / "ceiling" / "ceiling.png").exists()
    finally:
        server.stop()


def test_the_studies_tab_shows_a_summary_with_nulls_and_names_a_damaged_one(
    tmp_path: Path,
) -> None:
    """A stored point with no reachable throw has null coverage: the tab drew its plot from
    the JSON, whose nulls the plot could not take, and ``serve`` died at start-up."""
    import viser

    from vrcatch_web.app import studies_tab

    folder = tmp_path / "quick" / "min-demos"
    argv = ["study", "min-demos", "--seeds", "1", "--jobs", "1", "--out", str(folder),
            "--values", "5", "--throws", "1"]  # fmt: skip
    assert cli.main(argv) == 0
    assert json.loads((folder / "min-demos.json").read_text())["rows"][0]["mean"] is None
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        tab = server.gui.add_tab_group().add_tab("Studies")
        panel = studies_tab.build_studies_tab(server, tab, out_dir=tmp_path)
        assert panel.show("min-demos") and panel.image.image.shape[0] > 100
        for damaged in ('{"study": "min-demos"}', "[1, 2]"):
            (folder / "min-demos.json").write_text(damaged)
            assert not panel.show("min-demos")
            assert "Cannot read the stored result" in panel.table.content
    finally:
        server.stop()


def test_physics_mujoco_runs_the_points_throws_through_mujoco_too(tmp_path: Path) -> None:
    """``study min-demos --physics mujoco``: each point's Experiment-2 throws also go through
    MuJoCo; the point says so in its parameters (a paper run's points keep their keys), its
    physical catches are counted as the grasps are, and the rows pool them with their Wilson
    interval.  Studies whose points are not the paper's network on Experiment 2 refuse it."""
    pytest.importorskip("mujoco")
    options = {"ns": [10], "throws": 40, "train_evaluations": 100}
    paper = studies.STUDIES["min-demos"].points(1, options)
    assert "physics" not in paper[0].params
    result = studies.run_study(
        "min-demos", tmp_path, seeds=1, options={**options, "physics": "mujoco"}
    )
    [(point, got)] = result.points
    assert point.params["physics"] == "mujoco" and point.key != paper[0].key
    physical = got["physics"]
    assert physical["throws"] == got["throws"] == 40
    assert physical["unreachable"] == got["unreachable"]
    table = physical["paper_model_vs_physical"]
    assert table["both"] + table["sphere_only"] == got["grasps"]
    assert table["both"] + table["physical_only"] == physical["grasps"]
    [row] = result.summary["rows"]
    reach = physical["throws"] - physical["unreachable"]
    assert row["physical"]["pooled"] == pytest.approx(physical["grasps"] / reach)
    assert (
        row["physical"]["wilson_low"] <= row["physical"]["pooled"] <= row["physical"]["wilson_high"]
    )
    header, _ = studies.table_rows(result.summary)
    assert "physical.pooled" in header
    for name, extra in (("ceiling", {}), ("min-demos", {"learners": ["knn"]})):
        with pytest.raises(ValueError, match="physics 'mujoco' is for the studies"):
            studies.STUDIES[name].points(1, {**extra, "physics": "mujoco"})
    with pytest.raises(ValueError, match="physics must be one of"):
        studies.STUDIES["sphere"].points(1, {"physics": "bullet"})


def test_the_interval_counts_the_reachable_throws_caught_when_coverage_passes_100_percent() -> None:
    """A learner can catch throws whose flight the workspace test calls unreachable (the
    detection sphere reaches past the workspace): the paper's coverage passes 100 %, and the
    pooled Wilson interval is then of the reachable throws caught (the 10-seed gp / gp-variance
    grid at N = 200 caught 9,451 throws of 9,392 reachable ones)."""
    caught = np.array([True, True, True, False, True])
    enters = np.array([True, True, True, True, False])
    counts = studies._catch_counts(caught, enters)
    assert counts["grasps_of_unreachable"] == 1 and counts["coverage"] == 1.0
    over = {"grasps": 101, "throws": 110, "unreachable": 10, "coverage": 1.01}
    point = {**over, "grasps_of_unreachable": 3}
    pooled = studies._pooled([point, point])
    assert pooled["pooled"] == pytest.approx(202 / 200)  # the paper's figure, kept
    assert (pooled["wilson_low"], pooled["wilson_high"]) == studies.wilson_interval(196, 200)
    # the table says what the interval is of (the pooled coverage lies above it here)
    assert pooled["interval_proportion"] == pytest.approx(196 / 200)
    header, cells = studies.table_rows({"rows": [{"n": 5, **pooled}]})
    assert cells[0][header.index("interval_proportion")] == "0.980"
    # learner points stored before the field: their misses are the reachable throws missed
    legacy = {**over, "misses": {"edge": 1, "outside": 2, "off_trajectory": 1}}
    assert studies._reachable_grasps(legacy) == 96
    with pytest.raises(ValueError, match="grasps_of_unreachable"):
        studies._pooled([over])
    plain = {"grasps": 90, "throws": 110, "unreachable": 10, "coverage": 0.9}
    assert studies._pooled([plain])["wilson_low"] == studies.wilson_interval(90, 100)[0]


def test_a_point_with_no_reachable_throw_still_summarizes_and_plots(tmp_path: Path) -> None:
    """Its coverage is NaN, stored as null; the summary read it with float() and failed, on
    every rerun, since the point file is kept."""
    argv = ["study", "min-demos", "--seeds", "1", "--jobs", "1", "--out", str(tmp_path),
            "--values", "5", "--throws", "1"]  # fmt: skip
    for _ in ("computed", "reused"):
        assert cli.main(argv) == 0
        (point,) = (tmp_path / "points").glob("*.json")
        stored = json.loads(point.read_text())["result"]
        assert stored["throws"] == stored["unreachable"] == 1 and stored["coverage"] is None
        (row,) = json.loads((tmp_path / "min-demos.json").read_text())["rows"]
        assert row["mean"] is None and row["pooled"] is None and row["wilson_low"] is None
        assert (tmp_path / "min-demos.png").stat().st_size > 0


def test_a_second_run_on_a_folder_being_written_is_refused(tmp_path: Path, capsys) -> None:
    """Two runs on one --out computed the same points and wrote a summary each, one over the
    other's (found by review)."""
    with studies._study_lock(tmp_path):  # a run in another process holds the folder
        argv = ["study", "sphere", "--values", "0.05", "--seeds", "1", "--out", str(tmp_path)]
        assert cli.main(argv) == 2
        assert "another study run is writing this folder" in " ".join(
            capsys.readouterr().err.split()
        )
    assert not (tmp_path / "points").exists()


def test_a_point_made_with_another_scenario_or_operator_is_computed_again(tmp_path: Path) -> None:
    """A point file held its parameters only: after a change of the packaged scenario or of
    the simulated operator, its old result was reused and mixed with new ones."""
    options = {"ns": [5], "throws": 1}
    studies.run_study("min-demos", tmp_path, seeds=1, options=options)
    (path,) = (tmp_path / "points").glob("*.json")
    stored = json.loads(path.read_text())
    assert stored["context"] == studies.point_context()
    other = json.loads(json.dumps(stored))
    other["context"]["operator_params"]["reaction_time"] += 0.1
    path.write_text(json.dumps(other))
    result = studies.run_study("min-demos", tmp_path, seeds=1, options=options)
    assert (result.computed, result.reused) == (1, 0)
    (why,) = result.not_reused
    assert "made with another operator_params.reaction_time" in why
    older = {k: v for k, v in json.loads(path.read_text()).items() if k != "context"}
    path.write_text(json.dumps(older))  # written before the context: read as before
    result = studies.run_study("min-demos", tmp_path, seeds=1, options=options)
    assert (result.computed, result.reused) == (0, 1)


def test_the_summary_is_written_after_the_table_and_the_plot(tmp_path: Path, monkeypatch) -> None:
    """A run that fails (or is killed) before its plot is written leaves the last finished
    run's summary: the summary came first, so it stood beside the older table and plot."""
    argv = ["study", "min-demos", "--seeds", "1", "--jobs", "1", "--out", str(tmp_path),
            "--values", "5", "--throws", "1"]  # fmt: skip
    assert cli.main(argv) == 0
    summary = tmp_path / "min-demos.json"
    first = summary.read_bytes()

    def no_plot(plotted, path) -> None:
        raise OSError("disk full")

    study = dataclasses.replace(studies.STUDIES["min-demos"], plot=no_plot)
    monkeypatch.setitem(studies.STUDIES, "min-demos", study)
    with pytest.raises(OSError, match="disk full"):
        studies.run_study("min-demos", tmp_path, seeds=2, options={"ns": [5], "throws": 1})
    assert summary.read_bytes() == first  # one seed, as the finished run wrote it
    assert json.loads(first)["seeds"] == 1


def test_ctrl_c_stops_a_study_saying_which_points_are_kept(tmp_path: Path) -> None:
    """It ended in a KeyboardInterrupt traceback (the points were kept all the same)."""
    import signal
    import subprocess
    import sys

    from helpers import terminal_sigint, wait_for

    out = tmp_path / "run"
    argv = [sys.executable, "-m", "vrcatch_web.cli", "study", "min-demos", "--seeds", "3",
            "--jobs", "1", "--values", "5,10,20,30", "--throws", "300", "--out", str(out)]  # fmt: skip
    proc = subprocess.Popen(
        argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        preexec_fn=terminal_sigint,
    )  # fmt: skip
    try:
        wait_for(lambda: any((out / "points").glob("*.json")), what="a finished point")
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    kept = len(list((out / "points").glob("*.json")))
    assert proc.returncode == 130 and "Traceback" not in err, err
    assert kept < 12  # stopped before the end
    assert f"stopped (Ctrl-C): {kept} point(s) kept in" in " ".join(err.split())
