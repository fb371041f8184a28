"""The ``vrcatch-web`` command line: light to start, its choices the library's, its help useful."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from vrcatch_web import cli
from vrcatch_web.commands import study as study_command

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("torch", "viser", "matplotlib", "numba")


def _modules_after(argv: list[str], cwd: Path) -> dict:
    """The top-level modules and the ``vrcatch_web`` modules loaded once ``vrcatch-web ARGV``
    ran, and its exit code."""
    code = (
        "import json, sys\n"
        "from vrcatch_web import cli\n"
        "try:\n"
        "    code = cli.main(sys.argv[1:])\n"
        "except SystemExit as exc:\n"
        "    code = exc.code\n"
        "sys.stdout.flush()\n"
        "print('\\nMODULES ' + json.dumps({'code': code, "
        "'modules': sorted({m.split('.')[0] for m in sys.modules}), "
        "'library': sorted(m for m in sys.modules if m.startswith('vrcatch_web.'))}))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code, *argv],
        cwd=cwd,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
    line = out.stdout.rsplit("MODULES ", 1)[1]
    return json.loads(line)


@pytest.mark.parametrize(
    "argv",
    [["--help"], ["sessions", "list"], ["reproduce", "--help"], ["study", "sphere", "--help"]],
)
def test_help_and_sessions_list_import_no_heavy_library(argv: list[str], tmp_path: Path) -> None:
    got = _modules_after([*argv, "--sessions-dir", str(tmp_path)] if "list" in argv else argv, ROOT)
    assert got["code"] == 0
    assert "vrcatch_web" in got["modules"]  # the check itself sees our modules
    assert [m for m in HEAVY if m in got["modules"]] == []
    assert "vrcatch_web.learning" not in got["library"]


def test_a_table_written_to_a_pipe_keeps_every_cell_whole(tmp_path: Path) -> None:
    """Piped (not a terminal), rich lays a table out in 80 columns and cuts its cells; the
    commands' tables keep at least ``PIPED_WIDTH`` columns there (on a terminal, its own)."""
    from test_sessions import META

    from vrcatch_web.commands import PIPED_WIDTH, report_console
    from vrcatch_web.sessions import SessionWriter

    name = "a-session-with-a-long-descriptive-name-" + "x" * 20
    SessionWriter.create(name, meta=META, sessions_dir=tmp_path).close()
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "vrcatch_web.cli",
            "sessions",
            "list",
            "--sessions-dir",
            str(tmp_path),
        ],
        cwd=ROOT,
        env={**os.environ, "PYTHONPATH": str(ROOT), "COLUMNS": ""},
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
    assert name in out.stdout and "…" not in out.stdout, out.stdout
    assert report_console(force_terminal=True, width=90).width == 90
    with open(os.devnull, "w") as sink:
        assert report_console(file=sink).width >= PIPED_WIDTH


def test_a_command_that_runs_imports_its_library(tmp_path: Path) -> None:
    """The counter-check: the handler does import the library (the test above can fail)."""
    got = _modules_after(["train", "--session", "absent", "--sessions-dir", str(tmp_path)], ROOT)
    assert got["code"] == 2  # no such session, refused ...
    assert "vrcatch_web.learning" in got["library"]  # ... by the handler, after importing it


def test_choices_are_the_librarys() -> None:
    from vrcatch_web import experiments, learning, sessions, world
    from vrcatch_web.app import server

    sub = cli.build_parser()._subparsers._group_actions[0].choices
    actions = {name: {a.dest: a for a in parser._actions} for name, parser in sub.items()}
    assert tuple(actions["train"]["ni_unit"].choices) == learning.NI_UNITS
    assert actions["train"]["ni_unit"].default == learning.DEFAULT_NI_UNIT
    assert actions["train"]["learning_rate"].default == learning.PAPER_LEARNING_RATE
    assert tuple(actions["train"]["output_domain"].choices) == learning.OUTPUT_DOMAINS
    assert tuple(actions["reproduce"]["ni_unit"].choices) == learning.NI_UNITS
    assert tuple(actions["reproduce"]["output_domain"].choices) == learning.OUTPUT_DOMAINS
    assert tuple(actions["reproduce"]["workspace"].choices) == experiments.WORKSPACES
    assert experiments.WORKSPACES == world.WORKSPACES
    assert actions["reproduce"]["workspace"].default == world.DEFAULT_WORKSPACE
    assert tuple(actions["reproduce"]["outside"].choices) == experiments.OUTSIDE_MODES
    assert actions["reproduce"]["outside"].default == experiments.DEFAULT_OUTSIDE
    assert actions["serve"]["port"].default == server.DEFAULT_PORT
    assert actions["sessions"]["sessions_dir"].default == sessions.DEFAULT_SESSIONS_DIR
    study_names = actions["study"]["name"].choices
    assert list(study_names) == sorted(study_names)


def test_study_help_quotes_each_studys_defaults() -> None:
    from vrcatch_web import studies

    assert set(study_command.STUDY_HELP) == set(studies.STUDIES)
    for name, study in studies.STUDIES.items():
        h = study_command.STUDY_HELP[name]
        assert list(h.values) == study.defaults[h.sweep], name
        assert h.seeds == study.default_seeds, name
        assert h.points == len(study.points(study.default_seeds)), name
        if study.sweep is not None:  # --values replaces the sweep the help names
            assert study.sweep[0] == h.sweep, name


