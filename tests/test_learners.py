"""The learners side by side (vrcatch_web.learners, issue 19): each recovers a smooth known
function, the GP's kernel is its marginal-likelihood optimum, files round-trip and bad ones are
refused by name, and any learner's model drives NetworkPolicy."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from vrcatch_web import experiments, learners, learning, world

V_LOW, V_HIGH = np.array([-5.0, -0.8, 1.0]), np.array([-3.5, 0.8, 3.0])
#: RMS tcp error (metres) on 500 held-out throws after learning from 40 synthetic catches
#: (learning.synthetic_catches: a smooth map with 0.16 x 0.84 x 1.25 m of range).  Measured at
#: 50 catches: paper 0.011, wide 0.012, two-layer 0.007, ensemble 0.012, gp 0.002, knn 0.115.
RECOVERY_RMS = {
    "paper": 0.03,
    "wide": 0.03,
    "two-layer": 0.03,
    "ensemble": 0.03,
    "gp": 0.01,
    "knn": 0.25,
}


@pytest.fixture(scope="module")
def smooth() -> tuple[learning.Dataset, learning.Split, learning.Scaling]:
    v, tcp = learning.synthetic_catches(540, np.random.default_rng(3), V_LOW, V_HIGH)
    dataset = learning.Dataset.from_arrays(v, tcp)
    split = dataset.split(40, n_test_sets=1, test_size=500, seed=0)
    return dataset, split, learning.Scaling.from_domains(V_LOW, V_HIGH)


@pytest.fixture(scope="module")
def fitted(smooth) -> dict[str, object]:
    dataset, split, scaling = smooth
    return {name: learners.fit(name, dataset, split, scaling, seed=1) for name in learners.LEARNERS}


def _rms(model, dataset, idx) -> float:
    error = np.linalg.norm(model.predict(dataset.inputs[idx]) - dataset.outputs[idx], axis=1)
    return float(np.sqrt(np.mean(error**2)))


@pytest.mark.parametrize("name", learners.LEARNERS)
def test_each_learner_recovers_a_smooth_function(name, smooth, fitted) -> None:
    dataset, split, _ = smooth
    model = fitted[name]
    assert model.n_inputs == 3
    rms = _rms(model, dataset, split.tests[0])
    assert rms < RECOVERY_RMS[name], f"{name}: {rms:.4f} m"
    if name != "knn":  # the floor is worse than every learner
        assert rms < _rms(fitted["knn"], dataset, split.tests[0])
    one = model.predict(dataset.inputs[0])
    assert one.shape == (3,)
    np.testing.assert_allclose(one, model.predict(dataset.inputs[:1])[0])


def test_paper_learner_is_learning_train_at_the_papers_ni(smooth, fitted) -> None:
    dataset, split, scaling = smooth
    model = fitted["paper"]
    assert isinstance(model, learning.TrainedModel)
    assert model.settings.mode == "faithful" and model.settings.ni_unit == "batch"
    assert model.settings.max_iterations == learning.paper_iterations(40)
    assert model.settings.hidden == 8 and fitted["wide"].settings.hidden == 32
    direct = learning.train(
        dataset,
        split,
        scaling,
        learning.TrainSettings(max_iterations=learning.paper_iterations(40), seed=1),
    )
    np.testing.assert_array_equal(direct.predict(dataset.inputs), model.predict(dataset.inputs))
    members = fitted["ensemble"].predict_members(dataset.inputs[:5])
    assert members.shape == (learners.ENSEMBLE_MEMBERS, 5, 3)
    assert np.ptp(members, axis=0).max() > 0  # the members differ (their initial weights do)
    np.testing.assert_allclose(fitted["ensemble"].predict(dataset.inputs[:5]), members.mean(0))


@pytest.mark.filterwarnings("ignore::sklearn.exceptions.ConvergenceWarning")
def test_gp_kernel_is_the_marginal_likelihood_optimum(smooth, fitted) -> None:
    """The hyperparameters come from the learning set's marginal likelihood only: they are
    scikit-learn's own optimum on the same pairs, and no small move of any raises it."""
    from sklearn.gaussian_process import GaussianProcessRegressor

    dataset, split, scaling = smooth
    model = fitted["gp"]
    x = scaling.scale_inputs(dataset.inputs[split.learn])
    y = dataset.outputs[split.learn]
    own = GaussianProcessRegressor(
        learners._gp_kernel(3),
        alpha=1e-10,
        normalize_y=True,
        n_restarts_optimizer=learners.GP_RESTARTS,
        random_state=1,
    ).fit(x, y)
    np.testing.assert_allclose(model.theta, own.kernel_.theta, rtol=0, atol=1e-9)
    best = own.log_marginal_likelihood(model.theta)
    assert best == pytest.approx(model.log_marginal_likelihood, rel=1e-9)
    bounds = own.kernel_.bounds
    for i in range(len(model.theta)):
        for step in (-0.05, 0.05):
            moved = model.theta.copy()
            moved[i] = np.clip(moved[i] + step, bounds[i, 0], bounds[i, 1])
            assert own.log_marginal_likelihood(moved) <= best + 1e-6
    std = model.predict_std(dataset.inputs[split.learn[:3]])
    far = model.predict_std(np.array([V_LOW]))
    assert std.shape == (3,) and np.all(std < far)  # least sure away from the data


