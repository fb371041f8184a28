"""The multi-seed tables of ``reproduce --seeds``: seed lists, pooled Wilson intervals, verdicts."""

from __future__ import annotations

import dataclasses
import json
import math

import pytest

from vrcatch_web import multiseed
from vrcatch_web.studies import wilson_interval


def test_seed_lists_parse_and_refuse_what_is_not_a_seed() -> None:
    assert multiseed.parse_seeds("0-4") == [0, 1, 2, 3, 4]
    assert multiseed.parse_seeds("3") == [3]
    assert multiseed.parse_seeds("5, 0-2,2") == [0, 1, 2, 5]
    for bad in ("", "a", "4-1", "-1", "0-5000", "1.5"):
        with pytest.raises(ValueError, match="--seeds"):
            multiseed.parse_seeds(bad)


def _study(trials: int, learn: int, e2_grasps: int, e2_unreachable: int, miss_grasps: int) -> dict:
    def rows(grasps: int) -> list[dict]:
        return [
            {"set": "learn", "EQMT": None, "throws": trials, "grasps": grasps},
            {"set": "test1", "EQMT": 0.05, "throws": 100, "grasps": 95},
        ]

    e2 = {"throws": 1000, "grasps": e2_grasps, "unreachable": e2_unreachable}
    return {
        "trials": trials,
        "training": {"E": 0.05, "NI": 86000, "EQMA": 0.03, "EQMA_m": 0.07},
        "workspace": "joint-limits",
        "outside": "project",
        "experiment1": rows(learn),
        "experiment2": {
            **e2,
            "unreachable_prediction": e2_unreachable + 10,
            # under project, some grasps are of throws whose prediction was outside
            "grasps_prediction_reading": e2_grasps - 12,
        },
        "other_outside": {
            "miss": {"experiment1": rows(learn - 5), "experiment2": {**e2, "grasps": miss_grasps}}
        },
        "other_workspaces": {
            "torus": {"experiment1": rows(learn), "experiment2": {**e2, "grasps": e2_grasps + 1}}
        },
    }


def test_cells_pool_the_seeds_and_the_verdict_is_per_reading() -> None:
    seed0 = {"studies": [_study(100, 95, 900, 60, 850)]}
    seed1 = {"studies": [_study(100, 91, 850, 50, 800)]}
    block = multiseed.aggregate([seed0, seed1], [0, 1])
    assert block["seeds"] == [0, 1]
    readings = block["studies"][0]["readings"]
    assert list(readings) == ["joint-limits/project", "torus/project", "joint-limits/miss"]
    e2 = readings["joint-limits/project"]["experiment2"]
    # pooled: (900 + 850) / (940 + 950); per-seed mean of 900/940 and 850/950
    assert e2["pooled"] == pytest.approx(1750 / 1890)
    assert e2["coverage_mean"] == pytest.approx((900 / 940 + 850 / 950) / 2)
    assert e2["coverage_sd"] == pytest.approx(
        math.sqrt(((900 / 940 - 850 / 950) ** 2) / 2), rel=1e-12
    )
    assert (e2["wilson_low"], e2["wilson_high"]) == wilson_interval(1750, 1890)
    assert e2["prediction_reading"]["reachable_throws"] == 1890 - 20
    assert e2["prediction_reading"]["grasps"] == 1750 - 24
    learn = readings["joint-limits/project"]["experiment1"][0]
    assert learn["pooled"] == pytest.approx((95 + 91) / 200)
    verdict = block["verdict"]
    # project: learn 95/91, test 95, Exp. 2 95.7/89.5 -> pooled 92.6 % on every set
    assert verdict["joint-limits/project"]["pooled"] is True
    assert verdict["joint-limits/project"]["seeds_meeting"] == 1  # seed 1's Exp. 2 is 89.5 %
    assert verdict["joint-limits/project"]["every_seed"] is False
    # miss: learn 90/86 -> pooled 88 %: not met
    assert verdict["joint-limits/miss"]["pooled"] is False
    assert verdict["joint-limits/miss"]["by_trials"] == {"100": False}
    worst = verdict["joint-limits/miss"]["worst"]["100"]
    # Exp. 2 under miss: (850 + 800) / 1890 = 87.3 %, below the learning set's 88 %
    assert worst["set"] == "experiment2"
    assert worst["short_by"] == pytest.approx(0.9 - 1650 / 1890)
    assert "2.7 points short" in multiseed.verdict_lines(block)[2]
    tables = multiseed.seed_tables(block)
    title, header, rows = tables[0]
    assert title.startswith("100 trials, 2 seeds")
    assert header[1:] == list(readings)
    assert rows[-1][0] == "Exp. 2" and "±" in rows[-1][1] and "[" in rows[-1][1]
    assert len(multiseed.verdict_lines(block)) == 3


