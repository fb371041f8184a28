"""Tests of vrcatch_web.learning (dataset, network, training, model files, CLI) and the Train tab."""

from __future__ import annotations

import hashlib
import json
import math
import os
import threading
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch
from helpers import WAIT, train_tab_on_a_server, wait_for

from vrcatch_web import learning, sessions, world
from vrcatch_web.learning import (
    Dataset,
    LearningDataError,
    ModelFileError,
    Network,
    Scaling,
    Split,
    TrainedModel,
    TrainSettings,
    synthetic_catches,
    train,
)

V_LOW, V_HIGH = np.array([-5.0, -0.8, 1.0]), np.array([-3.5, 0.8, 3.0])


@pytest.fixture(scope="module")
def data() -> tuple[Dataset, Scaling]:
    velocities, tcp = synthetic_catches(700, np.random.default_rng(7), V_LOW, V_HIGH)
    return Dataset.from_arrays(velocities, tcp), Scaling.from_domains(V_LOW, V_HIGH)


@pytest.fixture(scope="module")
def fast_model(data) -> TrainedModel:
    dataset, scaling = data
    return train(dataset, dataset.split(100, seed=1), scaling, TrainSettings(mode="fast", seed=1))


# --------------------------------------------------------------------------- gradients
def test_per_pattern_update_is_the_gradient_of_the_pattern_error() -> None:
    rng = np.random.default_rng(3)
    net = Network(3, 8, 3)
    net.init_parameters(rng)
    x, s = rng.uniform(0.1, 0.9, 3), rng.uniform(0.1, 0.9, 3)
    a, b = net.packed()

    # the hand-written numpy step used by the faithful mode
    lr = 0.2
    a1, b1 = a.copy(), b.copy()
    learning._sgd_presentations(a1, b1, np.append(x, 1.0)[None], s[None], lr)
    step_a, step_b = (a - a1) / lr, (b - b1) / lr

    # torch autograd on the torch twin of the network
    module = net.to_torch()
    y = module(torch.from_numpy(x))
    (0.5 * torch.sum((y - torch.from_numpy(s)) ** 2)).backward()
    grad_a = torch.cat([module.hidden.weight.grad, module.hidden.bias.grad[:, None]], 1).numpy()
    grad_b = torch.cat([module.output.weight.grad, module.output.bias.grad[:, None]], 1).numpy()
    np.testing.assert_allclose(step_a, grad_a, rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(step_b, grad_b, rtol=1e-10, atol=1e-13)

    # central finite differences of E = 1/2 |s - y|^2
    def error(pa: np.ndarray, pb: np.ndarray) -> float:
        return learning.paper_errors(s[None], learning._forward_packed(pa, pb, x[None]))[0]

    eps = 1e-6
    for params, grad, other_first in ((a, step_a, True), (b, step_b, False)):
        numeric = np.zeros_like(params)
        for idx in np.ndindex(params.shape):
            plus, minus = params.copy(), params.copy()
            plus[idx] += eps
            minus[idx] -= eps
            if other_first:
                numeric[idx] = (error(plus, b) - error(minus, b)) / (2 * eps)
            else:
                numeric[idx] = (error(a, plus) - error(a, minus)) / (2 * eps)
        np.testing.assert_allclose(grad, numeric, rtol=1e-6, atol=1e-9)


# --------------------------------------------------------------------------- compiled loops
def _random_problem(seed: int, n_in: int = 3, hidden: int = 8, n: int = 100) -> tuple:
    """A random network and n random scaled patterns: (net, A, B, xb with ones, s, rng)."""
    rng = np.random.default_rng(seed)
    net = Network(n_in, hidden, 3)
    net.init_parameters(rng)
    a, b = net.packed()
    xb = np.hstack([rng.uniform(0.1, 0.9, (n, n_in)), np.ones((n, 1))])
    return net, a, b, xb, rng.uniform(0.1, 0.9, (n, 3)), rng


# the 3-8-3, 6-8-3 and 3-32-3 networks run specialised loops, other sizes the run-time sized one
@pytest.mark.parametrize(("n_in", "hidden"), [(3, 8), (6, 8), (3, 32), (2, 5)])
def test_compiled_per_pattern_loop_matches_the_numpy_reference(n_in, hidden) -> None:
    from vrcatch_web import learning_kernels

    _, a, b, xb, s, rng = _random_problem(11, n_in, hidden)
    order = learning._epoch_orders(rng, len(xb), 20, "shuffled")  # 2,000 presentations
    a_ref, b_ref = a.copy(), b.copy()
    learning._sgd_presentations(a_ref, b_ref, xb[order], s[order], 0.2)
    a0 = a.copy()
    done = learning_kernels.sgd_presentations(a, b, xb, s, order, 0.2, len(xb), -np.inf)
    assert done == order.size == 2000
    assert np.abs(a_ref - a0).max() > 1e-2  # the weights moved: the comparison means something
    np.testing.assert_allclose(a, a_ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(b, b_ref, rtol=0, atol=1e-12)


@pytest.mark.parametrize(("n_in", "hidden"), [(3, 8), (6, 8), (3, 32)])
def test_specialised_batch_loops_give_the_run_time_sized_loops_bits(n_in, hidden) -> None:
    # the sizes with loops of their own (constant trip counts, the input weights transposed)
    # must not change a bit of the training: the same steps through the loop compiled with
    # run-time sizes
    from vrcatch_web import learning_kernels

    _, a, b, xb, s, _ = _random_problem(12, n_in, hidden, n=30)
    a_gen, b_gen = a.copy(), b.copy()
    assert learning_kernels.batch_steps(a, b, xb, s, 300, 0.2, -np.inf) == 300
    learning_kernels._batch(a_gen, b_gen, xb, s, 300, 0.2, -np.inf, n_in + 1, hidden, 3)
    assert np.abs(a - _random_problem(12, n_in, hidden, n=30)[1]).max() > 1e-3  # it trained
    np.testing.assert_array_equal(a, a_gen)
    np.testing.assert_array_equal(b, b_gen)
    # and the early stop: both stop on the same step, with the same weights
    target = learning.paper_errors(s, learning._forward_packed(a, b, xb[:, :-1]))[0]
    a, b = _random_problem(12, n_in, hidden, n=30)[1:3]
    a_gen, b_gen = a.copy(), b.copy()
    done = learning_kernels.batch_steps(a, b, xb, s, 600, 0.2, target)
    assert 0 < done < 600
    assert (
        learning_kernels._batch(a_gen, b_gen, xb, s, 600, 0.2, target, n_in + 1, hidden, 3) == done
    )
    np.testing.assert_array_equal(a, a_gen)
    np.testing.assert_array_equal(b, b_gen)


def test_batch_step_is_gradient_descent_on_the_summed_error() -> None:
    from vrcatch_web import learning_kernels

    net, a, b, xb, s, _ = _random_problem(5, 3, 4, n=7)
    module = net.to_torch()
    x, target = torch.from_numpy(xb[:, :-1]), torch.from_numpy(s)

    def autograd() -> tuple[np.ndarray, np.ndarray]:
        module.zero_grad()
        (0.5 * torch.sum((module(x) - target) ** 2)).backward()  # the paper's E: a sum
        return (
            torch.cat([module.hidden.weight.grad, module.hidden.bias.grad[:, None]], 1).numpy(),
            torch.cat([module.output.weight.grad, module.output.bias.grad[:, None]], 1).numpy(),
        )

    # one step at learning rate 1 is minus the gradient of E over the whole set
    a1, b1 = a.copy(), b.copy()
    assert learning_kernels.batch_steps(a1, b1, xb, s, 1, 1.0, -np.inf) == 1
    grad_a, grad_b = autograd()
    np.testing.assert_allclose(a - a1, grad_a, rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(b - b1, grad_b, rtol=1e-10, atol=1e-13)
    # five steps at the paper's rate: the weights of torch's gradient descent
    a5, b5 = a.copy(), b.copy()
    assert learning_kernels.batch_steps(a5, b5, xb, s, 5, 0.2, -np.inf) == 5
    for _ in range(5):
        grad_a, grad_b = autograd()
        with torch.no_grad():
            for param in module.parameters():
                param -= 0.2 * param.grad
    net.load_torch(module)
    torch_a, torch_b = net.packed()
    assert np.abs(torch_a - a).max() > 1e-3
    np.testing.assert_allclose(a5, torch_a, rtol=0, atol=1e-12)
    np.testing.assert_allclose(b5, torch_b, rtol=0, atol=1e-12)
    # the loop stops before a step once E <= target (E of the current weights)
    e = learning.paper_errors(s, learning._forward_packed(a5, b5, xb[:, :-1]))[0]
    kept = a5.copy()
    assert learning_kernels.batch_steps(a5, b5, xb, s, 10, 0.2, e + 1e-9) == 0
    np.testing.assert_array_equal(a5, kept)


def test_epoch_orders_are_the_per_epoch_permutations() -> None:
    # the epoch unit draws its orders in blocks; they are the presentation unit's, one per epoch
    blocks, single = np.random.default_rng(4), np.random.default_rng(4)
    flat = learning._epoch_orders(blocks, 37, 25, "shuffled")
    expected = np.concatenate([single.permutation(37) for _ in range(25)])
    np.testing.assert_array_equal(flat, expected)
    assert blocks.random() == single.random()  # and leave the generator in the same state
    cyclic = learning._epoch_orders(blocks, 4, 2, "cyclic")
    assert cyclic.tolist() == [0, 1, 2, 3, 0, 1, 2, 3] and cyclic.dtype == np.int64


def test_epoch_unit_is_whole_epochs_of_presentations(data) -> None:
    dataset, scaling = data
    split = dataset.split(100, seed=2)
    by_epoch = train(
        dataset, split, scaling, TrainSettings(ni_unit="epoch", max_iterations=250, seed=3)
    )
    by_presentation = train(
        dataset,
        split,
        scaling,
        TrainSettings(ni_unit="presentation", max_iterations=25_000, seed=3),
    )
    m = by_epoch.metrics
    assert (m.iterations, m.epochs, m.stop_reason) == (250, 250, "max_iterations")
    assert m.history_ni == (100, 200, 250)  # a check every CHECK_INTERVAL epochs, and at the end
    assert learning.CHECK_INTERVAL == 100
    for mine, theirs in zip(
        by_epoch.network.packed(), by_presentation.network.packed(), strict=True
    ):
        np.testing.assert_array_equal(mine, theirs)
    assert by_presentation.metrics.epochs == 250 and m.error == by_presentation.metrics.error
    assert "NI = 250 epochs (faithful)" in by_epoch.summary_markdown()


def test_batch_unit_trains_by_full_batch_steps(data) -> None:
    dataset, scaling = data
    split = dataset.split(100, seed=0)
    model = train(dataset, split, scaling, TrainSettings(max_iterations=2_000))
    m = model.metrics
    assert model.settings.ni_unit == learning.DEFAULT_NI_UNIT == "batch"
    assert (m.iterations, m.epochs, m.stop_reason) == (2_000, 2_000, "max_iterations")
    assert len(m.history_ni) == 20 and m.history_e[-1] < m.history_e[0] / 10
    # the same steps, taken by the kernel directly from the same initial weights
    from vrcatch_web import learning_kernels

    net = Network(3, 8, 3)
    net.init_parameters(np.random.default_rng(model.settings.seed))
    a, b = net.packed()
    x = scaling.scale_inputs(dataset.inputs[split.learn])
    s = np.ascontiguousarray(scaling.scale_outputs(dataset.outputs[split.learn]))
    xb = np.ascontiguousarray(np.hstack([x, np.ones((100, 1))]))
    learning_kernels.batch_steps(a, b, xb, s, 2_000, 0.2, -np.inf)
    np.testing.assert_array_equal(model.network.packed()[0], a)
    assert "NI = 2,000 batch steps (faithful)" in model.summary_markdown()


@pytest.mark.parametrize("unit", ["epoch", "batch"])
def test_target_error_stop_request_and_early_stop_in_every_unit(data, unit) -> None:
    dataset, scaling = data
    split = dataset.split(100, seed=0)
    settings = TrainSettings(ni_unit=unit, max_iterations=20_000, target_error=0.05)
    m = train(dataset, split, scaling, settings).metrics
    assert m.stop_reason == "target_error" and m.error <= 0.05 and 1 < m.iterations < 20_000
    # the target is tested at every epoch or step: one less has not reached it
    free = replace(settings, target_error=None)
    before = train(dataset, split, scaling, replace(free, max_iterations=m.iterations - 1))
    assert before.metrics.error > 0.05
    # progress at every check; a stop request is honoured at the next one
    calls = []
    stopped = train(
        dataset, split, scaling, free, progress=calls.append, should_stop=lambda: len(calls) >= 3
    )
    assert stopped.metrics.stop_reason == "stopped"
    assert [c.iterations for c in calls] == [100, 200, 300]
    assert stopped.metrics.iterations == 3 * learning.CHECK_INTERVAL
    # early stopping (patience in epochs or steps) restores the best validation weights
    small = dataset.split(20, n_validation=50, seed=0)
    patient = replace(free, learning_rate=2.0, early_stop_patience=300, max_iterations=200_000)
    early = train(dataset, small, scaling, patient).metrics
    assert early.stop_reason == "early_stop" and early.iterations < 200_000
    assert early.iterations % learning.CHECK_INTERVAL == 0
    last = train(
        dataset,
        small,
        scaling,
        replace(patient, early_stop_patience=None, max_iterations=early.iterations),
    ).metrics
    assert early.eqm_validation < last.eqm_validation


def test_ni_unit_is_validated_and_kept_in_model_files(data, tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="ni_unit: one of 'presentation', 'epoch', 'batch'"):
        TrainSettings(ni_unit="pass")
    dataset, scaling = data
    model = train(
        dataset, dataset.split(100), scaling, TrainSettings(ni_unit="epoch", max_iterations=3)
    )
    loaded = TrainedModel.load(model.save(tmp_path / "epoch.json"))
    assert loaded.settings == model.settings and loaded.settings.ni_unit == "epoch"
    # files written before the NI unit existed were trained per presentation
    old = model.to_dict()
    del old["training"]["ni_unit"]
    assert TrainedModel.from_dict(old).settings.ni_unit == "presentation"
    bad = model.to_dict()
    bad["training"]["ni_unit"] = "pass"
    with pytest.raises(ModelFileError, match=r"'training' is invalid.*ni_unit"):
        TrainedModel.from_dict(bad)


def test_the_paper_ni_for_a_number_of_trials() -> None:
    assert learning.paper_iterations(100) == learning.PAPER_NI == 86_000
    assert learning.paper_iterations(50) == learning.PAPER_NI_FIFTY == 137_000
    assert learning.paper_iterations(10) == 137_000 and learning.paper_iterations(51) == 86_000
    with pytest.raises(ValueError, match="trials: a positive integer"):
        learning.paper_iterations(0)


def test_commands_that_do_not_train_do_not_load_numba() -> None:
    import subprocess
    import sys

    root = Path(__file__).resolve().parents[1]
    code = (
        "import sys; from vrcatch_web import cli, learning; cli.build_parser().format_help(); "
        "assert learning.__file__.startswith(sys.argv[1]), learning.__file__; "
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('numba', 'llvmlite')))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code, str(root)],
        cwd=root,
        env={**os.environ, "PYTHONPATH": str(root)},
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    )
    assert out.stdout.strip() == "[]"