@pytest.mark.parametrize("name", learners.LEARNERS)
def test_save_load_round_trip_predicts_identically(name, smooth, fitted, tmp_path: Path) -> None:
    dataset, _, _ = smooth
    model = fitted[name]
    path = model.save(tmp_path / f"{name}.json")
    again = learners.load(path)
    assert type(again) is type(model)
    np.testing.assert_array_equal(again.predict(dataset.inputs), model.predict(dataset.inputs))
    assert "pickle" not in path.read_text()[:50]
    # what the model was learnt from survives the file, for every learner (the ensemble too)
    assert again.provenance == model.provenance
    assert model.provenance["learner"] == name
    assert model.provenance["dataset_sha256"] == dataset.sha256


def _broken(data: dict, change) -> dict:
    data = json.loads(json.dumps(data))
    change(data)
    return data


@pytest.mark.parametrize(
    ("change", "words"),
    [
        (lambda d: d.update(format="other"), "'format' is 'other'"),
        (lambda d: d.update(format_version=9), "'format_version' is 9"),
        (lambda d: d.update(learner="svm"), "'learner' is 'svm'"),
        (lambda d: d.pop("scaling"), "field 'scaling'"),
        (lambda d: d["model"].update(x_train=[[1.0, 2.0]]), "'model.x_train' has shape (1, 2)"),
        (lambda d: d["model"]["y_train"].pop(), "'model.y_train' has shape"),
        (lambda d: d["model"].update(k=0), "'model.k' must be an integer"),
        (
            lambda d: d["model"]["x_train"][0].__setitem__(0, "a"),
            "model.x_train[0][0] must be a number, got str 'a'",
        ),
        # text numbers and booleans were converted and loaded (review f2)
        (
            lambda d: d["model"]["x_train"][3].__setitem__(1, "0.5"),
            "model.x_train[3][1] must be a number, got str '0.5'",
        ),
        (
            lambda d: d["model"]["y_train"][0].__setitem__(2, True),
            "model.y_train[0][2] must be a number, got bool True",
        ),
        (
            lambda d: d["scaling"]["input_high"].__setitem__(0, "-3.5"),
            "scaling.input_high[0] must be a number, got str",
        ),
        (lambda d: d.update(format_version=1.0), "'format_version' is 1.0"),
        # a scaling of 2 outputs loaded, and the first predict was a numpy broadcast error (f3)
        (
            lambda d: d["scaling"].update(
                output_low=d["scaling"]["output_low"][:2],
                output_high=d["scaling"]["output_high"][:2],
            ),
            "'scaling' is for 2 outputs, every learner has 3",
        ),
        (lambda d: d.update(input_names=["vx"]), "'input_names' must list 3"),
    ],
)
def test_a_malformed_model_file_is_refused_by_name(change, words, fitted, tmp_path) -> None:
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(_broken(fitted["knn"].to_dict(), change)))
    with pytest.raises(learning.ModelFileError, match=r"bad\.json") as caught:
        learners.load(path)
    assert words in str(caught.value)