def test_aggregate_refuses_mismatched_results() -> None:
    with pytest.raises(ValueError, match="2 seeds"):
        multiseed.aggregate([{"studies": []}], [0, 1])
    a = {"studies": [_study(100, 95, 900, 60, 850)]}
    b = {"studies": [_study(50, 95, 900, 60, 850)]}
    with pytest.raises(ValueError, match="same order"):
        multiseed.aggregate([a, b], [0, 1])


def test_a_seed_done_already_is_read_back_only_for_the_same_configuration() -> None:
    from vrcatch_web import reproduce, world

    config = reproduce.ReproduceConfig(seed=3)
    scenario = world.DEFAULT_SCENARIO
    keys = ("grasps", "test_sets", "test_size", "experiment2_throws", "train_mode", "ni_unit",
            "output_domain", "workspace", "outside", "fast_demos")  # fmt: skip
    previous = {
        "config": {**{k: getattr(config, k) for k in keys}, "trials": [100, 50],
                   "max_iterations": None,
                   "operator_params": config.to_dict()["operator_params"]},
        "scenario": scenario.to_dict(),
    }  # fmt: skip
    previous = json.loads(json.dumps(previous, default=reproduce._json_default))
    assert multiseed._same_run(previous, config, scenario)
    # a seed run with another simulated operator (another version's, or a hand-edit) is not
    # pooled with this one's
    slower = json.loads(json.dumps(previous))
    slower["config"]["operator_params"]["reaction_time"] += 0.2
    assert not multiseed._same_run(slower, config, scenario)
    other_ni = dataclasses.replace(config, max_iterations={100: 1000, 50: 1000})
    assert not multiseed._same_run(previous, other_ni, scenario)
    assert not multiseed._same_run(previous, dataclasses.replace(config, outside="miss"), scenario)
    assert not multiseed._same_run(previous, config, world.load_scenario("kr6_2"))


@pytest.mark.parametrize(
    ("text", "said"),
    [
        ('{"config": {"seed": 0}, "stud', "not a readable results file"),
        ("[1, 2]", "not a seed's results"),
        ('{"config": {"seed": 0}}', "not a seed's results"),
    ],
)
def test_a_damaged_seed_results_file_is_refused_naming_it(tmp_path, text: str, said: str) -> None:
    """It gave a message without the file's name, an AttributeError or a KeyError."""
    from vrcatch_web import reproduce

    done = tmp_path / "seed-0" / "results.json"
    done.parent.mkdir()
    done.write_text(text)
    with pytest.raises(ValueError, match=said) as refused:
        multiseed.run_seeds(tmp_path, reproduce.ReproduceConfig(), [0])
    assert str(done) in str(refused.value)


def test_a_seed_killed_before_its_results_is_resumed_to_the_same_results(tmp_path) -> None:
    """A reproduce killed in its demonstrations left the seed's session: the rerun refused it
    ('exists already: choose another --out'), so the finished seeds had to go too.  The
    session is resumed, and the seed's results are those of a run that never stopped."""
    from vrcatch_web import reproduce

    config = reproduce.ReproduceConfig(
        seed=1, grasps=60, trials=(20,), test_sets=1, test_size=20, experiment2_throws=100,
        train_mode="fast",
    )  # fmt: skip
    whole = reproduce.reproduce(tmp_path / "whole", config)
    stopped = tmp_path / "stopped"
    reproduce.reproduce(stopped, config)
    (stopped / "results.json").unlink()  # as a kill in the demonstrations leaves the seed:
    throws = stopped / "sessions" / "demo-s1" / "throws.jsonl"
    lines = throws.read_bytes().split(b"\n")
    throws.write_bytes(b"\n".join(lines[:25]) + b"\n")  # its first 25 throws only
    again = reproduce.reproduce(stopped, config)

    def timeless(value):  # the results without how long they took
        if isinstance(value, dict):
            return {k: timeless(v) for k, v in value.items() if k != "seconds"}
        return [timeless(v) for v in value] if isinstance(value, list) else value

    assert timeless(again["studies"]) == timeless(whole["studies"])
    with pytest.raises(ValueError, match="exists already"):  # a finished run is not redone
        reproduce.reproduce(stopped, config)