def test_faithful_training_and_model_files_need_no_torch(tmp_path: Path) -> None:
    """torch takes seconds to import: only fast mode loads it (reproduce and the loop do not)."""
    import subprocess
    import sys

    root = Path(__file__).resolve().parents[1]
    code = (
        "import sys; import numpy as np; from vrcatch_web import learning as L\n"
        "low, high = np.array([-5.0, -0.8, 1.0]), np.array([-3.5, 0.8, 3.0])\n"
        "v, tcp = L.synthetic_catches(60, np.random.default_rng(7), low, high)\n"
        "d, s = L.Dataset.from_arrays(v, tcp), L.Scaling.from_domains(low, high)\n"
        "split = d.split(40, n_test_sets=1, test_size=20, seed=0)\n"
        "m = L.train(d, split, s, L.TrainSettings(max_iterations=50))\n"
        "m.save(sys.argv[1]); p = L.TrainedModel.load(sys.argv[1]).predict(v)\n"
        "assert np.array_equal(p, m.predict(v))\n"
        "print('torch' in sys.modules, m.provenance['software']['torch'])"
    )
    out = subprocess.run(
        [sys.executable, "-c", code, str(tmp_path / "m.json")],
        cwd=root,
        env={**os.environ, "PYTHONPATH": str(root)},
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["False", torch.__version__]  # the provenance still names it


# --------------------------------------------------------------------------- training
def test_faithful_mode_learns_a_smooth_function(data) -> None:
    dataset, scaling = data
    split = dataset.split(100, seed=0)
    settings = TrainSettings(ni_unit="presentation", max_iterations=100)
    untrained = train(dataset, split, scaling, settings)
    model = train(dataset, split, scaling, replace(settings, max_iterations=30_000))
    m = model.metrics
    assert m.iterations == 30_000 and m.epochs == 300 and m.stop_reason == "max_iterations"
    assert m.eqma < 0.04 < untrained.metrics.eqma
    assert all(t < 0.05 for t in m.eqmt) and len(m.eqmt) == 5
    # the paper's definitions: E = 1/2 sum |s - y|^2, EQMA = sqrt(2 E / Na)
    assert m.eqma == pytest.approx(np.sqrt(2 * m.error / 100))
    # metres are the scaled errors times the (isotropic) output scale
    assert m.eqma_m == pytest.approx(m.eqma * scaling.metres_per_unit[0])
    assert list(m.history_ni) == sorted(m.history_ni) and m.history_e[-1] < m.history_e[0]


def test_fast_mode_reaches_a_low_error(fast_model) -> None:
    m = fast_model.metrics
    assert m.eqma < 0.005 and max(m.eqmt) < 0.01
    assert m.eqma_m < 0.015


def test_fast_mode_ni_meets_its_budget_to_within_one_step(data) -> None:
    """NI in fast mode is tested between optimiser steps (review f8: 13 recorded for 7): L-BFGS
    ends at most FAST_NI_OVERSHOOT beyond the budget, Adam exactly at it, and the recorded NI
    is the evaluations made (the progress reports never pass the budget)."""
    dataset, scaling = data
    split = dataset.split(100, n_test_sets=1, test_size=100, seed=0)
    for budget in (1, 7, 50):
        reports: list[learning.TrainProgress] = []
        m = train(
            dataset,
            split,
            scaling,
            TrainSettings(mode="fast", max_iterations=budget),
            progress=reports.append,
        ).metrics
        assert m.stop_reason == "max_iterations"
        assert budget <= m.iterations <= budget + learning.FAST_NI_OVERSHOOT, m.iterations
        assert reports[-1].iterations == min(m.iterations, budget)
    adam = TrainSettings(mode="fast", fast_optimizer="adam", max_iterations=37)
    assert train(dataset, split, scaling, adam).metrics.iterations == 37


def test_fast_mode_stops_at_a_target_eqma(data) -> None:
    dataset, scaling = data
    settings = TrainSettings(mode="fast", fast_target_eqma=0.03, fast_optimizer="adam")
    model = train(dataset, dataset.split(100, seed=0), scaling, settings)
    assert model.metrics.stop_reason == "target_eqma"
    assert 0.02 < model.metrics.eqma <= 0.03


def test_target_error_and_stop_request_end_training(data) -> None:
    dataset, scaling = data
    split = dataset.split(100, seed=0)
    presentations = TrainSettings(ni_unit="presentation")
    model = train(dataset, split, scaling, replace(presentations, target_error=0.2))
    assert model.metrics.stop_reason == "target_error" and model.metrics.error <= 0.2
    assert model.metrics.iterations < learning.PAPER_NI
    calls = []
    model = train(
        dataset,
        split,
        scaling,
        presentations,
        progress=calls.append,
        should_stop=lambda: len(calls) >= 3,
    )
    assert model.metrics.stop_reason == "stopped" and model.metrics.iterations == 300


def test_early_stopping_on_a_validation_set(data) -> None:
    dataset, scaling = data
    split = dataset.split(20, n_validation=50, seed=0)
    settings = TrainSettings(
        ni_unit="presentation", early_stop_patience=5, learning_rate=2.0, max_iterations=200_000
    )
    model = train(dataset, split, scaling, settings)
    assert model.metrics.stop_reason == "early_stop"
    assert model.metrics.eqm_validation is not None
    with pytest.raises(LearningDataError, match="validation"):
        train(dataset, dataset.split(20, seed=0), scaling, settings)


@pytest.mark.parametrize(("unit", "ni"), [("presentation", 2_000), ("epoch", 20), ("batch", 200)])
def test_same_seed_same_model_other_seed_other_model(data, unit, ni) -> None:
    dataset, scaling = data
    split = dataset.split(100, seed=4)
    runs = [
        train(dataset, split, scaling, TrainSettings(ni_unit=unit, max_iterations=ni, seed=seed))
        for seed in (5, 5, 6)
    ]
    np.testing.assert_array_equal(runs[0].network.packed()[0], runs[1].network.packed()[0])
    assert runs[0].metrics.eqmt == runs[1].metrics.eqmt
    assert not np.array_equal(runs[0].network.packed()[0], runs[2].network.packed()[0])


def test_six_input_variant_start_and_velocity() -> None:
    rng = np.random.default_rng(2)
    start = rng.uniform([2.3, -0.2, 0.9], [2.7, 0.2, 1.1], (300, 3))
    velocities = rng.uniform(V_LOW, V_HIGH, (300, 3))
    tcp = np.vstack(
        [
            synthetic_catches(1, np.random.default_rng(i), v, v, p)[1]
            for i, (p, v) in enumerate(zip(start, velocities, strict=True))
        ]
    )
    dataset = Dataset.from_arrays(np.hstack([start, velocities]), tcp)
    assert dataset.input_names == ("px", "py", "pz", "vx", "vy", "vz")
    scaling = Scaling.from_domains(np.r_[[2.3, -0.2, 0.9], V_LOW], np.r_[[2.7, 0.2, 1.1], V_HIGH])
    model = train(dataset, dataset.split(200, n_test_sets=1), scaling, TrainSettings(mode="fast"))
    assert model.network.sizes == (6, 8, 3)
    assert model.predict(dataset.inputs[:5]).shape == (5, 3)
    assert model.metrics.eqmt[0] < 0.02
    with pytest.raises(ValueError, match=r"\(N, 6\)"):
        model.predict(velocities[:5])


# --------------------------------------------------------------------------- data and splits
def test_splits_follow_the_paper_and_nest() -> None:
    dataset = Dataset.from_arrays(*synthetic_catches(650, np.random.default_rng(0), V_LOW, V_HIGH))
    hundred = dataset.split(100, seed=9)
    fifty = dataset.split(50, seed=9)
    assert hundred.learn.size == 100 and [t.size for t in hundred.tests] == [100] * 5
    every = np.concatenate([hundred.learn, *hundred.tests])
    assert np.unique(every).size == 600  # disjoint sets
    np.testing.assert_array_equal(fifty.learn, hundred.learn[:50])  # 50 of the 100 trials
    for a, b in zip(fifty.tests, hundred.tests, strict=True):
        np.testing.assert_array_equal(a, b)
    assert not np.array_equal(dataset.split(100, seed=10).learn, hundred.learn)


def test_a_split_built_in_code_is_checked_as_one_read_from_a_file(data) -> None:
    """Negative indices (numpy wraps -1 round to the last pair), floats, a set shared by two
    roles and a validation index beyond the data were accepted by train (review f4)."""
    dataset, scaling = data
    good = dataset.split(100, n_test_sets=1, test_size=100, n_validation=20, seed=0)
    cases = [
        ((0, np.array([-1, *good.learn[1:]]), good.tests), r"split\.learn: negative index -1"),
        ((0, good.learn, (good.learn.copy(),)), "learning, test and validation sets overlap"),
        ((0, good.learn, good.tests, good.tests[0][:5]), "sets overlap"),
        ((0, good.learn.astype(float), good.tests), r"split\.learn: must be a list of integer"),
        ((0, good.learn, [[1.5]]), r"split\.tests\[0\]: must be a list of integer"),
        ((0, good.learn, good.tests, [True]), r"split\.validation: must be a list of integer"),
        ((True, good.learn, good.tests), r"split\.seed: must be an integer"),
    ]
    for args, message in cases:
        with pytest.raises(LearningDataError, match=message):
            Split(*args)
    # the same words from a model file
    np.testing.assert_array_equal(Split.from_dict(good.to_dict()).validation, good.validation)
    with pytest.raises(LearningDataError, match=r"split\.learn: negative index -2"):
        Split.from_dict({**good.to_dict(), "learn": [-2, 3]})
    # bounds need the data: train and learners.fit check every set, the validation set too
    beyond = Split(0, good.learn, good.tests, np.array([len(dataset) + 9]))
    settings = TrainSettings(max_iterations=10, early_stop_patience=1)
    with pytest.raises(LearningDataError, match=rf"split\.validation: index {len(dataset) + 9}"):
        train(dataset, beyond, scaling, settings)
    beyond = Split(0, good.learn, (np.array([len(dataset)]),))
    with pytest.raises(LearningDataError, match=rf"split\.tests\[0\]: index {len(dataset)} beyond"):
        train(dataset, beyond, scaling, TrainSettings(max_iterations=10))


@pytest.mark.parametrize(
    ("inputs", "outputs", "message"),
    [
        (np.ones((4, 2)), np.ones((4, 3)), r"inputs: expected shape \(N, 3\) or \(N, 6\)"),
        (np.ones((4, 3)), np.ones((4, 2)), r"outputs: expected shape \(N, 3\), got \(4, 2\)"),
        (np.ones(3), np.ones(3), r"inputs: expected shape"),
        ([[1, 2, np.nan], [1, 2, 3]], np.ones((2, 3)), r"inputs: 1 row\(s\) with NaN.*\[0\]"),
        (np.eye(3), [[1, 2, 3], [0, np.inf, 0], [0, 0, 0]], r"outputs: 1 row\(s\) .*\[1\]"),
        (np.eye(3), np.ones((2, 3)), "differ in length: 3 vs 2"),
        ([[1, 2, 3], [4, 5, 6], [1, 2, 3]], np.ones((3, 3)), r"rows \[0, 2\] are identical"),
        (np.zeros((0, 3)), np.zeros((0, 3)), "no pairs"),
        ([["a", "b", "c"]], np.ones((1, 3)), r"inputs\[0\]\[0\] must be a number, got str 'a'"),
        # ragged rows were numpy's error, text numbers were converted (review f13)
        (
            [[-4.0, 0.0, 3.0], [-4.0, 0.1]],
            np.ones((2, 3)),
            "inputs must be a regular array, its rows differ in length",
        ),
        ([["-4.0", "0", "3"]], [[0.5, 0.0, 1.0]], r"inputs\[0\]\[0\] must be a number, got str"),
        ([[-4.0, 0.0, 3.0]], [[0.5, True, 1.0]], r"outputs\[0\]\[1\] must be a number, got bool"),
        ([[-4.0, 0.0, 3.0]], [[0.5, 0.0, None]], r"outputs\[0\]\[2\] must be a number"),
    ],
)
def test_bad_data_is_refused_with_a_clear_error(inputs, outputs, message) -> None:
    with pytest.raises(LearningDataError, match=message):
        Dataset.from_arrays(inputs, outputs)


def test_too_few_catches_says_how_many(data) -> None:
    dataset = Dataset.from_arrays(*synthetic_catches(250, np.random.default_rng(1), V_LOW, V_HIGH))
    with pytest.raises(LearningDataError, match=r"has 250, the split needs 600 \(100 learning"):
        dataset.split(100)


def test_data_outside_the_domains_is_refused(data) -> None:
    dataset, _ = data
    narrow = Scaling.from_domains(V_LOW, V_HIGH - [0, 0, 1.0])
    with pytest.raises(LearningDataError, match=r"inputs: .* outside the domain.*axis 2"):
        train(dataset, dataset.split(100), narrow, TrainSettings(max_iterations=10))


def test_scaling_maps_the_domains_into_the_sigmoid_range() -> None:
    scaling = Scaling.from_domains(V_LOW, V_HIGH)
    np.testing.assert_allclose(
        scaling.scale_inputs(np.stack([V_LOW, V_HIGH])), [[0.1] * 3, [0.9] * 3]
    )
    low, high = learning.workspace_bounds()
    corners = scaling.scale_outputs(np.stack([low, high]))
    assert corners.min() >= 0.1 - 1e-12 and corners.max() <= 0.9 + 1e-12
    p = np.array([[0.3, -0.2, 0.8]])
    np.testing.assert_allclose(scaling.unscale_outputs(scaling.scale_outputs(p)), p)
    # a fixed coordinate (zero-width domain) maps to the middle
    fixed = Scaling.from_domains([1.0, 0, 0], [1.0, 1, 1])
    assert fixed.scale_inputs(np.array([1.0, 0.5, 0.5]))[0] == pytest.approx(0.5)


# --------------------------------------------------------------------------- output domain
def _reachable_flight_points(velocity: np.ndarray, scenario) -> np.ndarray:
    """Every physics-step sample of these flights (before landing) the tcp can reach."""
    from vrcatch_web import kinematics

    t_land = world.landing_time(scenario.start, velocity, scenario)
    times = scenario.physics_dt * np.arange(int(t_land.max() / scenario.physics_dt) + 1)
    points, _ = world.simulate_flight(scenario.start, velocity, times, scenario)
    points = points[times[None, :] <= t_land[:, None]]
    return points[kinematics.reachable(points, model=scenario.kinematic_model)]


def test_trajectory_output_domain_covers_every_crossable_reachable_point() -> None:
    scenario = world.DEFAULT_SCENARIO
    low, high = learning.trajectory_output_bounds(scenario)
    # deterministic and cached: the same box again, and again from scratch
    again = learning.trajectory_output_bounds(scenario)
    np.testing.assert_array_equal(low, again[0])
    learning._OUTPUT_BOUNDS_CACHE.clear()
    np.testing.assert_array_equal(high, learning.trajectory_output_bounds(scenario)[1])
    # inside the torus box, and tighter than it (floor and reach limit the height)
    t_low, t_high = learning.workspace_bounds(scenario.kinematic_model)
    assert np.all(low >= t_low) and np.all(high <= t_high)
    assert high[2] - low[2] < 0.7 * (t_high[2] - t_low[2])
    assert low[2] >= scenario.floor_z + scenario.ball_radius - scenario.detection_radius - 0.011
    # random trajectories of the velocity box (not on the internal grid): every reachable
    # sample is inside, with room for the detection radius around it
    velocity = np.random.default_rng(11).uniform(
        scenario.velocity_min, scenario.velocity_max, (300, 3)
    )
    points = _reachable_flight_points(velocity, scenario)
    assert len(points) > 1000
    # (an axis clipped to the torus box has no room to spare: there the box itself must hold)
    radius = scenario.detection_radius
    inner_low = np.where(np.isclose(low, t_low), t_low, low + radius)
    inner_high = np.where(np.isclose(high, t_high), t_high, high - radius)
    assert np.all(points >= inner_low - 1e-9) and np.all(points <= inner_high + 1e-9)


def test_trajectory_output_domain_shrinks_with_the_velocity_box() -> None:
    scenario = world.DEFAULT_SCENARIO
    data = scenario.to_dict()
    data["velocity_min"] = [-4.0, -0.2, 3.0]
    data["velocity_max"] = [-3.5, 0.2, 3.5]
    narrow = world.Scenario.from_dict(data)
    low, high = learning.trajectory_output_bounds(scenario)
    n_low, n_high = learning.trajectory_output_bounds(narrow, grid=9)
    assert np.all(n_low >= low - 1e-9) and np.all(n_high <= high + 1e-9)
    assert n_high[1] - n_low[1] < 0.6 * (high[1] - low[1])  # vy +-0.2 instead of +-1
    # a box of throws that never come near the robot has no output domain
    data["velocity_min"], data["velocity_max"] = [1.0, -0.1, 1.0], [2.0, 0.1, 2.0]
    with pytest.raises(LearningDataError, match="no trajectory"):
        learning.trajectory_output_bounds(world.Scenario.from_dict(data), grid=3)


def test_domains_for_builds_either_output_domain() -> None:
    velocities, _ = synthetic_catches(20, np.random.default_rng(1), V_LOW, V_HIGH)
    dataset = Dataset.from_arrays(velocities, np.tile([0.6, 0.0, 0.7], (20, 1)))
    scenario = world.DEFAULT_SCENARIO
    tight = learning.domains_for(dataset, scenario)
    assert tight.output_domain == "trajectories"
    np.testing.assert_allclose(
        np.stack([tight.output_low, tight.output_high]),
        np.stack(learning.trajectory_output_bounds(scenario)),
    )
    cube = learning.domains_for(dataset, scenario, output_domain="torus")
    assert cube.output_domain == "torus"
    np.testing.assert_allclose(cube.metres_per_unit, 2.262 / 0.8 * np.ones(3), atol=1e-3)
    assert np.all(tight.metres_per_unit <= cube.metres_per_unit + 1e-12)
    iso = learning.domains_for(dataset, scenario, isotropic_outputs=True)
    assert np.ptp(iso.metres_per_unit) < 1e-12
    with pytest.raises(ValueError, match="output_domain: one of"):
        learning.domains_for(dataset, scenario, output_domain="sphere")


def test_domains_for_six_inputs_spans_the_starts_of_the_data() -> None:
    """A scenario has one start; a 6-input dataset's varying starts must keep their spread."""
    rng = np.random.default_rng(2)
    velocities, _ = synthetic_catches(20, rng, V_LOW, V_HIGH)
    scenario = world.DEFAULT_SCENARIO
    starts = scenario.start + rng.uniform(-0.3, 0.3, (20, 3))
    dataset = Dataset.from_arrays(
        np.hstack([starts, velocities]), np.tile([0.6, 0.0, 0.7], (20, 1))
    )
    scaling = learning.domains_for(dataset, scenario)
    both = np.vstack([scenario.start, starts])
    np.testing.assert_allclose(scaling.input_low[:3], both.min(axis=0))
    np.testing.assert_allclose(scaling.input_high[:3], both.max(axis=0))
    scaled = scaling.scale_inputs(dataset.inputs)[:, :3]
    assert np.all(np.ptp(scaled, axis=0) > 0.5)  # not collapsed onto the middle of the range
    assert np.all((scaled >= 0.1 - 1e-12) & (scaled <= 0.9 + 1e-12))


def test_simulated_catches_lie_inside_the_output_domain() -> None:
    """The domain is computed without the demonstrations, yet holds every catch they make."""
    from vrcatch_web import experiments

    low, high = learning.trajectory_output_bounds()
    for seed in (0, 1):
        demos = experiments.fast_demonstrations(150, seed=seed)
        tcp = demos.catch_tcp[demos.caught]
        assert np.all(tcp >= low) and np.all(tcp <= high)


# --------------------------------------------------------------------------- model files
def test_format_1_model_files_still_load(fast_model, tmp_path: Path) -> None:
    old = fast_model.to_dict()
    assert old["format_version"] == learning.FORMAT_VERSION == 2
    assert old["scaling"]["output_domain"] == fast_model.scaling.output_domain
    old["format_version"] = 1
    del old["scaling"]["output_domain"]
    (tmp_path / "v1.json").write_text(json.dumps(old))
    loaded = TrainedModel.load(tmp_path / "v1.json")
    assert loaded.scaling.output_domain == "unrecorded"
    velocities = np.random.default_rng(0).uniform(V_LOW, V_HIGH, (10, 3))
    np.testing.assert_array_equal(loaded.predict(velocities), fast_model.predict(velocities))
    # version 2 must say where its output box came from; newer versions are refused
    missing = fast_model.to_dict()
    del missing["scaling"]["output_domain"]
    (tmp_path / "v2.json").write_text(json.dumps(missing))
    with pytest.raises(ModelFileError, match=r"'scaling\.output_domain' is missing"):
        TrainedModel.load(tmp_path / "v2.json")
    newer = fast_model.to_dict()
    newer["format_version"] = 3
    (tmp_path / "v3.json").write_text(json.dumps(newer))
    with pytest.raises(ModelFileError, match=r"reads 1 and 2 \(written by a newer"):
        TrainedModel.load(tmp_path / "v3.json")


def test_a_model_trained_with_whole_float_counts_saves_and_loads(data, tmp_path: Path) -> None:
    """Counts given as whole floats in code (a study's parameters) are written as JSON integers,
    so the file passes the loader's strict integer check."""
    dataset, scaling = data
    settings = TrainSettings(mode="fast", max_iterations=20.0, hidden=8.0, seed=np.int64(3))
    assert isinstance(settings.max_iterations, int) and isinstance(settings.seed, int)
    model = train(dataset, dataset.split(100, seed=3), scaling, settings)
    loaded = TrainedModel.load(model.save(tmp_path / "whole.json"))
    assert loaded.settings == settings
    # a file written before the counts were kept as integers holds 20.0: still read, as 20
    data = json.loads((tmp_path / "whole.json").read_text())
    data["training"].update(max_iterations=20.0, hidden=8.0, seed=3.0)
    (tmp_path / "old.json").write_text(json.dumps(data))
    assert TrainedModel.load(tmp_path / "old.json").settings == settings
    for bad in (math.inf, math.nan, 2.5, True):  # inf raised a bare OverflowError
        with pytest.raises(ValueError, match="early_stop_patience: positive integer"):
            TrainSettings(early_stop_patience=bad)


def test_saved_and_loaded_model_predicts_identically(fast_model, tmp_path: Path) -> None:
    path = fast_model.save(tmp_path / "models" / "m.json")
    data = json.loads(path.read_text())
    assert data["format"] == "vrcatch_web.model" and data["architecture"]["hidden"] == 8
    assert data["provenance"]["software"]["vrcatch_web"]
    loaded = TrainedModel.load(path)
    velocities = np.random.default_rng(0).uniform(V_LOW, V_HIGH, (50, 3))
    np.testing.assert_array_equal(loaded.predict(velocities), fast_model.predict(velocities))
    assert loaded.predict(velocities[0]).shape == (3,)
    assert loaded.metrics == fast_model.metrics
    np.testing.assert_array_equal(loaded.split.learn, fast_model.split.learn)


def _corrupt(data: dict, change) -> dict:
    data = json.loads(json.dumps(data))
    change(data)
    return data


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda d: d.update(format="something"), "'format' is 'something'"),
        (lambda d: d.update(format_version=99), "'format_version' is 99"),
        (lambda d: d.pop("scaling"), "missing or non-object field 'scaling'"),
        (
            lambda d: d["architecture"].update(hidden=9),
            r"'weights.hidden.weight' has shape \(8, 3\)",
        ),
        (
            lambda d: d["architecture"].update(inputs="3"),
            "'architecture.inputs' must be a positive",
        ),
        (
            lambda d: d["weights"]["output.bias"].append(0.0),
            r"'weights.output.bias' has shape \(4,\)",
        ),
        (
            lambda d: d["weights"]["hidden.bias"].__setitem__(0, "x"),
            r"weights\.hidden\.bias\[0\] must be a number, got str 'x'",
        ),
        # text numbers, booleans, whole floats for counts and negative errors were converted
        # and loaded (review f2): each is refused, naming the field
        (
            lambda d: d["weights"]["hidden.bias"].__setitem__(2, "0.5"),
            r"weights\.hidden\.bias\[2\] must be a number, got str '0.5'",
        ),
        (
            lambda d: d["weights"].update({"output.bias": [True, False, True]}),
            r"weights\.output\.bias\[0\] must be a number, got bool True",
        ),
        (
            lambda d: d["weights"]["hidden.weight"][1].__setitem__(0, None),
            r"weights\.hidden\.weight\[1\]\[0\] must be a number, got NoneType",
        ),
        (
            lambda d: d["scaling"].update(input_low=[str(v) for v in d["scaling"]["input_low"]]),
            r"'scaling' is invalid \(scaling\.input_low\[0\] must be a number, got str",
        ),
        (
            lambda d: d["scaling"]["output_high"].__setitem__(1, False),
            r"scaling\.output_high\[1\] must be a number, got bool",
        ),
        (lambda d: d["scaling"].update(low="0.1"), r"'scaling' is invalid \(low must be a number"),
        (lambda d: d["scaling"].update(high=True), r"'scaling' is invalid \(high must be a number"),
        (
            lambda d: d["training"].update(learning_rate=True),
            r"'training' is invalid \(learning_rate must be a number, got bool",
        ),
        (
            lambda d: d["training"].update(learning_rate="0.2"),
            r"'training' is invalid \(learning_rate must be a number, got str",
        ),
        (
            lambda d: d["training"].update(early_stop_patience=2.5),
            r"'training' is invalid \(early_stop_patience must be a whole number, got float 2.5",
        ),
        (
            lambda d: d["training"].update(hidden=8.5),
            r"'training' is invalid \(hidden must be a whole number, got float 8.5",
        ),
        (
            lambda d: d["training"].update(max_iterations=True),
            r"'training' is invalid \(max_iterations must be an integer, got bool",
        ),
        (
            lambda d: d["metrics"].update(eqma=-3.0),
            r"'metrics' is invalid \(eqma must be >= 0, got -3.0",
        ),
        (
            lambda d: d["metrics"]["eqmt"].__setitem__(1, -0.1),
            r"'metrics' is invalid \(eqmt\[1\] must be >= 0",
        ),
        (
            lambda d: d["metrics"].update(iterations=2.0),
            r"'metrics' is invalid \(iterations must be an integer, got float",
        ),
        (lambda d: d.update(format_version=2.0), r"'format_version' is 2\.0, this software reads"),
        (lambda d: d["scaling"].update(input_low=[0, 0]), "'scaling' is invalid"),
        (lambda d: d["training"].update(mode="slow"), "'training' is invalid"),
        (lambda d: d["training"].update(bogus=1), r"unknown setting\(s\) \['bogus'\]"),
        (
            lambda d: d["scaling"].update(output_low=[0, 0], output_high=[1, 1]),
            "'scaling' is for 3",
        ),
        (lambda d: d["split"].update(learn=[1.7, 2.2]), r"split\.learn: must be a list of integer"),
        (lambda d: d["split"].update(tests="12"), r"split\.tests: must be a list"),
        (
            lambda d: d["split"].update(learn=d["split"]["tests"][0]),
            "learning, test and validation sets overlap",
        ),
        # these raised OverflowError or loaded, and broke the Train tab's Load without a word
        (lambda d: d["training"].update(max_iterations=float("inf")), "'training' is invalid"),
        (
            lambda d: d["training"].update(seed="x"),
            r"'training' is invalid \(seed must be an integer",
        ),
        (lambda d: d["split"].update(learn=[10**30]), "'split' is invalid"),
        (lambda d: d["metrics"].update(eqma="x"), r"'metrics' is invalid \(eqma must be a number"),
        (lambda d: d["metrics"].update(error=None), r"'metrics' is invalid \(error must be a"),
        (lambda d: d["metrics"]["eqmt"].append(0.1), "eqmt has 6 test sets and eqmt_m 5"),
        (
            lambda d: (d["metrics"]["eqmt"].append(0.1), d["metrics"]["eqmt_m"].append(0.1)),
            "'metrics.eqmt' has 6 test sets, 'split.tests' 5",
        ),
        (lambda d: d["metrics"].update(history_ni=[float("inf")]), "'metrics' is invalid"),
    ],
)
def test_malformed_model_files_are_refused(fast_model, tmp_path: Path, change, message) -> None:
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(_corrupt(fast_model.to_dict(), change)))
    with pytest.raises(ModelFileError, match=message) as info:
        TrainedModel.load(path)
    assert str(path) in str(info.value)