def test_malformed_gp_two_layer_and_ensemble_files(fitted, tmp_path) -> None:
    cases = [
        ("gp", lambda d: d["model"].update(theta=[0.0]), "'model.theta' has shape (1,), need (5)"),
        (  # loaded, and then every prediction was NaN
            "gp",
            lambda d: d["model"]["theta"].__setitem__(1, 1e5),
            "'model.theta[1]' is 100000, outside the kernel's bounds",
        ),
        ("two-layer", lambda d: d["model"]["layers"].pop(), "'model.layers' must list 3"),
        ("two-layer", lambda d: d["model"]["layers"][1].pop(), "'model.layers[1]' has shape"),
        (
            "two-layer",
            lambda d: d["model"]["layers"][0][0].__setitem__(0, False),
            "model.layers[0][0][0] must be a number, got bool False",
        ),
        (
            "two-layer",
            lambda d: d["scaling"].update(
                output_low=d["scaling"]["output_low"][:2],
                output_high=d["scaling"]["output_high"][:2],
            ),
            "'scaling' is for 2 outputs, every learner has 3",
        ),
        (
            "gp",
            lambda d: d["model"]["theta"].__setitem__(0, "0"),
            "model.theta[0] must be a number",
        ),
        ("ensemble", lambda d: d["model"].update(members=[]), "'model.members' must be"),
        (
            "ensemble",
            lambda d: d["model"]["members"][0].pop("weights"),
            "member 0: missing or non-object field 'weights'",
        ),
    ]
    for name, change, words in cases:
        path = tmp_path / f"{name}.json"
        path.write_text(json.dumps(_broken(fitted[name].to_dict(), change)))
        with pytest.raises(learning.ModelFileError) as caught:
            learners.load(path)
        assert words in str(caught.value), str(caught.value)
    (tmp_path / "text.json").write_text("{not json")
    with pytest.raises(learning.ModelFileError, match="not valid JSON"):
        learners.load(tmp_path / "text.json")


def test_the_ensemble_reports_ni_over_all_its_members(smooth) -> None:
    """Each member's NI counted after the members before it, so a bar fed by the reports fills
    once (review f7); every member stopped at its first check to keep the test short."""
    dataset, split, scaling = smooth
    reports: list[learning.TrainProgress] = []
    learners.fit(
        "ensemble", dataset, split, scaling, 0, progress=reports.append, should_stop=lambda: True
    )
    per_member = learning.paper_iterations(split.learn.size)
    k = learners.ENSEMBLE_MEMBERS
    assert [p.max_iterations for p in reports] == [k * per_member] * k
    assert [p.iterations for p in reports] == [
        m * per_member + learning.CHECK_INTERVAL for m in range(k)
    ]


def test_bad_fit_arguments_are_named(smooth) -> None:
    dataset, split, scaling = smooth
    with pytest.raises(ValueError, match="learner: one of paper, wide"):
        learners.fit("svm", dataset, split, scaling)
    with pytest.raises(ValueError, match="seed: an integer"):
        learners.fit("knn", dataset, split, scaling, seed=1.5)
    beyond = learning.Split(0, np.array([0, len(dataset)]), ())
    with pytest.raises(learning.LearningDataError, match=r"split\.learn: index 540 beyond 540"):
        learners.fit("gp", dataset, beyond, scaling)
    beyond = learning.Split(0, split.learn, (np.array([len(dataset) + 1]),))
    with pytest.raises(learning.LearningDataError, match=r"split\.tests\[0\]: index 541 beyond"):
        learners.fit("knn", dataset, beyond, scaling)
    with pytest.raises(ValueError, match=r"inputs \(vx, vy, vz\)"):
        learners.fit("knn", dataset, split, scaling).predict(np.zeros((2, 4)))


