"""Choices and defaults shared by the library and the commands, in a module that imports nothing.

The ``vrcatch-web`` sub-commands (:mod:`vrcatch_web.commands`) build their parsers from these
without importing the library modules (torch, viser, matplotlib, numba), so ``--help`` is
instant; the library modules re-export them under their old names, so there is one source.
"""

from __future__ import annotations

from pathlib import Path

# --------------------------------------------------------------------------- learning
OUTPUT_DOMAINS = ("trajectories", "torus")
"""Output domains :func:`vrcatch_web.learning.domains_for` can build: ``"trajectories"``
(default: the box of the reachable points the scenario's throws can cross,
:func:`~vrcatch_web.learning.trajectory_output_bounds`) and ``"torus"`` (the cube around the
whole reach torus, :func:`~vrcatch_web.learning.workspace_bounds`; the old default)."""
PAPER_LEARNING_RATE = 0.2
PAPER_NI = 86_000
"""The paper's NI for 100 trials (Table 2)."""
PAPER_NI_FIFTY = 137_000
"""The paper's NI for 50 trials (Table 4)."""
NI_UNITS = ("presentation", "epoch", "batch")
"""What one NI counts in faithful mode (docs/learning.md): one per-pattern update
(``presentation``), one pass of per-pattern updates over the learning set (``epoch``), or one
full-batch gradient-descent step on E (``batch``)."""
DEFAULT_NI_UNIT = "batch"
"""The NI unit of :class:`~vrcatch_web.learning.TrainSettings` and of the commands unless told
otherwise."""
FAST_MAX_EVALUATIONS = 1000
"""Default limit of full-batch gradient evaluations in fast mode."""

# --------------------------------------------------------------------------- workspaces
#: the workspaces a point or a trajectory can be tested against: ``"joint-limits"``
#: (:func:`vrcatch_web.kinematics.reachable`, the project's, used by the C3 filter and the loop's
#: IK) and ``"torus"`` (the paper's test, :func:`vrcatch_web.kinematics.reachable_torus` with the
#: tool extended to the tcp, joint limits ignored: "no constraints on the rotation angles")
WORKSPACES = ("joint-limits", "torus")
#: the default workspace: the project's stricter joint-limited one (docs/results.md says why)
DEFAULT_WORKSPACE = "joint-limits"
#: what the robot does with a prediction outside the workspace: ``"project"`` -- the gripper
#: stands closed at the reachable point :func:`vrcatch_web.world.gripper_target` gives (the
#: loop's rule for the operator's hand) -- or ``"miss"`` -- it stays out of play, a miss
OUTSIDE_MODES = ("project", "miss")
#: the default: the robot alone does what the loop does for the hand (docs/results.md)
DEFAULT_OUTSIDE = "project"

# --------------------------------------------------------------------------- app and sessions
DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8080
#: flight time scale the mouse starts with (slower balls are catchable by hand)
MOUSE_TIME_SCALE = 0.5
DEFAULT_SESSIONS_DIR = Path("sessions")

# --------------------------------------------------------------------------- studies
STUDY_BACKENDS = ("loky", "dask", "ray")
"""Where ``vrcatch-web study`` evaluates its points, through ``joblib``: ``"loky"`` (default:
worker processes on this machine), ``"dask"`` (the workers of a ``distributed`` scheduler, the
``cluster`` extra), ``"ray"`` (a Ray cluster, if ``ray`` is installed).
:func:`vrcatch_web.studies.run_study` also takes ``"pool"``, the runner before joblib (a
``ProcessPoolExecutor``), kept as the benchmarks' baseline."""
DEFAULT_STUDY_BACKEND = "loky"

# --------------------------------------------------------------------------- physics
#: the world models a scenario runs on (its ``physics`` key, ``--physics``): ``"paper"`` the
#: paper's (the arm wherever the IK puts it, the parabola, the detection sphere) and ``"mujoco"``
#: the MuJoCo world beside it (:mod:`vrcatch_web.physics_mujoco`, docs/physics.md)
PHYSICS_MODES = ("paper", "mujoco")
DEFAULT_PHYSICS = "paper"
