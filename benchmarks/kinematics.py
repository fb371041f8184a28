"""Benchmark of the KR6 kinematics against ikpy's numerical IK on the same URDF.

Measured on one core (pure numpy, no threads), in one run:

* ``ik`` single-pose latency (p50/p99), batched throughput (poses/s);
* ``fk`` single-pose latency and batched throughput;
* ``ik_nearest`` single-pose latency and batched throughput;
* ``ik_position`` single-point latency (p50/p99, and the worst case: a point no candidate
  orientation reaches, which tries all 19) and batched throughput;
* ``ik_position`` of one point where the default approach fails and the cones are tried (the
  control-loop benchmark's sweeping hand, q_ref carried from solve to solve);
  ``reachable`` throughput on points from random configurations and on points spread through
  the workspace box;
* issue 18's single-pose goals: ``ik``, ``ik_nearest``, ``ik_position`` (normal, cone path and
  worst path) one pose at a time, p50 and p99 wall time per call (one ``perf_counter_ns`` pair
  per call, ~0.1 us), the compiled path against the baseline -- the kinematics module of git
  revision ``--baseline`` (default be5fdaa, its Python float path) -- on the same points,
  alternating rounds in the same run, and the ratio (answers checked equal to 1e-12 first);
  batched ``ik`` and ``ik_nearest`` poses/s of the public path (the compiled block kernel),
  of the numpy closed form it replaced and of the baseline's public call, in the same run (the
  compiled answers checked against the numpy ones to 1e-12 first); the first-call cost of the
  kernels (a fresh interpreter importing them from numba's on-disk cache);
* the baseline: ikpy's ``inverse_kinematics`` (full pose) on the chain of ``urdf/kr6/kr6.urdf``
  from base_link to tool0, started from HOME_Q ("cold") and from the true configuration
  perturbed by 0.1 rad ("warm"), with its position and orientation error; the ratio is ikpy's
  time per pose over ours.

Optionally ``--previous REV`` also times the kinematics module as it was at git revision REV
(for the record of what changed).  Prints JSON (``--json PATH`` also writes it) then a table.
The table ends with which figure answers which goal of issue 18.
Usage: ``.venv/bin/python benchmarks/kinematics.py [--quick] [--previous dee707a]``.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import os
import subprocess
import sys
import tempfile
import time
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from vrcatch_web import kinematics as k

ROOT = Path(__file__).resolve().parents[1]
URDF = ROOT / "urdf" / "kr6" / "kr6.urdf"
CHAIN = ["base_link", "link_1", "link_2", "link_3", "link_4", "link_5", "link_6", "flange", "tool0"]


def best_rate(fn, items: int, repeats: int) -> float:
    """Items per second of the fastest of ``repeats`` runs of ``fn``."""
    fn()  # warm up
    best = np.inf
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return items / best


def latencies_us(fn, args: list, rounds: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Per-call wall time and CPU time (microseconds) of ``fn(*a)`` for every ``a`` in ``args``.

    On a shared machine the wall time's tail holds the moments the process was not running;
    the CPU time does not."""
    wall, cpu = [], []
    for _ in range(rounds):
        for a in args:
            start, start_cpu = time.perf_counter_ns(), time.process_time_ns()
            fn(*a)
            cpu.append(time.process_time_ns() - start_cpu)
            wall.append(time.perf_counter_ns() - start)
    return np.array(wall) / 1000.0, np.array(cpu) / 1000.0


def pct(samples: tuple[np.ndarray, np.ndarray]) -> dict:
    wall, cpu = samples
    return {
        "p50_us": float(np.percentile(wall, 50)),
        "p99_us": float(np.percentile(wall, 99)),
        "cpu_p50_us": float(np.percentile(cpu, 50)),
        "cpu_p99_us": float(np.percentile(cpu, 99)),
    }


def ikpy_chain():
    """ikpy's chain from base_link to tool0 of the project's URDF (the gripper branch cut off)."""
    from ikpy.chain import Chain

    tree = ET.parse(URDF)
    root = tree.getroot()
    keep = set(CHAIN)
    for joint in list(root.findall("joint")):
        if joint.find("child").attrib["link"] not in keep:
            root.remove(joint)
    for link in list(root.findall("link")):
        if link.attrib["name"] not in keep:
            root.remove(link)
    with tempfile.NamedTemporaryFile("w", suffix=".urdf", delete=False) as fh:
        tree.write(fh, encoding="unicode")
        path = fh.name
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # ikpy warns about fixed links in the mask
            chain = Chain.from_urdf_file(path, base_elements=["base_link"])
        mask = [link.joint_type == "revolute" for link in chain.links]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            chain = Chain.from_urdf_file(path, base_elements=["base_link"], active_links_mask=mask)
    finally:
        os.unlink(path)
    return chain, np.array(mask)