def test_network_policy_drives_any_learners_model(fitted) -> None:
    """NetworkPolicy takes any model with predict: a kNN model's target is its prediction (or
    its projection onto the workspace)."""
    scenario = world.DEFAULT_SCENARIO
    for name in ("knn", "gp"):
        policy = experiments.NetworkPolicy(fitted[name], scenario)
        velocity = np.array([-4.0, 0.1, 2.0])
        target = policy.target(scenario.start, velocity)
        predicted = fitted[name].predict(velocity)
        inside = world.in_workspace(predicted[None, :], scenario, policy.workspace)[0]
        if inside:
            np.testing.assert_array_equal(target, predicted)
        else:
            assert policy.projected_targets == 1
        assert policy.targets == 1


# --------------------------------------------------------------------------- the study
def test_cli_literals_match_the_library() -> None:
    from vrcatch_web import studies
    from vrcatch_web.commands import study as study_command

    assert study_command.LEARNERS == learners.LEARNERS
    assert study_command.SAMPLINGS == studies.SAMPLINGS


def test_a_learner_study_point_is_deterministic_given_its_seed() -> None:
    """The same (learner, sampling, N, seed) twice -- the second time from a fresh stream --
    gives the same demonstrations, model and Experiment-2 outcome; another seed another one."""
    from vrcatch_web import studies

    params = {"n": 10, "throws": 150, "learner": "gp", "sampling": "gp-variance"}
    first = studies._learner_point(10, 3, params)
    studies._STREAMS.clear()
    again = studies._learner_point(10, 3, params)
    for result in (first, again):
        result.pop("seconds")
    assert first == again
    other = studies._learner_point(10, 4, params)
    other.pop("seconds")
    assert other != first
    assert first["demo_throws"] >= 10 and first["sampling"] == "gp-variance"
    assert sum(first["misses"].values()) == first["throws"] - first["unreachable"] - first["grasps"]


def test_chosen_demonstrations_are_one_stream_whatever_n() -> None:
    """The set for N is the first N catches of the sampling's stream, its cost the throws up
    to the N-th catch: asking for 5 after 10 (or in another process) changes nothing."""
    from vrcatch_web import studies

    for sampling in ("sobol", "lhs"):
        studies._STREAMS.clear()
        ten = studies.chosen_demonstrations(sampling, 10, 2)
        studies._STREAMS.clear()
        five = studies.chosen_demonstrations(sampling, 5, 2)
        np.testing.assert_array_equal(ten.velocity[:5], five.velocity)
        np.testing.assert_array_equal(ten.tcp[:5], five.tcp)
        assert 5 <= five.throws <= ten.throws and ten.throws >= 10
        assert np.all(
            world.trajectory_enters_workspace(five.start, five.velocity, world.DEFAULT_SCENARIO)
        )
    with pytest.raises(ValueError, match="sampling: one of random, sobol"):
        studies.chosen_demonstrations("grid", 5, 0)


def test_miss_kinds_split_the_misses() -> None:
    """A model that always answers the same point: every miss gets one kind, the counts add up
    to the misses, a far prediction is 'outside' and edge throws are found by the sphere."""
    from vrcatch_web import studies

    scenario = world.DEFAULT_SCENARIO
    start, velocity = studies._experiment_throws(0, 200, scenario, np.zeros((0, 3)))

    def far(start, velocity):  # 5 m away: outside the workspace, projected
        return np.tile([5.0, 0.0, 1.0], (len(velocity), 1))

    result = experiments.autonomous_catches(far, start, velocity, scenario)
    kinds = studies.classify_misses(result, scenario)
    missed = result.enters_workspace & ~result.caught
    assert np.all((kinds != "") == missed)
    assert set(kinds[missed]) <= {"edge", "outside"}
    edge = studies.edge_throws(start, velocity, scenario)
    assert np.all(edge[kinds == "edge"])
    assert np.all(~edge[kinds == "outside"])
    assert 0 < edge[result.enters_workspace].sum() < result.enters_workspace.sum()