def test_study_name_help_says_sweep_time_and_files(capsys) -> None:
    texts = {}
    for name in study_command.STUDY_HELP:
        with pytest.raises(SystemExit):
            cli.main(["study", name, "--help"])
        texts[name] = " ".join(capsys.readouterr().out.split())
    for name, text in texts.items():
        h = study_command.STUDY_HELP[name]
        assert f"Sweeps by default {h.sweep} = " in text
        assert f"{h.points} points" in text and f"took {h.seconds} s" in text
        assert f"DIR/{name}.csv" in text and f"DIR/{name}.png" in text
    assert len(set(texts.values())) == len(texts)  # not one generic text


def test_every_command_prints_its_help() -> None:
    """`--help` of the program and of every command and sub-command formats (argparse reads a
    help text's % as a format: a bare "90 % beside" broke `study --help`)."""
    import argparse

    def parsers(parser: argparse.ArgumentParser):
        yield parser
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for sub in action.choices.values():
                    yield from parsers(sub)

    seen = 0
    for parser in parsers(cli.build_parser()):
        assert parser.format_help(), parser.prog
        seen += 1
    assert seen > 10  # the walk reached the sub-commands (study NAME, sessions ...)


def test_reproduce_help_gives_a_busy_machine_figure(capsys) -> None:
    with pytest.raises(SystemExit):
        cli.main(["reproduce", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "two busy loops" in text and "BUSY_FIGURE" not in text


def test_study_times_are_the_measured_ones_in_the_docs() -> None:
    """The help quotes docs/studies.md's "How long each study takes" table, point for point."""
    text = (ROOT / "docs" / "studies.md").read_text()
    table = text.split("## How long each study takes", 1)[1]
    for name, h in study_command.STUDY_HELP.items():
        assert f"| {name} | {h.points} | {h.seconds} s |" in table, name


@pytest.mark.parametrize(
    ("argv", "said"),
    [
        (["demo", "--seed", "-1"], "argument --seed: must be an integer >= 0, got '-1'"),
        (["demo", "--max-throws", "0"], "argument --max-throws: must be an integer >= 1"),
        (["demo", "--grasps", "0"], "argument --grasps: must be an integer >= 1"),
        (["train", "--seed", "-3"], "argument --seed: must be an integer >= 0, got '-3'"),
        (["serve", "--seed", "-1"], "argument --seed: must be an integer >= 0"),
        (["reproduce", "--out", "r", "--seed", "-1"], "argument --seed: must be an integer >= 0"),
        (["train", "--trials", "-5"], "argument --trials: must be an integer >= 1, got '-5'"),
        (["train", "--test-sets", "-1"], "argument --test-sets: must be an integer >= 0"),
        (["reproduce", "--out", "r", "--trials", "0"], "argument --trials: must be an integer"),
    ],
)
def test_a_seed_or_count_that_cannot_run_is_refused_naming_it_and_writes_nothing(
    argv: list[str], said: str, tmp_path: Path, capsys
) -> None:
    """A negative seed used to get past the command line and fail in numpy ('expected
    non-negative integer', no option named), after demo had created the session: a session
    then no run could resume."""
    if argv[0] in ("demo", "train"):
        argv = [*argv, "--session", "s", "--sessions-dir", str(tmp_path / "sessions")]
    with pytest.raises(SystemExit) as exited:
        cli.main(argv)
    assert exited.value.code == 2
    assert said in capsys.readouterr().err
    assert not (tmp_path / "sessions").exists()


def test_the_demonstrations_check_their_counts_before_touching_a_session(tmp_path: Path) -> None:
    from vrcatch_web import experiments

    for record in (experiments.record_demonstrations, experiments.fast_demonstrations):
        for kwargs, said in (({"seed": -1}, "seed must be"), ({"max_throws": 0}, "max_throws")):
            with pytest.raises(ValueError, match=said):
                record(3, session="s", sessions_dir=tmp_path, **kwargs)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("values", "said"),
    [
        ("2.5", "ns must be whole numbers >= 1, got 2.5"),
        ("abc", "ns must be whole numbers >= 1, got 'abc'"),
        ("0", "ns must be whole numbers >= 1, got 0"),
        # each was counted as a second seed of the one point (a row of "2 seeds", too narrow
        # an interval); 5.0 passed the check and failed in the point's training
        ("5,5", "ns: 5 is given twice"),
        ("5.0", "ns must be whole numbers >= 1, got 5.0"),
        ("--learner=knn,knn", "learners: 'knn' is given twice"),
        # the ceiling's delays trained first, then crashed (or failed without naming them)
        ("ceiling=abc", "delays must be finite numbers >= 0, got 'abc'"),
        ("ceiling=-5", "delays must be finite numbers >= 0, got -5"),
        ("ceiling=0.1,nan", "delays must be finite numbers >= 0, got nan"),
        ("ceiling=0.1,0.1", "delays: 0.1 is given twice"),
    ],
)
def test_a_study_refuses_values_it_cannot_sweep_and_an_out_that_is_a_file(
    values: str, said: str, tmp_path: Path, capsys
) -> None:
    out = tmp_path / "out"
    if values.startswith("ceiling="):
        argv = ["study", "ceiling", f"--values={values.removeprefix('ceiling=')}"]
    elif values.startswith("--learner="):
        argv = ["study", "min-demos", values]
    else:
        argv = ["study", "min-demos", "--values", values]
    assert cli.main([*argv, "--seeds", "1", "--out", str(out)]) == 2
    assert said in " ".join(capsys.readouterr().err.split())
    assert not (out / "points").exists() or not any((out / "points").iterdir())
    taken = tmp_path / "a-file"
    taken.write_text("kept\n")
    with pytest.raises(SystemExit) as refused:
        cli.main(["study", "sphere", "--out", str(taken)])
    assert refused.value.code == 2
    assert f"--out {taken}: exists and is not a folder" in capsys.readouterr().err
    assert taken.read_text() == "kept\n"