def test_experiment_2s_interval_leaves_out_the_catches_of_unreachable_throws() -> None:
    """The interval took every catch as a success of the reachable throws: too high, and when
    those catches made them more than the reachable throws, the run failed after its seeds."""
    seed0 = _study(100, 95, 900, 60, 850)
    seed1 = _study(100, 91, 900, 60, 850)
    for study in (seed0, seed1):
        study["experiment2"]["grasps_of_unreachable"] = 20
    block = multiseed.aggregate([{"studies": [seed0]}, {"studies": [seed1]}], [0, 1])
    e2 = block["studies"][0]["readings"]["joint-limits/project"]["experiment2"]
    assert e2["pooled"] == pytest.approx(1800 / 1880)  # the paper's coverage: every catch
    assert (e2["wilson_low"], e2["wilson_high"]) == wilson_interval(1760, 1880)
    # the table says which proportion its interval is of; a cell without such catches does not
    assert e2["interval_proportion"] == pytest.approx(1760 / 1880)
    exp2_row = next(
        r for _t, _h, rows in multiseed.seed_tables(block) for r in rows if r[0] == "Exp. 2"
    )
    lo, hi = wilson_interval(1760, 1880)
    assert f"pooled 95.7 (93.6 entering [{100 * lo:.1f}, {100 * hi:.1f}])" in exp2_row[1]
    learn = block["studies"][0]["readings"]["joint-limits/project"]["experiment1"][0]
    assert learn["interval_proportion"] == learn["pooled"]
    assert "entering" not in multiseed._pm(learn)
    over = _study(100, 95, 945, 60, 850)  # 945 catches of 940 reachable throws: 25 unreachable
    over["experiment2"]["grasps_of_unreachable"] = 25
    over["experiment2"]["grasps_prediction_reading"] = 900  # (of 930: the fixture's is 933)
    over["other_workspaces"]["torus"]["experiment2"]["grasps_of_unreachable"] = 25
    block = multiseed.aggregate([{"studies": [over]}], [0])
    e2 = block["studies"][0]["readings"]["joint-limits/project"]["experiment2"]
    assert e2["pooled"] > 1 and e2["wilson_high"] <= 1
    # the figure draws such a cell: its interval lies below the bar (error bars around the
    # bar were negative there, and matplotlib refused the figure)
    figure = multiseed.seeds_figure(block)
    assert figure.axes


def test_a_run_that_fails_writing_its_report_is_not_taken_as_finished(tmp_path, monkeypatch):
    """results.json, which marks a run finished, was written before the report and plots: a
    kill in between left a folder reproduce refused ('exists already') and reproduce --seeds
    took as done, with no report."""
    from vrcatch_web import reproduce

    config = reproduce.ReproduceConfig(
        seed=1, grasps=45, trials=(20,), test_sets=1, test_size=20, experiment2_throws=50,
        train_mode="fast", fast_demos=True,
    )  # fmt: skip

    def killed(*_args, **_kwargs):
        raise KeyboardInterrupt  # as a kill while the report is written

    monkeypatch.setattr(reproduce, "_report_markdown", killed)
    with pytest.raises(KeyboardInterrupt):
        reproduce.reproduce(tmp_path, config)
    assert not (tmp_path / "results.json").exists()
    monkeypatch.undo()
    results = reproduce.reproduce(tmp_path, config)  # resumed, and finished
    assert (tmp_path / "report.md").is_file() and (tmp_path / "results.json").is_file()
    assert results["config"]["grasps"] == 45


def test_reproduce_refuses_settings_that_make_no_run_before_running(tmp_path, capsys) -> None:
    """--seed beside --seeds was ignored; a number of trials given twice ran its study twice;
    trials with test sets beyond --grasps were refused only after the demonstrations."""
    from vrcatch_web import cli, reproduce

    argv = ["reproduce", "--out", str(tmp_path / "out"), "--seed", "3", "--seeds", "0-1"]
    assert cli.main(argv) == 2
    assert "give --seed or --seeds, not both" in capsys.readouterr().out
    with pytest.raises(ValueError, match=r"--trials: a number is given twice \(\[50, 50\]\)"):
        reproduce.ReproduceConfig(trials=(50, 50))
    with pytest.raises(ValueError, match="needs 600 caught demonstrations, more than --grasps 200"):
        reproduce.ReproduceConfig(grasps=200, trials=(100,), test_sets=5, test_size=100)
    assert not (tmp_path / "out").exists()