def test_unreadable_model_files_are_refused(fast_model, tmp_path: Path) -> None:
    whole = json.dumps(fast_model.to_dict())
    (tmp_path / "cut.json").write_text(whole[: len(whole) // 2])
    with pytest.raises(ModelFileError, match=r"cut\.json: not valid JSON"):
        TrainedModel.load(tmp_path / "cut.json")
    (tmp_path / "nan.json").write_text(
        whole.replace('"hidden.bias": [', '"hidden.bias": [NaN, ', 1)
    )
    with pytest.raises(ModelFileError, match=r"hidden\.bias"):
        TrainedModel.load(tmp_path / "nan.json")
    with pytest.raises(ModelFileError, match="cannot read"):
        TrainedModel.load(tmp_path / "absent.json")
    (tmp_path / "list.json").write_text("[1, 2]")
    with pytest.raises(ModelFileError, match="not a JSON object"):
        TrainedModel.load(tmp_path / "list.json")


# --------------------------------------------------------------------------- sessions and CLI
def _record_session(sessions_dir: Path, name: str, n: int, seed: int) -> None:
    """A real session on disk: n caught throws with a smooth catch rule (first reachable point)."""
    scenario = world.DEFAULT_SCENARIO
    throws = world.sample_throws(np.random.default_rng(seed), n, scenario)
    t_catch = np.minimum(
        world.first_reachable_time(throws.start, throws.velocity, scenario) + 0.05,
        world.landing_time(throws.start, throws.velocity, scenario),
    )
    tcp = world.ballistic_position(throws.start, throws.velocity, t_catch, scenario.gravity)
    series = {
        "t": np.array([0.0]),
        "ball": np.zeros((1, 3)),
        "hand": np.zeros((1, 3)),
        "grip": np.zeros(1),
        "q": np.zeros((1, 6)),
    }
    with sessions.SessionWriter.create(
        name, meta={"scenario": scenario.to_dict(), "input": "simulated"}, sessions_dir=sessions_dir
    ) as writer:
        for i in range(n):
            writer.append(
                sessions.ThrowRecord(
                    id=i,
                    seed=int(throws.seeds[i]),
                    start=throws.start[i],
                    velocity=throws.velocity[i],
                    outcome="caught",
                    catch_time=float(t_catch[i]),
                    catch_tcp=tcp[i],
                    time_scale=1.0,
                    series=series,
                )
            )


@pytest.fixture(scope="module")
def sessions_dir(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("sessions")
    _record_session(folder, "demo-a", 400, seed=1)
    _record_session(folder, "demo-b", 250, seed=2)
    return folder


def test_dataset_from_sessions_records_provenance(sessions_dir: Path) -> None:
    dataset = Dataset.from_sessions(["demo-a", "demo-b"], sessions_dir=sessions_dir)
    assert len(dataset) == 650 and [s.catches for s in dataset.sources] == [400, 250]
    digest = hashlib.sha256((sessions_dir / "demo-a" / "throws.jsonl").read_bytes())
    assert dataset.sources[0].throws_sha256 == digest.hexdigest()
    scaling = learning.domains_for(dataset)
    np.testing.assert_allclose(scaling.input_low, world.DEFAULT_SCENARIO.velocity_min)
    with pytest.raises(LearningDataError, match="has 400, the split needs 600"):
        Dataset.from_sessions(["demo-a"], sessions_dir=sessions_dir).split(100)
    six = Dataset.from_sessions(["demo-b"], sessions_dir=sessions_dir, include_start=True)
    assert six.inputs.shape == (250, 6)


def test_cli_trains_and_writes_a_model(sessions_dir: Path, tmp_path: Path, capsys) -> None:
    from vrcatch_web import cli
    from vrcatch_web.cli import main

    out = tmp_path / "cli.json"
    argv = [
        "train",
        "--session",
        "demo-a",
        "--session",
        "demo-b",
        "--sessions-dir",
        str(sessions_dir),
    ]
    code = main([*argv, "--mode", "fast", "--seed", "3", "--out", str(out)])
    assert code == 0
    printed = capsys.readouterr().out
    assert "test5 (EQMT)" in printed and "learn. (EQMA)" in printed
    model = TrainedModel.load(out)
    assert [s["name"] for s in model.provenance["sessions"]] == ["demo-a", "demo-b"]
    assert model.split.seed == 3 and model.settings.mode == "fast"
    assert model.metrics.eqma_m < 0.05
    assert model.settings.max_iterations == learning.FAST_MAX_EVALUATIONS
    code = main([*argv[:3], "--sessions-dir", str(sessions_dir), "--out", str(out)])
    err = " ".join(capsys.readouterr().err.split())  # rich wraps the line
    assert code == 2 and "the data has 400, the split needs 600" in err
    assert "lower --trials, --test-sets or --test-size" in err
    assert "--trials 100 leaves room for 3 test set(s) of 100" in err
    # faithful mode: the paper's NI for the number of trials (as reproduce), in the unit asked
    code = main(
        [*argv, "--trials", "50", "--ni-unit", "epoch", "--target-error", "1e9", "--out", str(out)]
    )
    assert code == 0
    printed = " ".join(capsys.readouterr().out.split())
    model = TrainedModel.load(out)
    assert model.settings.max_iterations == learning.paper_iterations(50) == 137_000
    assert model.settings.ni_unit == "epoch" and model.metrics.iterations == 1
    assert "NI = 1 epochs (faithful)" in printed
    parser = cli.build_parser()
    assert parser.parse_args([*argv[:3]]).ni_unit == learning.DEFAULT_NI_UNIT
    helps = {
        name: " ".join(sub.format_help().split())
        for name, sub in parser._subparsers._group_actions[0].choices.items()
        if name in ("train", "reproduce")
    }
    for text in helps.values():
        assert "86,000 for 100" in text and "137,000 for 50" in text
    # reproduce offers the same units
    reproduce_unit = next(
        a
        for a in parser._subparsers._group_actions[0].choices["reproduce"]._actions
        if a.dest == "ni_unit"
    )
    assert tuple(reproduce_unit.choices) == learning.NI_UNITS


def test_too_few_catches_advice_names_what_to_change() -> None:
    short = learning.NotEnoughCatchesError(60, 600, "100 learning + 5 test sets of 100")
    assert str(short).endswith("; record more catches or ask for fewer")
    cli = str(learning.split_advice(short, 100, 100))
    assert cli.startswith("not enough catches: the data has 60, the split needs 600")
    assert "lower --trials, --test-sets or --test-size (--trials must be below the 60" in cli
    tab = str(learning.split_advice(short, 50, 100, ("Trials", "Test sets", None)))
    assert "lower Trials or Test sets (Trials 50 leaves room for 0 test set(s) of 100)" in tab
    flags = str(learning.split_advice(short, 50, 100))
    assert "room for 0 test set(s) of 100, or for one with --test-size 10" in flags


# --------------------------------------------------------------------------- the Train tab
def test_cli_train_refuses_an_out_path_it_cannot_write_before_training(
    sessions_dir: Path, tmp_path: Path, capsys
) -> None:
    from vrcatch_web.cli import main

    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder\n")
    argv = ["train", "--session", "demo-a", "--session", "demo-b", "--mode", "fast"]
    argv += ["--sessions-dir", str(sessions_dir)]
    for out, reason in ((blocker / "m.json", "cannot write there"), (tmp_path, "is a folder")):
        assert main([*argv, "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert f"--out {out}: {reason}" in err, err
        assert "catches from" not in err  # refused before training started
    assert blocker.read_text() == "not a folder\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a-file"]  # no temporary file left
    for target in ("nan", "inf", "-1"):  # once crashed writing the model, after the training
        assert main([*argv, "--target-error", target, "--out", str(tmp_path / "t.json")]) == 2
        err = " ".join(capsys.readouterr().err.split())
        assert "target_error: a finite number >= 0 or None" in err, err
        assert "catches from" not in err
    assert not (tmp_path / "t.json").exists()


def test_cli_train_warns_that_the_batch_unit_grows_with_a_large_learning_set(
    sessions_dir: Path, tmp_path: Path, capsys
) -> None:
    from vrcatch_web.cli import main

    argv = ["train", "--session", "demo-a", "--session", "demo-b", "--max-iterations", "1"]
    argv += ["--sessions-dir", str(sessions_dir), "--test-sets", "1"]
    for trials, unit, warned in (
        (150, "batch", True),
        (100, "batch", False),
        (150, "epoch", False),
    ):
        out = tmp_path / f"{trials}-{unit}.json"
        assert main([*argv, "--trials", str(trials), "--ni-unit", unit, "--out", str(out)]) == 0
        err = " ".join(capsys.readouterr().err.split())
        assert ("--trials 150 with --ni-unit batch" in err) == warned, err


def test_max_ni_typed_after_trials_is_kept_when_the_trials_callback_runs_late(
    sessions_dir, tmp_path
) -> None:
    """viser stores a client's value as its message arrives and runs ``on_update`` later, in a
    thread pool.  Trials then Max NI typed quickly: the Trials callback, run after both
    arrived, must not put the paper's NI back over the operator's number (the field shows the
    operator's).  Both messages go through viser's own handler; without a connected client it
    stores them and runs no callback, so the test runs the late callback itself."""
    import asyncio

    from viser import _messages

    with train_tab_on_a_server(sessions_dir, tmp_path / "models") as (server, panel):

        def arrive(handle, value) -> None:
            message = _messages.GuiUpdateMessage(handle._impl.uuid, {"value": value})
            coroutine = server.gui._handle_gui_updates("no-such-client", message)
            asyncio.run_coroutine_threadsafe(coroutine, server.gui._event_loop).result(WAIT)

        arrive(panel.trials, 6)
        time.sleep(0.01)  # the two arrivals' clock readings apart
        arrive(panel.max_iterations, 2000)
        assert (panel.trials.value, panel.max_iterations.value) == (6, 2000)
        panel._follow_trials()  # the Trials callback, late
        assert panel.max_iterations.value == 2000
        # Max NI edited first, then Trials: the paper's NI for the new trials follows
        arrive(panel.max_iterations, 3000)
        time.sleep(0.01)
        arrive(panel.trials, 50)
        panel._follow_trials()
        assert panel.max_iterations.value == 137_000


def test_train_tab_trains_saves_and_loads_on_a_real_viser_server(sessions_dir, tmp_path) -> None:
    from vrcatch_web.app.train_tab import build_train_tab

    loaded: list[TrainedModel] = []
    with train_tab_on_a_server(sessions_dir, tmp_path / "models", loaded.append) as (
        server,
        panel,
    ):
        assert set(panel.session_boxes) == {"demo-a", "demo-b"}
        for box in panel.session_boxes.values():
            box.value = True
        # Max NI follows the paper's NI for the number of trials
        assert panel.ni_unit.value == learning.DEFAULT_NI_UNIT
        assert tuple(panel.ni_unit.options) == learning.NI_UNITS
        panel.trials.value = 50
        assert panel.max_iterations.value == 137_000
        panel.trials.value = 100
        assert panel.max_iterations.value == 86_000
        panel.mode.value = "fast"
        panel.seed.value = 2
        panel.start_training()
        assert panel.wait(WAIT), "training did not finish"
        assert panel.error is None, panel.error
        assert loaded and loaded[-1] is panel.model
        assert "test5" in panel.results.content and "EQMA" in panel.results.content
        assert panel.progress.value == 100
        x, e = panel.loss_plot.data
        assert len(x) == len(e) >= 2 and e[-1] < e[0]

        panel.model_name.value = "panel-model"
        path = panel.save_model()
        assert path == tmp_path / "models" / "panel-model.json" and path.exists()
        panel.load_model("panel-model.json")
        assert len(loaded) == 2
        velocities = np.array([[-4.0, 0.1, 3.0]])
        np.testing.assert_array_equal(loaded[-1].predict(velocities), loaded[0].predict(velocities))

        # faithful training in the background thread, stopped from the panel once it reports
        panel.mode.value = "faithful"
        panel.ni_unit.value = "epoch"
        panel.max_iterations.value = 5_000_000
        panel.start_training()
        wait_for(  # it is training: the status line reports its progress
            lambda: "(faithful): E = " in panel.status.content,
            what="the faithful training to report progress",
        )
        assert "epochs (faithful): E = " in panel.status.content, panel.status.content
        panel.stop_training()
        assert panel.wait(WAIT)
        assert panel.model.metrics.stop_reason == "stopped"
        assert panel.model.settings.ni_unit == "epoch"
        assert 0 < panel.model.metrics.iterations < 5_000_000
        assert "epochs (faithful)" in panel.results.content

        # another learner from the Learner dropdown: trained, used, saved and loaded back
        from vrcatch_web import learners

        assert tuple(panel.learner.options) == learners.LEARNERS
        panel.learner.value = "knn"
        panel.start_training()
        assert panel.wait(WAIT) and panel.error is None, panel.error
        assert isinstance(loaded[-1], learners.KNNModel) and loaded[-1] is panel.model
        assert "nearest neighbours" in panel.results.content
        panel.model_name.value = "panel-knn"
        panel.save_model()
        panel.load_model("panel-knn.json")
        assert isinstance(loaded[-1], learners.KNNModel)
        np.testing.assert_array_equal(
            loaded[-1].predict(velocities), loaded[-2].predict(velocities)
        )
        panel.learner.value = "paper"

        # too few catches for the split: the message names the tab's fields
        panel.trials.value = 600
        panel.start_training()
        assert panel.wait(60)
        assert "the data has 650, the split needs 1100" in panel.error
        assert "lower Trials or Test sets (Trials 600 leaves room for 0 test set(s)" in panel.error

        # a second Train tab (the builder enters the tab it is given) lists the same models
        second = build_train_tab(
            server,
            server.gui.add_tab_group().add_tab("Train 2"),
            sessions_dir=sessions_dir,
            models_dir=tmp_path / "models",
            on_model_loaded=loaded.append,
        )
        assert "panel-model.json" in second.model_files.options

        # nothing chosen -> a clear message, no thread
        for box in panel.session_boxes.values():
            box.value = False
        panel.start_training()
        assert panel.wait(5) and "choose at least one session" in panel.status.content
        assert threading.active_count() < 50


def test_train_tab_shows_the_progress_of_the_other_networks(sessions_dir, tmp_path) -> None:
    """The wide network and the ensemble (5 x the paper's NI) were trained with the bar, the E
    plot and the status line standing still (review f7); they report as the paper's does, the
    ensemble counting NI over its members."""
    from vrcatch_web import learners

    with train_tab_on_a_server(sessions_dir, tmp_path / "models") as (_server, panel):
        for box in panel.session_boxes.values():
            box.value = True
        shown: list[tuple[learning.TrainProgress, str, str]] = []
        show = panel._show_progress

        def record(p, ni, e, unit) -> None:
            show(p, ni, e, unit)
            shown.append((p, unit, panel.status.content))

        panel._show_progress = record
        for name, members in (("wide", 1), ("ensemble", learners.ENSEMBLE_MEMBERS)):
            shown.clear()
            panel.learner.value = name
            panel.start_training()
            wait_for(  # a report, or the end of a training that made none
                lambda: shown or not panel._thread.is_alive(),
                what=f"the {name} learner to report progress or finish",
            )
            panel.stop_training()
            assert panel.wait(WAIT) and panel.error is None, panel.error
            assert shown, f"{name}: no progress shown while training"
            p, unit, status = shown[0]
            assert p.max_iterations == members * learning.paper_iterations(100)
            assert 0 < p.fraction <= 1
            assert "batch steps (faithful)" in unit and f"NI {p.iterations:,} / " in status
        assert "5 members in turn" in unit
        panel.learner.value = "paper"


def test_reproduce_trains_in_the_ni_unit_it_is_given(tmp_path: Path) -> None:
    from vrcatch_web import reproduce

    assert reproduce.ReproduceConfig().ni_unit == learning.DEFAULT_NI_UNIT
    with pytest.raises(ValueError, match="ni_unit: one of"):
        reproduce.ReproduceConfig(ni_unit="pass")
    config = reproduce.ReproduceConfig(
        seed=5,
        grasps=22,
        trials=(10,),
        test_sets=1,
        test_size=10,
        experiment2_throws=20,
        fast_demos=True,
        ni_unit="epoch",
        max_iterations={10: 30},
    )
    results = reproduce.reproduce(tmp_path, config)
    training = results["studies"][0]["training"]
    assert (training["ni_unit"], training["NI"]) == ("epoch", 30)
    assert results["config"]["ni_unit"] == "epoch"
    model = TrainedModel.load(tmp_path / "models" / "trials10-s5.json")
    assert model.settings.ni_unit == "epoch" and model.metrics.epochs == 30
    assert "NI unit epoch" in (tmp_path / "report.md").read_text()
