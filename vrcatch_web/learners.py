"""Learners side by side: one small interface over the paper's network and its rivals (issue 19).

Every learner maps the ball's initial velocity (the 3-input case; 6 inputs for the networks) to
the tcp position at the catch, learnt from demonstrations only (*model-free*: none knows the
ballistics).  :func:`fit` trains one by name (:data:`LEARNERS`) on ``dataset``'s learning set
``split.learn``; the model it returns has ``n_inputs``, ``input_names``, ``scaling``,
``split``, ``learner``, ``predict(inputs (N, n_inputs)) -> tcp (N, 3)`` and ``save(path)``;
:func:`load` reads any model file back (JSON, no pickle).  So a model of any learner drives
:class:`vrcatch_web.experiments.NetworkPolicy` and the experiments.

* ``paper`` -- :func:`vrcatch_web.learning.train` as it is: the 3-8-3 sigmoid network, faithful
  back-propagation at lr 0.2 with NI in the default unit (:data:`~vrcatch_web.learning.DEFAULT_NI_UNIT`,
  full-batch steps) and the paper's NI for the learning-set size
  (:func:`~vrcatch_web.learning.paper_iterations`).  Its model is a
  :class:`~vrcatch_web.learning.TrainedModel` and its file the ordinary model file.
* ``wide`` -- the same training, 32 hidden units (3-32-3).
* ``two-layer`` -- 3-8-8-3 sigmoids on the same scaling, trained full batch on E with
  scipy's L-BFGS-B (:data:`TWO_LAYER_EVALUATIONS` evaluations), numpy forward and gradient.
* ``ensemble`` -- :data:`ENSEMBLE_MEMBERS` ``paper`` networks from different initial weights,
  their predictions averaged (:meth:`EnsembleModel.predict_members` gives each).
* ``gp`` -- Gaussian-process regression (scikit-learn, the ``learners`` extra): a constant
  times an anisotropic RBF plus white noise on the scaled inputs, outputs normalised; the
  kernel's hyperparameters are those that maximise the log marginal likelihood of the
  learning set (scikit-learn's optimiser, seeded restarts) and nothing else.
  :meth:`GPModel.predict_std` gives the predictive standard deviation (the active sampler's).
* ``knn`` -- the floor: the mean tcp of the :data:`KNN_NEIGHBOURS` nearest demonstrations in
  the scaled input space.

New model files (every learner but ``paper`` and ``wide``) have ``format`` :data:`FORMAT`;
:func:`load` refuses a malformed one with a :class:`~vrcatch_web.learning.ModelFileError`
naming the file and the field.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from vrcatch_web import files, learning
from vrcatch_web.learning import (
    Dataset,
    ModelFileError,
    Scaling,
    Split,
    TrainedModel,
    read_file_array,
)
from vrcatch_web.validation import finite_array

__all__ = [
    "ENSEMBLE_MEMBERS",
    "FORMAT",
    "FORMAT_VERSION",
    "KNN_NEIGHBOURS",
    "LEARNERS",
    "LEARNER_LABELS",
    "TWO_LAYER_EVALUATIONS",
    "EnsembleModel",
    "GPModel",
    "KNNModel",
    "TwoLayerModel",
    "fit",
    "learning_error_m",
    "load",
    "model_from_dict",
]

FORMAT = "vrcatch_web.learner"
FORMAT_VERSION = 1
#: the learners :func:`fit` knows, in the order the studies list them
LEARNERS = ("paper", "wide", "two-layer", "ensemble", "gp", "knn")
#: what each learner is, for tables and plots (all model-free)
LEARNER_LABELS = {
    "paper": "paper 3-8-3 (faithful, batch NI)",
    "wide": "wide 3-32-3 (faithful, batch NI)",
    "two-layer": "two-layer 3-8-8-3 (L-BFGS)",
    "ensemble": "ensemble of 5 x 3-8-3 (averaged)",
    "gp": "Gaussian process (ML-II kernel)",
    "knn": "3 nearest neighbours (floor)",
}
WIDE_HIDDEN = 32
TWO_LAYER_HIDDEN = (8, 8)
#: full-batch evaluations of E (with its gradient) for the two-layer network
TWO_LAYER_EVALUATIONS = 2000
ENSEMBLE_MEMBERS = 5
KNN_NEIGHBOURS = 3
#: restarts of scikit-learn's marginal-likelihood optimiser beyond the first (seeded)
GP_RESTARTS = 3


# --------------------------------------------------------------------------- fitting
def fit(
    learner: str,
    dataset: Dataset,
    split: Split,
    scaling: Scaling,
    seed: int = 0,
    *,
    progress: Callable[[learning.TrainProgress], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> Any:
    """Train ``learner`` (one of :data:`LEARNERS`) on ``split.learn`` of ``dataset``.

    ``scaling`` maps the inputs (and, for the networks, the outputs) as for the paper's network
    (:func:`vrcatch_web.learning.domains_for`); ``seed`` fixes every random choice (initial
    weights, optimiser restarts), so a fit is deterministic.  ``progress`` and ``should_stop``
    reach :func:`vrcatch_web.learning.train` (the networks trained by back-propagation); for the
    ensemble, whose members train one after another, ``progress`` counts NI over all of them
    (member ``k``'s NI ``i`` of ``P`` is ``k * P + i`` of ``members * P``), so it rises once.
    """
    if learner not in LEARNERS:
        raise ValueError(f"learner: one of {', '.join(LEARNERS)}, got {learner!r}")
    if isinstance(seed, bool) or int(seed) != seed:
        raise ValueError(f"seed: an integer, got {seed!r}")
    if scaling.n_inputs != dataset.inputs.shape[1]:
        raise learning.LearningDataError(
            f"scaling is for {scaling.n_inputs} inputs, the dataset has {dataset.inputs.shape[1]}"
        )
    if split.learn.size == 0:
        raise learning.LearningDataError("split.learn: the learning set is empty")
    split.check_within(len(dataset))
    seed = int(seed)
    n = int(split.learn.size)
    if learner in ("paper", "wide", "ensemble"):
        hidden = WIDE_HIDDEN if learner == "wide" else 8
        seeds = (
            [seed]
            if learner != "ensemble"
            else [seed * ENSEMBLE_MEMBERS + k for k in range(ENSEMBLE_MEMBERS)]
        )
        members = [
            learning.train(
                dataset,
                split,
                scaling,
                learning.TrainSettings(
                    hidden=hidden, max_iterations=learning.paper_iterations(n), seed=s
                ),
                progress=_member_progress(progress, k, len(seeds)),
                should_stop=should_stop,
                provenance={"learner": learner},
            )
            for k, s in enumerate(seeds)
        ]
        if learner != "ensemble":
            return members[0]
        return EnsembleModel.of(members)
    scaling.check_inputs_inside(dataset.inputs[split.learn], "inputs")
    x = scaling.scale_inputs(dataset.inputs[split.learn])
    y = dataset.outputs[split.learn]
    provenance = {
        "learner": learner,
        "sessions": [asdict(src) for src in dataset.sources],
        "dataset_size": len(dataset),
        "dataset_sha256": dataset.sha256,
    }
    common = dict(
        scaling=scaling, split=split, input_names=dataset.input_names, provenance=provenance
    )
    if learner == "knn":
        return KNNModel(x_train=x, y_train=y, k=min(KNN_NEIGHBOURS, n), **common)
    if learner == "gp":
        theta = _gp_fit_theta(x, y, seed)
        return GPModel(x_train=x, y_train=y, theta=theta, **common)
    scaling.check_outputs_inside(y, "outputs (tcp)")
    weights = _two_layer_fit(x, scaling.scale_outputs(y), seed)
    return TwoLayerModel(weights=weights, **common)


def _member_progress(
    progress: Callable[[learning.TrainProgress], None] | None, k: int, count: int
) -> Callable[[learning.TrainProgress], None] | None:
    """``progress`` for member ``k`` of ``count`` trained in turn: NI counted over them all, so
    a bar it feeds fills once rather than once per member."""
    if progress is None or count == 1:
        return progress

    def report(p: learning.TrainProgress) -> None:
        progress(
            replace(
                p,
                iterations=k * p.max_iterations + p.iterations,
                max_iterations=count * p.max_iterations,
            )
        )

    return report


def learning_error_m(model: Any, dataset: Dataset, split: Split) -> float:
    """The paper's EQMA in metres of any learner's model: RMS tcp error on ``split.learn``."""
    learn = split.learn
    return learning.paper_errors(dataset.outputs[learn], model.predict(dataset.inputs[learn]))[1]


# --------------------------------------------------------------------------- shared model parts
@dataclass
class _Model:
    """What every non-paper model has: the scaling, the split, the input names."""

    scaling: Scaling
    split: Split
    input_names: tuple[str, ...]
    provenance: dict[str, Any] = field(default_factory=dict)

    learner = ""

    @property
    def n_inputs(self) -> int:
        return self.scaling.n_inputs

    def _inputs(self, inputs: Any) -> tuple[np.ndarray, bool]:
        """Scaled (N, n_inputs) inputs and whether one vector was given."""
        what = f"inputs ({', '.join(self.input_names)})"
        array = finite_array(inputs, what, (self.n_inputs,), ndim=(1, 2))
        single = array.ndim == 1
        return self.scaling.scale_inputs(array[None, :] if single else array), single

    def predict(self, inputs: Any) -> np.ndarray:
        """tcp positions (N, 3) in metres for inputs (N, n_inputs); (3,) for one (n_inputs,)."""
        x, single = self._inputs(inputs)
        tcp = self._predict_scaled_inputs(x)
        return tcp[0] if single else tcp

    def _predict_scaled_inputs(self, x: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _payload(self) -> dict[str, Any]:
        raise NotImplementedError

    def to_dict(self) -> dict[str, Any]:
        return {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "learner": self.learner,
            "input_names": list(self.input_names),
            "scaling": self.scaling.to_dict(),
            "split": self.split.to_dict(),
            "model": self._payload(),
            "provenance": self.provenance,
        }

    def save(self, path: Path | str) -> Path:
        """Write the model as JSON, atomically (the folder is created)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        return files.write_json_atomic(path, self.to_dict(), indent=1)

    def summary_markdown(self) -> str:
        """One line for the Train tab: the learner and its learning set."""
        return f"{LEARNER_LABELS[self.learner]}, learnt from {self.split.learn.size} catches"


@dataclass(kw_only=True)
class KNNModel(_Model):
    """k nearest demonstrations (Euclidean, scaled inputs), their tcp averaged."""

    x_train: np.ndarray
    y_train: np.ndarray
    k: int = KNN_NEIGHBOURS

    learner = "knn"

    def _predict_scaled_inputs(self, x: np.ndarray) -> np.ndarray:
        d = np.sum((x[:, None, :] - self.x_train[None, :, :]) ** 2, axis=-1)
        nearest = np.argsort(d, axis=1, kind="stable")[:, : self.k]
        return self.y_train[nearest].mean(axis=1)

    def _payload(self) -> dict[str, Any]:
        return {"k": self.k, "x_train": self.x_train.tolist(), "y_train": self.y_train.tolist()}


#: the GP kernel's hyperparameter bounds: its amplitude, each input's length scale, the noise
GP_BOUNDS = {"constant": (1e-3, 1e3), "length": (1e-2, 1e2), "noise": (1e-10, 1e-1)}


def _gp_theta_bounds(n_inputs: int) -> np.ndarray:
    """(n_inputs + 2, 2): the log bounds of ``theta``, in the kernel's order."""
    b = GP_BOUNDS
    return np.log([b["constant"], *[b["length"]] * n_inputs, b["noise"]])


_NEEDS_SKLEARN = "the gp learner needs scikit-learn: pip install 'vrcatch_web[learners]'"


def _gp_kernel(n_inputs: int) -> Any:
    try:
        from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel
    except ImportError as exc:  # (a GP model file loaded without it comes here first)
        raise ImportError(_NEEDS_SKLEARN) from exc
    return ConstantKernel(1.0, GP_BOUNDS["constant"]) * RBF(
        np.full(n_inputs, 0.3), GP_BOUNDS["length"]
    ) + WhiteKernel(1e-4, GP_BOUNDS["noise"])


def _gp_regressor(kernel: Any, seed: int = 0, optimise: bool = True) -> Any:
    try:
        from sklearn.gaussian_process import GaussianProcessRegressor
    except ImportError as exc:
        raise ImportError(_NEEDS_SKLEARN) from exc
    return GaussianProcessRegressor(
        kernel,
        alpha=1e-10,
        normalize_y=True,
        optimizer="fmin_l_bfgs_b" if optimise else None,
        n_restarts_optimizer=GP_RESTARTS if optimise else 0,
        random_state=seed,
    )


def _gp_fit_theta(x: np.ndarray, y: np.ndarray, seed: int) -> np.ndarray:
    """The kernel's log-hyperparameters maximising the log marginal likelihood of (x, y)."""
    import warnings

    from sklearn.exceptions import ConvergenceWarning

    regressor = _gp_regressor(_gp_kernel(x.shape[1]), seed)
    with warnings.catch_warnings():  # a bound reached (tiny noise) is a result, not an error
        warnings.simplefilter("ignore", ConvergenceWarning)
        regressor.fit(x, y)
    return np.asarray(regressor.kernel_.theta, float)


@dataclass(kw_only=True)
class GPModel(_Model):
    """Gaussian-process regression with the kernel of log-hyperparameters ``theta``."""

    x_train: np.ndarray
    y_train: np.ndarray
    theta: np.ndarray

    learner = "gp"

    def __post_init__(self) -> None:
        kernel = _gp_kernel(self.x_train.shape[1]).clone_with_theta(self.theta)
        self._regressor = _gp_regressor(kernel, optimise=False).fit(self.x_train, self.y_train)

    @property
    def kernel(self) -> Any:
        """The fitted scikit-learn kernel."""
        return self._regressor.kernel_

    @property
    def log_marginal_likelihood(self) -> float:
        return float(self._regressor.log_marginal_likelihood_value_)

    def _predict_scaled_inputs(self, x: np.ndarray) -> np.ndarray:
        return np.asarray(self._regressor.predict(x), float).reshape(-1, 3)

    def predict_std(self, inputs: Any) -> np.ndarray:
        """(N,) predictive standard deviation of the tcp (metres, root of the summed variance
        over the three outputs) at ``inputs`` (N, n_inputs)."""
        x, _ = self._inputs(inputs)
        _, std = self._regressor.predict(x, return_std=True)
        std = np.asarray(std, float).reshape(len(x), -1)
        return np.sqrt(np.sum(std**2, axis=1))

    def _payload(self) -> dict[str, Any]:
        return {
            "kernel": "constant * rbf(anisotropic) + white",
            "theta": self.theta.tolist(),
            "x_train": self.x_train.tolist(),
            "y_train": self.y_train.tolist(),
        }


def _sigmoid(z: np.ndarray) -> np.ndarray:
    return 1.0 / (1.0 + np.exp(-z))


def _mlp_forward(weights: list[np.ndarray], x: np.ndarray) -> list[np.ndarray]:
    """Activations of every layer (input first) of a sigmoid MLP with packed ``[W | b]`` layers."""
    acts = [x]
    for w in weights:
        acts.append(_sigmoid(acts[-1] @ w[:, :-1].T + w[:, -1]))
    return acts


def _two_layer_fit(x: np.ndarray, s: np.ndarray, seed: int) -> list[np.ndarray]:
    """3-8-8-3 sigmoid weights minimising E = 1/2 sum |s - y|^2 (scipy L-BFGS-B, numpy grads)."""
    from scipy.optimize import minimize

    sizes = (x.shape[1], *TWO_LAYER_HIDDEN, s.shape[1])
    shapes = [(sizes[i + 1], sizes[i] + 1) for i in range(len(sizes) - 1)]
    rng = np.random.default_rng(seed)
    start = np.concatenate(
        [rng.uniform(-1, 1, shape).ravel() / math.sqrt(shape[1] - 1) for shape in shapes]
    )

    def unpack(flat: np.ndarray) -> list[np.ndarray]:
        out, at = [], 0
        for shape in shapes:
            out.append(flat[at : at + shape[0] * shape[1]].reshape(shape))
            at += shape[0] * shape[1]
        return out

    def loss(flat: np.ndarray) -> tuple[float, np.ndarray]:
        weights = unpack(flat)
        acts = _mlp_forward(weights, x)
        delta = (acts[-1] - s) * acts[-1] * (1 - acts[-1])
        grads = []
        for layer in range(len(weights) - 1, -1, -1):
            a = acts[layer]
            grads.append(np.hstack([delta.T @ a, delta.sum(axis=0)[:, None]]))
            if layer:
                delta = (delta @ weights[layer][:, :-1]) * a * (1 - a)
        grad = np.concatenate([g.ravel() for g in reversed(grads)])
        return 0.5 * float(np.sum((acts[-1] - s) ** 2)), grad

    result = minimize(
        loss, start, jac=True, method="L-BFGS-B", options={"maxfun": TWO_LAYER_EVALUATIONS}
    )
    return unpack(np.asarray(result.x, float))


@dataclass(kw_only=True)
class TwoLayerModel(_Model):
    """A sigmoid MLP with two hidden layers; ``weights`` packed ``[W | b]`` per layer."""

    weights: list[np.ndarray]

    learner = "two-layer"

    def _predict_scaled_inputs(self, x: np.ndarray) -> np.ndarray:
        return self.scaling.unscale_outputs(_mlp_forward(self.weights, x)[-1])

    def _payload(self) -> dict[str, Any]:
        return {"activation": "sigmoid", "layers": [w.tolist() for w in self.weights]}


@dataclass(kw_only=True)
class EnsembleModel(_Model):
    """``paper`` networks (:class:`~vrcatch_web.learning.TrainedModel`) averaged.

    Written like every other learner's model (format, scaling, split, provenance); its payload
    is the members' own model objects.  :meth:`of` builds one from trained members.
    """

    members: list[TrainedModel]

    learner = "ensemble"

    def __post_init__(self) -> None:
        if not self.members:
            raise ValueError("ensemble: no members")
        if any(m.n_inputs != self.n_inputs for m in self.members):
            raise ValueError("ensemble: members with inputs other than the ensemble's")

    @classmethod
    def of(cls, members: list[TrainedModel]) -> EnsembleModel:
        """The ensemble of ``members``, with the first one's scaling, split and provenance."""
        if not members:
            raise ValueError("ensemble: no members")
        first = members[0]
        return cls(
            members=list(members),
            scaling=first.scaling,
            split=first.split,
            input_names=tuple(first.input_names),
            provenance={**first.provenance, "learner": "ensemble"},
        )

    def predict_members(self, inputs: Any) -> np.ndarray:
        """(K, N, 3) every member's prediction ((K, 3) for one input vector)."""
        return np.stack([m.predict(inputs) for m in self.members])

    def predict(self, inputs: Any) -> np.ndarray:
        """The members' mean tcp (N, 3) in metres ((3,) for one input vector)."""
        return self.predict_members(inputs).mean(axis=0)

    def _payload(self) -> dict[str, Any]:
        return {"members": [m.to_dict() for m in self.members]}

    def summary_markdown(self) -> str:
        """The members' errors, one line each, for the Train tab."""
        lines = [super().summary_markdown(), ""]
        for k, m in enumerate(self.members):
            lines.append(f"- member {k}: EQMA {m.metrics.eqma_m:.3f} m, {m.metrics.stop_reason}")
        return "\n".join(lines)


# --------------------------------------------------------------------------- model files
def model_from_dict(data: Any, source: str = "model") -> Any:
    """A model of any learner from its ``to_dict``; :class:`ModelFileError` names the field."""

    def fail(what: str) -> ModelFileError:
        return ModelFileError(f"{source}: {what}")

    if isinstance(data, dict) and data.get("format") == learning.FORMAT:
        return TrainedModel.from_dict(data, source)
    if not isinstance(data, dict):
        raise fail("top level is not a JSON object")
    if data.get("format") != FORMAT:
        raise fail(
            f"'format' is {data.get('format')!r}, expected {FORMAT!r} or {learning.FORMAT!r}"
        )
    version = data.get("format_version")
    # 1.0 == 1 in Python, but a file saying 1.0 was not written by this software
    if isinstance(version, bool) or not isinstance(version, int) or version != FORMAT_VERSION:
        raise fail(f"'format_version' is {version!r}, this software reads {FORMAT_VERSION}")
    learner = data.get("learner")
    if learner not in LEARNERS or learner in ("paper", "wide"):
        raise fail(f"'learner' is {learner!r}, expected one of ensemble, gp, knn, two-layer")
    for key in ("scaling", "split", "model"):
        if not isinstance(data.get(key), dict):
            raise fail(f"missing or non-object field '{key}'")
    try:
        scaling = Scaling.from_dict(data["scaling"])
    except (KeyError, ValueError, TypeError) as exc:
        raise fail(f"'scaling' is invalid ({exc})") from None
    # every learner predicts the 3 tcp coordinates (TrainedModel.from_dict's rule)
    if scaling.n_outputs != 3:
        raise fail(f"'scaling' is for {scaling.n_outputs} outputs, every learner has 3 (tcp)")
    try:
        split = Split.from_dict(data["split"])
    except (KeyError, ValueError, TypeError) as exc:
        raise fail(f"'split' is invalid ({exc})") from None
    names = data.get("input_names")
    if not (
        isinstance(names, list)
        and len(names) == scaling.n_inputs
        and all(isinstance(v, str) for v in names)
    ):
        raise fail(f"'input_names' must list {scaling.n_inputs} names (the scaling's inputs)")
    provenance = data.get("provenance", {})
    if not isinstance(provenance, dict):
        raise fail("'provenance' must be an object")
    body = data["model"]
    common = dict(
        scaling=scaling, split=split, input_names=tuple(names), provenance=dict(provenance)
    )
    d = scaling.n_inputs
    if learner == "ensemble":
        members = body.get("members")
        if not isinstance(members, list) or not members:
            raise fail("'model.members' must be a non-empty list of model objects")
        loaded = [TrainedModel.from_dict(m, f"{source} member {k}") for k, m in enumerate(members)]
        if any(m.n_inputs != d for m in loaded):
            raise fail(f"'model.members': every member must take the {d} inputs of the scaling")
        return EnsembleModel(members=loaded, **common)
    if learner == "two-layer":
        layers = body.get("layers")
        if not isinstance(layers, list) or len(layers) != len(TWO_LAYER_HIDDEN) + 1:
            raise fail(f"'model.layers' must list {len(TWO_LAYER_HIDDEN) + 1} weight matrices")
        sizes = (d, *TWO_LAYER_HIDDEN, 3)
        weights = [
            read_file_array(layer, f"model.layers[{i}]", (sizes[i + 1], sizes[i] + 1), fail)
            for i, layer in enumerate(layers)
        ]
        return TwoLayerModel(weights=weights, **common)
    x = read_file_array(body.get("x_train"), "model.x_train", (None, d), fail)
    y = read_file_array(body.get("y_train"), "model.y_train", (len(x), 3), fail)
    if len(x) == 0:
        raise fail("'model.x_train' is empty")
    if learner == "knn":
        k = body.get("k")
        if not isinstance(k, int) or isinstance(k, bool) or not 1 <= k <= len(x):
            raise fail(f"'model.k' must be an integer in 1..{len(x)}, got {k!r}")
        return KNNModel(x_train=x, y_train=y, k=k, **common)
    theta = read_file_array(body.get("theta"), "model.theta", (d + 2,), fail)
    # the fit keeps the log-hyperparameters within the kernel's bounds; beyond them (1e5 read
    # as a length scale of e^1e5) every prediction is NaN
    bounds = _gp_theta_bounds(d)
    outside = np.flatnonzero((theta < bounds[:, 0] - 1e-6) | (theta > bounds[:, 1] + 1e-6))
    if outside.size:
        i = int(outside[0])
        raise fail(
            f"'model.theta[{i}]' is {theta[i]:g}, outside the kernel's bounds "
            f"[{bounds[i, 0]:.3g}, {bounds[i, 1]:.3g}] (log scale)"
        )
    return GPModel(x_train=x, y_train=y, theta=theta, **common)


def load(path: Path | str) -> Any:
    """Read a model file of any learner (the paper's model files included)."""
    return learning.read_model_file(path, model_from_dict)