def rotation_angle(a: np.ndarray, b: np.ndarray) -> float:
    """Angle (rad) of the rotation a^T b, from ||a - b||_F = 2 sqrt(2) sin(angle / 2)."""
    return float(2.0 * np.arcsin(min(1.0, np.linalg.norm(a - b) / np.sqrt(8.0))))


def bench_ikpy(poses: np.ndarray, q_true: np.ndarray, rng: np.random.Generator) -> dict:
    chain, mask = ikpy_chain()
    n_links = len(chain.links)
    full = np.zeros(n_links)

    def embed(q: np.ndarray) -> np.ndarray:
        v = full.copy()
        v[mask] = q
        return v

    # the chain must be the same arm: its FK equals ours
    fk_gap = max(
        float(np.abs(chain.forward_kinematics(embed(q)) - k.fk(q)).max()) for q in q_true[:20]
    )
    result: dict = {"fk_agreement_max_abs": fk_gap, "poses": len(poses)}
    for mode in ("cold", "warm"):
        times, pos_err, rot_err = [], [], []
        for pose, q in zip(poses, q_true, strict=True):
            start_q = k.HOME_Q if mode == "cold" else q + rng.normal(0.0, 0.1, 6)
            start = time.perf_counter()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                sol = chain.inverse_kinematics(
                    target_position=pose[:3, 3],
                    target_orientation=pose[:3, :3],
                    orientation_mode="all",
                    initial_position=embed(start_q),
                )
            times.append(time.perf_counter() - start)
            reached = chain.forward_kinematics(sol)
            pos_err.append(float(np.linalg.norm(reached[:3, 3] - pose[:3, 3])))
            rot_err.append(rotation_angle(reached[:3, :3], pose[:3, :3]))
        pos_err, rot_err = np.array(pos_err), np.array(rot_err)
        result[mode] = {
            "us_per_pose_median": float(np.median(times) * 1e6),
            "poses_per_s": float(len(times) / np.sum(times)),
            "position_error_median_m": float(np.median(pos_err)),
            "position_error_max_m": float(pos_err.max()),
            "orientation_error_median_rad": float(np.median(rot_err)),
            "orientation_error_max_rad": float(rot_err.max()),
            "within_1mm_and_1mrad": float(np.mean((pos_err < 1e-3) & (rot_err < 1e-3))),
        }
    return result