def test_edge_throws_are_those_of_testing_every_point_of_every_flight() -> None:
    """The blocked, staged search of edge_throws gives the verdicts of the plain definition:
    all seven points of every in-flight sample tested, a throw deep if any sample is."""
    from vrcatch_web import studies

    scenario = world.DEFAULT_SCENARIO
    for seed in (0, 1):
        start, velocity = studies._experiment_throws(seed, 300, scenario, np.zeros((0, 3)))
        t_land = world.landing_time(start, velocity, scenario)
        step = scenario.workspace_step
        times = step * np.arange(math.floor(float(t_land.max()) / step) + 1)
        points, _ = world.simulate_flight(start, velocity, times, scenario)
        in_flight = times[None, :] <= t_land[:, None] + 1e-12
        offsets = scenario.detection_radius * np.vstack([np.zeros(3), np.eye(3), -np.eye(3)])
        deep = np.all(world.in_workspace(points[:, :, None, :] + offsets, scenario), axis=-1)
        plain = ~np.any(in_flight & deep, axis=1)
        edge = studies.edge_throws(start, velocity, scenario)
        np.testing.assert_array_equal(edge, plain)
        assert 0 < edge.sum() < len(edge)  # both verdicts occur


def test_min_demos_learners_end_to_end(tmp_path: Path, capsys) -> None:
    """``study min-demos --learner knn,gp --sampling random,sobol``: one row per pair and N,
    the ranking, the plots, and a rerun that reuses every point."""
    from vrcatch_web import cli

    argv = ["study", "min-demos", "--learner", "knn,gp", "--sampling", "random,sobol",
            "--seeds", "1", "--jobs", "1", "--values", "5,20", "--throws", "150",
            "--out", str(tmp_path)]  # fmt: skip
    assert cli.main(argv) == 0
    summary = json.loads((tmp_path / "min-demos.json").read_text())
    pairs = {(r["learner"], r["sampling"]) for r in summary["rows"]}
    assert pairs == {(a, b) for a in ("knn", "gp") for b in ("random", "sobol")}
    assert len(summary["rows"]) == 8 and len(summary["ranking"]) == 4
    for row in summary["rows"]:
        assert row["wilson_low"] <= row["pooled"] <= row["wilson_high"]
        assert 0 < row["oracle_coverage"] <= 1 and row["demo_throws"] >= row["n"]
    assert summary["misses"]["by_n"]["20"]["counts"]
    for name in ("min-demos.png", "min-demos-misses.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "4 points computed" not in capsys.readouterr().out
    assert cli.main(argv) == 0
    assert "0 points computed, 8 reused" in " ".join(capsys.readouterr().out.split())
    with pytest.raises(SystemExit) as refused:
        cli.main(["study", "min-demos", "--sampling", "sobol", "--out", str(tmp_path)])
    assert refused.value.code == 2  # a bad argument, as every command's
    assert "error: --sampling needs --learner" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        cli.main(["study", "min-demos", "--learner", "svm", "--out", str(tmp_path)])
    assert "svm: choose from paper, wide" in capsys.readouterr().err


def test_the_learners_plot_keeps_every_curve_clear_of_its_legends() -> None:
    """All 24 pairs on one plot: the legends stand beside the axes, inside the figure, apart
    from each other, and cover no point of any curve, even where the curves crowd the top
    right (coverage near 100 % at N = 100-200, where the one legend inside used to sit)."""
    from vrcatch_web import studies

    ns = (5, 10, 20, 30, 50, 100, 200)
    rows = [
        {"learner": name, "sampling": sampling, "n": n, "mean": m,
         "wilson_low": m - 0.02, "wilson_high": min(m + 0.02, 1.0), "oracle_coverage": 1.0}
        for a, name in enumerate(learners.LEARNERS)
        for b, sampling in enumerate(studies.SAMPLINGS)
        for n in ns
        for m in [min(1.0, 0.1 + 0.2 * math.log(n) - 0.01 * (a + b))]
    ]  # fmt: skip
    plt, fig = studies.learners_figure({"rows": rows})
    try:
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        (ax,) = fig.axes
        legends = [a for a in ax.get_children() if type(a).__name__ == "Legend"]
        assert len(legends) == 2  # the learners' and the samplings'
        texts = [t.get_text() for lg in legends for t in lg.get_texts()]
        assert all(learners.LEARNER_LABELS[name] in texts for name in learners.LEARNERS)
        assert set(studies.SAMPLINGS) <= set(texts)
        boxes = [lg.get_window_extent(renderer) for lg in legends]
        assert not boxes[0].overlaps(boxes[1])
        whole = fig.bbox
        for box in boxes:
            assert whole.x0 <= box.x0 and box.x1 <= whole.x1
            assert whole.y0 <= box.y0 and box.y1 <= whole.y1
        curves = [line for line in ax.get_lines() if len(line.get_xdata()) == len(ns)]
        assert len(curves) == len(rows) // len(ns) + 1  # every pair, and the oracle
        points = np.vstack([line.get_transform().transform(line.get_xydata()) for line in curves])
        for box in boxes:
            inside = (
                (points[:, 0] >= box.x0) & (points[:, 0] <= box.x1)
                & (points[:, 1] >= box.y0) & (points[:, 1] <= box.y1)
            )  # fmt: skip
            assert not inside.any()
    finally:
        plt.close(fig)


def test_a_stream_installed_from_elsewhere_answers_as_the_process_own() -> None:
    """A GP-variance stream computed in another process (stream_catches, then install_stream)
    gives the same demonstrations, bit for bit, as the stream computed here, also past its end
    (where it goes on computing); a malformed or foreign stored stream is refused."""
    from vrcatch_web import studies

    studies._STREAMS.clear()
    fresh = studies.chosen_demonstrations("gp-variance", 12, 5)
    studies._STREAMS.clear()
    short = studies.stream_catches("gp-variance", 7, 5)
    studies._STREAMS.clear()
    studies.install_stream("gp-variance", 5, short)
    assert len(studies._STREAMS[("gp-variance", 5)][1]) == 7
    seven = studies.chosen_demonstrations("gp-variance", 7, 5)
    np.testing.assert_array_equal(seven.velocity, fresh.velocity[:7])
    assert len(studies._STREAMS[("gp-variance", 5)][1]) == 7  # nothing computed
    twelve = studies.chosen_demonstrations("gp-variance", 12, 5)  # past the installed end
    np.testing.assert_array_equal(twelve.velocity, fresh.velocity)
    np.testing.assert_array_equal(twelve.tcp, fresh.tcp)
    assert twelve.throws == fresh.throws
    with pytest.raises(ValueError, match="sampling: one of sobol"):
        studies.stream_catches("random", 5, 0)


def test_stored_streams_are_read_back_exactly_and_bad_ones_refused(tmp_path: Path) -> None:
    from vrcatch_web import studies

    rng = np.random.default_rng(0)
    catches = (rng.normal(size=(6, 3)), rng.normal(size=(6, 3)), np.array([1, 2, 4, 5, 8, 9]))
    path = studies._stream_path(tmp_path, "gp-variance", 3)
    studies._store_stream(path, "gp-variance", 3, catches)
    back = studies._load_stream(path, "gp-variance", 3, 6)
    assert back is not None
    for got, want in zip(back, catches, strict=True):
        np.testing.assert_array_equal(got, want)  # floats through JSON, bit for bit
    assert studies._load_stream(path, "gp-variance", 3, 7) is None  # too short for N = 7
    assert studies._load_stream(path, "gp-variance", 4, 6) is None  # another seed's
    good = json.loads(path.read_text())
    bad_files = {
        "torn": path.read_text()[:100],
        "format": json.dumps({**good, "format": 0}),
        "constants": json.dumps({**good, "constants": {**good["constants"], "attempts": 2}}),
        "shape": json.dumps({**good, "tcp": good["tcp"][:5]}),
        "nan": json.dumps({**good, "velocity": [[None, 0, 0], *good["velocity"][1:]]}),
        "throws": json.dumps({**good, "thrown": [1, 1, 4, 5, 8, 9]}),
    }
    for name, text in bad_files.items():
        path.write_text(text)
        assert studies._load_stream(path, "gp-variance", 3, 6) is None, name


def test_a_study_computes_each_gp_variance_stream_once_and_keeps_it(tmp_path: Path) -> None:
    """With 2 workers, the GP-variance streams run first, one task per seed, and land in
    DIR/streams/; the points are those of a run in one process; a rerun with a larger N
    recomputes a stream only where the stored one is too short or damaged."""
    from vrcatch_web import studies

    options = {"ns": [5, 10], "throws": 100, "learners": ["knn"], "samplings": ["gp-variance"]}
    seen: list[tuple[int, int]] = []
    two = studies.run_study("min-demos", tmp_path / "two", seeds=2, jobs=2, options=options,
                            on_streams=lambda d, t: seen.append((d, t)))  # fmt: skip
    assert seen == [(0, 2), (1, 2), (2, 2)] and two.computed == 4
    stored = sorted(p.name for p in (tmp_path / "two" / "streams").iterdir())
    assert stored == ["gp-variance__seed=0.json", "gp-variance__seed=1.json"]
    assert all(
        studies._load_stream(tmp_path / "two" / "streams" / name, "gp-variance", s, 10)
        for s, name in enumerate(stored)
    )
    studies._STREAMS.clear()
    one = studies.run_study("min-demos", tmp_path / "one", seeds=2, jobs=1, options=options)
    assert one.summary["rows"] == two.summary["rows"]
    for path in sorted((tmp_path / "one" / "points").glob("*.json")):
        mine = json.loads(path.read_text())["result"]
        theirs = json.loads((tmp_path / "two" / "points" / path.name).read_text())["result"]
        mine.pop("seconds"), theirs.pop("seconds")
        assert mine == theirs, path.name
    # seed 0's stream damaged, N = 12 asked: both are recomputed (too short), in the workers
    (tmp_path / "two" / "streams" / stored[0]).write_text("{")
    seen.clear()
    studies.run_study("min-demos", tmp_path / "two", seeds=2, jobs=2,
                      options={**options, "ns": [5, 10, 12]},
                      on_streams=lambda d, t: seen.append((d, t)))  # fmt: skip
    assert seen[0] == (0, 2) and seen[-1] == (2, 2)
    for s, name in enumerate(stored):
        assert studies._load_stream(tmp_path / "two" / "streams" / name, "gp-variance", s, 12)


def test_a_gp_file_without_scikit_learn_says_what_to_install(
    fitted, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The kernel's import came first and raised a bare "No module named 'sklearn'", which the
    Train tab's Load did not catch: the panel said nothing."""
    import sys

    from helpers import train_tab_on_a_server

    models = tmp_path / "models"
    fitted["gp"].save(models / "gp.json")
    for module in [m for m in sys.modules if m == "sklearn" or m.startswith("sklearn.")]:
        monkeypatch.delitem(sys.modules, module)
    monkeypatch.setitem(sys.modules, "sklearn", None)  # not installed: its import fails
    with pytest.raises(ImportError, match=r"needs scikit-learn: pip install"):
        learners.load(models / "gp.json")
    with train_tab_on_a_server(tmp_path / "sessions", models) as (_, panel):
        panel._guard(lambda: panel.load_model("gp.json"))  # what the Load button runs
        assert "needs scikit-learn" in (panel.error or "") and panel.model is None