def load_previous(rev: str):
    """The kinematics module as it was at git revision ``rev`` (imported from a temp file)."""
    source = subprocess.run(
        ["git", "show", f"{rev}:vrcatch_web/kinematics.py"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    with tempfile.NamedTemporaryFile("w", suffix=".py", delete=False) as fh:
        fh.write(source)
        path = fh.name
    spec = importlib.util.spec_from_file_location("kinematics_previous", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up here
    spec.loader.exec_module(module)
    os.unlink(path)
    return module


def bench_module(mod, data: dict, repeats: int, singles: int, quick: bool) -> dict:
    q, poses, points, box = data["q"], data["poses"], data["points"], data["box"]
    n = len(q)
    n_pos = min(n, 20_000)
    n_reach = min(n, 100_000)
    res: dict = {}
    res["fk_batched_per_s"] = best_rate(lambda: mod.fk(q), n, repeats)
    res["ik_batched_per_s"] = best_rate(lambda: mod.ik(poses), n, repeats)
    res["ik_nearest_batched_per_s"] = best_rate(lambda: mod.ik_nearest(poses, q), n, repeats)
    res["ik_position_batched_per_s"] = best_rate(
        lambda: mod.ik_position(points[:n_pos], mod.HOME_Q), n_pos, max(1, repeats // 2)
    )
    res["reachable_per_s"] = best_rate(
        lambda: mod.reachable(points[:n_reach]), n_reach, max(1, repeats // 2)
    )
    res["reachable_box_per_s"] = best_rate(
        lambda: mod.reachable(box[:n_reach]), n_reach, max(1, repeats // 2)
    )
    one = [(poses[i],) for i in range(singles)]
    res["fk_single"] = pct(latencies_us(mod.fk, [(q[i],) for i in range(singles)], 3))
    res["ik_single"] = pct(latencies_us(mod.ik, one, 3))
    res["ik_nearest_single"] = pct(
        latencies_us(mod.ik_nearest, [(poses[i], q[i]) for i in range(singles)], 2)
    )
    res["ik_position_single"] = pct(
        latencies_us(mod.ik_position, [(points[i], mod.HOME_Q) for i in range(singles)])
    )
    # the worst case: a point inside the arm's stretch that no candidate orientation reaches
    # (right below the base), so every tier is evaluated
    worst = [(np.array([0.05, 0.0, -0.3]), mod.HOME_Q)] * (50 if quick else 200)
    res["ik_position_single_worst"] = pct(latencies_us(mod.ik_position, worst))
    return res


def sweep_cone_points(n: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """(point, q_ref) of the control-loop benchmark's SweepingHand (benchmarks/control_loop.py:
    a circle around (0.6, 0, 0.7), q_ref the previous answer) where the default approach does
    not resolve the point, i.e. the one-point path that tries the approach cones."""
    pairs, ref = [], k.HOME_Q
    for i in range(1, n + 1):
        a = i * 0.01
        p = np.array([0.6 + 0.15 * np.cos(a), 0.25 * np.sin(a), 0.7 + 0.1 * np.sin(2 * a)])
        if not k._resolved_by_approach(p, ref):
            pairs.append((p, ref))
        q = k.ik_position(p, ref)
        ref = ref if np.isnan(q[0]) else q
    return pairs


def wall_latencies_us(fn, args: list) -> np.ndarray:
    """Wall time per call (microseconds) of ``fn(*a)`` for every ``a`` in ``args``."""
    out = np.empty(len(args))
    clock = time.perf_counter_ns
    for i, a in enumerate(args):
        start = clock()
        fn(*a)
        out[i] = clock() - start
    return out / 1000.0


def compare_single(new, old, args: list, rounds: int) -> dict:
    """p50/p99 wall per call of ``new`` and ``old`` on the same ``args``, alternating rounds;
    the answers are checked equal to 1e-12 (NaN where NaN) first."""
    for a in args[:: max(1, len(args) // 200)]:
        got, want = np.asarray(new(*a)), np.asarray(old(*a))
        if not np.array_equal(np.isnan(got), np.isnan(want)) or (
            np.nanmax(np.abs(got - want), initial=0.0) > 1e-12
            # a joint at +-pi may come back as -pi or pi (a last-bit difference): the same angle
            and not np.allclose(np.cos(got), np.cos(want), atol=1e-12, equal_nan=True)
        ):
            raise AssertionError(f"{getattr(new, '__name__', new)} differs from the baseline")
    times: dict[str, list] = {"new": [], "old": []}
    cpu = {"new": 0.0, "old": 0.0}
    for _ in range(rounds):
        for key, fn in (("new", new), ("old", old)):
            start = time.process_time()
            times[key].append(wall_latencies_us(fn, args))
            cpu[key] += time.process_time() - start
    new_us, old_us = np.concatenate(times["new"]), np.concatenate(times["old"])

    def stats(us: np.ndarray, key: str) -> dict:
        return {
            "p50_us": float(np.percentile(us, 50)),
            "p99_us": float(np.percentile(us, 99)),
            "cpu_mean_us": cpu[key] / len(us) * 1e6,
        }

    new_s, old_s = stats(new_us, "new"), stats(old_us, "old")
    return {
        "calls": len(new_us),
        "new": new_s,
        "baseline": old_s,
        "ratio_p50": old_s["p50_us"] / new_s["p50_us"],
        "ratio_p99": old_s["p99_us"] / new_s["p99_us"],
    }


def bench_single_goals(base, data: dict, quick: bool) -> dict:
    """Issue 18's single-pose figures: the compiled path against the baseline module."""
    n = 300 if quick else 2000
    rounds = 2 if quick else 4
    q, poses, points = data["q"][:n], data["poses"][:n], data["points"][:n]
    worst = [(np.array([0.05, 0.0, -0.3]), k.HOME_Q)] * (n // 4)
    cones = sweep_cone_points(1000 if quick else 3000)
    cases = {
        "ik": (k.ik, base.ik, [(p,) for p in poses]),
        "ik_nearest": (k.ik_nearest, base.ik_nearest, list(zip(poses, q, strict=True))),
        "ik_position": (k.ik_position, base.ik_position, [(p, k.HOME_Q) for p in points]),
        "ik_position_cone": (k.ik_position, base.ik_position, cones),
        "ik_position_worst": (k.ik_position, base.ik_position, worst),
    }
    return {
        name: compare_single(new, old, args, rounds) for name, (new, old, args) in cases.items()
    }


def agree_1e12(got: np.ndarray, want: np.ndarray) -> bool:
    """Equal to 1e-12, NaN where NaN; within 1e-3 rad of the wrist singularity A4 and A6 by
    their sum (alone they are ill-conditioned), and a joint at +-pi modulo 2 pi (as
    tests/test_kinematics.py compares)."""
    if not np.array_equal(np.isnan(got), np.isnan(want)):
        return False
    gap = np.abs(np.angle(np.exp(1j * (got - want))))  # modulo 2 pi
    with np.errstate(divide="ignore", invalid="ignore"):
        loose = 1e-15 / np.abs(np.sin(want[..., 4])) > 1e-12
    both = np.abs(np.angle(np.exp(1j * (got[..., 3] + got[..., 5] - want[..., 3] - want[..., 5]))))
    for j in (3, 5):
        gap[..., j] = np.where(loose, both, gap[..., j])
    return bool(np.nanmax(gap, initial=0.0) <= 1e-12)


def bench_batched_ik(base, data: dict, repeats: int) -> dict:
    """Batched ik and ik_nearest, poses/s on one core, the same poses: the public path (the
    compiled block kernel), the numpy closed form it replaced (the pose check and
    kinematics._ik_reference / _ik_nearest_reference) and the baseline module's public call;
    the compiled answers are checked against the numpy ones first."""
    poses, q = data["poses"], data["q"]
    n = len(poses)
    compiled, reference = k.ik(poses), k._ik_reference(poses)
    nearest, nearest_ref = k.ik_nearest(poses, q), k._ik_nearest_reference(poses, q)

    def numpy_ik() -> None:
        k._ik_reference(k._check_pose(poses, "pose"))

    def numpy_nearest() -> None:
        k._ik_nearest_reference(k._check_pose(poses, "pose"), q)

    return {
        "ik_compiled_per_s": best_rate(lambda: k.ik(poses), n, repeats),
        "ik_numpy_per_s": best_rate(numpy_ik, n, repeats),
        "ik_baseline_per_s": best_rate(lambda: base.ik(poses), n, repeats),
        "ik_nearest_compiled_per_s": best_rate(lambda: k.ik_nearest(poses, q), n, repeats),
        "ik_nearest_numpy_per_s": best_rate(numpy_nearest, n, repeats),
        "ik_nearest_baseline_per_s": best_rate(lambda: base.ik_nearest(poses, q), n, repeats),
        "compiled_agrees_1e-12": agree_1e12(compiled, reference)
        and agree_1e12(nearest, nearest_ref),
    }


def first_call_cost() -> dict:
    """Seconds for a fresh interpreter to import the kinematics and make its first single-pose
    call (numba and the kernels loaded from the on-disk cache), against importing the
    kinematics alone; best of 3."""
    code = (
        "import time; t0 = time.perf_counter(); "
        "from vrcatch_web import kinematics as k; t1 = time.perf_counter(); {call}; "
        "print(time.perf_counter() - t1, t1 - t0)"
    )
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    best = [np.inf, np.inf]
    for _ in range(3):
        out = subprocess.run(
            [
                sys.executable,
                "-c",
                code.format(call="k.ik_position(k.fk_tcp(k.HOME_Q)[:3, 3], k.HOME_Q)"),
            ],
            capture_output=True,
            text=True,
            check=True,
            env=env,
            cwd=ROOT,
        ).stdout.split()
        best = [min(best[0], float(out[0])), min(best[1], float(out[1]))]
    return {"first_single_pose_call_s": best[0], "import_kinematics_s": best[1]}


def python_speed(rounds: int = 3) -> float:
    """Seconds for a plain Python loop of 10 million additions, best of ``rounds``: the
    machine's pure-Python speed (machines of this kind take 0.8-3.3 s, issue 18), so that runs
    on different hosts can be compared."""
    best = math.inf
    for _ in range(rounds):
        started = time.perf_counter()
        total = 0
        for i in range(10_000_000):
            total += i
        best = min(best, time.perf_counter() - started)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller sizes (a smoke run)")
    parser.add_argument("--json", default=None, help="also write the JSON here")
    parser.add_argument("--previous", default=None, help="also time kinematics.py at this git rev")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--baseline", default="be5fdaa", help="git rev of the single-pose baseline (issue 18)"
    )
    args = parser.parse_args()

    speed_at_start = python_speed(1 if args.quick else 3)
    rng = np.random.default_rng(args.seed)
    n = 20_000 if args.quick else 100_000
    repeats = 2 if args.quick else 5
    singles = 500 if args.quick else 3000
    lim = k.JOINT_LIMITS
    q = rng.uniform(lim[:, 0], lim[:, 1], (n, 6))
    data = {
        "q": q,
        "poses": k.fk(q),
        "points": k.fk_tcp(q)[:, :3, 3],
        "box": rng.uniform([-1.2, -1.2, -0.6], [1.2, 1.2, 1.5], (n, 3)),
    }
    # accuracy of ours on the same data
    sol = k.ik(data["poses"])
    ok = ~np.isnan(sol[..., 0])
    back = k.fk(np.where(ok[..., None], sol, 0.0))
    roundtrip = float(np.where(ok, np.abs(back - data["poses"][:, None]).max((-1, -2)), 0).max())

    ours = bench_module(k, data, repeats, singles, args.quick)
    ours["roundtrip_max_abs"] = roundtrip
    base = load_previous(args.baseline)
    ours["single_pose_goals"] = bench_single_goals(base, data, args.quick)
    ours["ik_batched_goal"] = bench_batched_ik(base, data, repeats)
    ours["first_call"] = first_call_cost()
    n_ikpy = 40 if args.quick else 200
    ikpy = bench_ikpy(data["poses"][:n_ikpy], q[:n_ikpy], rng)
    result = {
        # at the start and at the end: this VM's speed drifts within a run
        "python_loop_10m_additions_s": [speed_at_start, python_speed(1 if args.quick else 3)],
        "cpu_load_1min": os.getloadavg()[0],
        "load_average": list(os.getloadavg()),
        "numpy": np.__version__,
        "python": sys.version.split()[0],
        "batch": n,
        "ours": ours,
        "ikpy": ikpy,
        "ratio_ikpy_over_ours": {
            "single_pose_cold": ikpy["cold"]["us_per_pose_median"] / ours["ik_single"]["p50_us"],
            "single_pose_warm": ikpy["warm"]["us_per_pose_median"] / ours["ik_single"]["p50_us"],
            "batched_cold": ours["ik_batched_per_s"] / ikpy["cold"]["poses_per_s"],
        },
    }
    if args.previous:
        prev = load_previous(args.previous)
        small = {key: v[: n // 10] for key, v in data.items()}
        result["previous"] = {
            "rev": args.previous,
            **bench_module(prev, small, max(1, repeats // 2), singles // 10, True),
        }

    text = json.dumps(result, indent=1)
    print(text)
    if args.json:
        Path(args.json).write_text(text)

    def row(name: str, value: str, ref: str = "") -> None:
        print(f"{name:42} {value:>24} {ref:>24}")

    print()
    row("measure", "vrcatch_web", "previous" if args.previous else "")
    prev = result.get("previous", {})

    def rate(key: str) -> tuple[str, str]:
        return f"{ours[key]:,.0f} /s", (f"{prev[key]:,.0f} /s" if key in prev else "")

    def lat(key: str) -> tuple[str, str]:
        def cell(r: dict) -> str:
            return f"{r['p50_us']:.0f} / {r['p99_us']:.0f} ({r['cpu_p99_us']:.0f}) us"

        return cell(ours[key]), (cell(prev[key]) if key in prev else "")

    for key in ("fk_batched_per_s", "ik_batched_per_s", "ik_nearest_batched_per_s"):
        row(key.replace("_per_s", ""), *rate(key))
    for key in ("ik_position_batched_per_s", "reachable_per_s", "reachable_box_per_s"):
        row(key.replace("_per_s", ""), *rate(key))
    for key in (
        "fk_single",
        "ik_single",
        "ik_nearest_single",
        "ik_position_single",
        "ik_position_single_worst",
    ):
        row(key + " p50/p99 (cpu p99)", *lat(key))
    row("ik round trip max |fk(ik(T)) - T|", f"{roundtrip:.1e}")
    goals = ours["single_pose_goals"]
    print()
    row(f"single pose, wall p50 / p99 (baseline {args.baseline})", "compiled", "baseline")
    for name, r in goals.items():
        row(
            name,
            f"{r['new']['p50_us']:.1f} / {r['new']['p99_us']:.1f} us",
            f"{r['baseline']['p50_us']:.0f} / {r['baseline']['p99_us']:.0f} us",
        )
        row(
            "  ratio baseline / compiled (p50, p99)",
            f"{r['ratio_p50']:.0f}x, {r['ratio_p99']:.0f}x",
        )
    batched = ours["ik_batched_goal"]
    print()
    row(f"batched, poses/s (baseline {args.baseline})", "compiled (public)", "numpy / baseline")
    for name in ("ik", "ik_nearest"):
        row(
            name,
            f"{batched[name + '_compiled_per_s'] / 1e6:.2f} M/s",
            f"{batched[name + '_numpy_per_s'] / 1e6:.2f} / "
            f"{batched[name + '_baseline_per_s'] / 1e6:.2f} M/s",
        )
        row(
            "  ratio compiled / numpy, / baseline",
            f"{batched[name + '_compiled_per_s'] / batched[name + '_numpy_per_s']:.1f}x, "
            f"{batched[name + '_compiled_per_s'] / batched[name + '_baseline_per_s']:.1f}x",
        )
    row("  compiled = numpy to 1e-12", str(batched["compiled_agrees_1e-12"]))
    first = ours["first_call"]
    row("first single-pose call (cache warm)", f"{first['first_single_pose_call_s']:.2f} s")
    row("  import of the kinematics", f"{first['import_kinematics_s']:.2f} s")
    print()
    print(
        f"goals of issue 18 (load average {', '.join(f'{v:.1f}' for v in os.getloadavg())}; "
        "this machine's plain loop of 10 M additions: "
        + " / ".join(f"{v:.2f}" for v in result["python_loop_10m_additions_s"])
        + " s at the start / end, machines of this kind 0.8-3.3 s):"
    )
    for name in goals:
        r = goals[name]
        p50, p99 = r["new"]["p50_us"], r["new"]["p99_us"]
        ok = p50 <= 10 and p99 <= 30 and r["ratio_p50"] >= 10
        print(
            f"  {name}: p50 {p50:.1f} us (goal <= 10), p99 {p99:.1f} us (goal <= 30), "
            f"ratio {r['ratio_p50']:.0f}x (goal >= 10x): {'met' if ok else 'NOT met'}"
        )
    rate = batched["ik_compiled_per_s"]
    print(
        f"  batched ik: {rate / 1e6:.2f} M poses/s, the public (compiled) path (goal 1.5 M/s "
        f"on an idle core: {'met' if rate >= 1.5e6 else 'NOT met'}); numpy closed form "
        f"{batched['ik_numpy_per_s'] / 1e6:.2f} M/s"
    )
    print("  ikpy beside: the ikpy rows below, same run")
    print()
    print(f"{'ikpy (numerical, full pose)':42} {'cold (HOME_Q)':>22} {'warm (q + 0.1 rad)':>22}")
    for label, key, fmt in (
        ("time per pose (median)", "us_per_pose_median", "{:,.0f} us"),
        ("position error median / max", None, None),
        ("orientation error median / max", None, None),
        ("within 1 mm and 1 mrad", "within_1mm_and_1mrad", "{:.0%}"),
    ):
        cells = []
        for mode in ("cold", "warm"):
            r = ikpy[mode]
            if key is not None:
                cells.append(fmt.format(r[key]))
            elif label.startswith("position"):
                cells.append(
                    f"{r['position_error_median_m']:.1e} / {r['position_error_max_m']:.1e} m"
                )
            else:
                cells.append(
                    f"{r['orientation_error_median_rad']:.1e} / "
                    f"{r['orientation_error_max_rad']:.1e} rad"
                )
        row(label, *cells)
    ratio = result["ratio_ikpy_over_ours"]
    row(
        "ikpy time / our single-pose ik",
        f"{ratio['single_pose_cold']:,.0f}x",
        f"{ratio['single_pose_warm']:,.0f}x",
    )
    row("our batched ik / ikpy throughput", f"{ratio['batched_cold']:,.0f}x")
    row("ikpy chain FK vs ours (max abs)", f"{ikpy['fk_agreement_max_abs']:.1e}")


if __name__ == "__main__":
    main()
