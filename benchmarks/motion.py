"""Motion benchmark: depth frame -> checked trajectory, per stage, with its baselines.

    python benchmarks/motion.py [--seeds 5] [--repeats 3] [--ik-targets 500] [--json]

Three parts, each measured against a baseline in the same run:

1. **Real frames.** Every clutter scene (paper Table III) x ``--seeds``: the simulator
   renders the wrist D435 frame (640x480, its depth noise and edge holes) from a view
   pose above the middle of target and container (``unimanip.motion.views.look_at``), and the planner makes the whole call ``plan_from_observation``: occupancy
   at 1 cm, ESDF, goal IK, A* with r_safe = 0.05 m, shortcutting, Slerp, relaxed IK over
   the path, time parameterisation and the final check. Two motions per frame: the
   *reach* from the observation pose to a pre-grasp 6 cm above the target, and the
   *carry* from there to 8 cm above the container (at least 12 cm high) (the same map, the target and the
   container excluded, as the tools will do). The benchmark, not the planner, reads the
   ground truth to choose those poses. Baselines: the same searches by the plain heapq
   A*, and the ESDF by scipy's distance transform.
2. **Hard cases** (``unimanip.motion.synthetic``): a wall with a small hole, a narrow gap,
   a maze; our C A* against heapq A*: time and path cost.
3. **IK** (``benchmarks/ik.py``): >= 500 reachable random targets per arm, relaxed vs
   strict-only vs pybullet's ``calculateInverseKinematics``, all checked by our FK.

``--json`` prints one object with ``plan_p50_ms``, ``plan_p95_ms`` (whole call),
``stages_p50_ms``, ``stages_p95_ms``, ``search_speedup_vs_heapq`` (hard cases, median
ratio), ``path_cost_ratio_vs_heapq`` (hard cases, median), per-arm IK figures, and the
raw rows.
"""

from __future__ import annotations

import argparse
import json
import logging
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))  # benchmarks/ik.py

log = logging.getLogger("benchmarks.motion")

_STAGES = ("occupancy.depth_filter", "occupancy.backproject", "occupancy.voxelise",
           "occupancy.closing", "occupancy.gravity", "occupancy.unknown", "occupancy.exclusions",
           "occupancy", "esdf", "goal_ik", "search", "smoothing", "orientation", "ik", "timing",
           "check", "total")


def _pct(values, q: float) -> float:
    v = [x for x in values if np.isfinite(x)]
    return float(np.percentile(v, q)) if v else float("nan")


def _box(world, instance_id: str, margin_m: float = 0.01):
    from unimanip.motion.occupancy import ExclusionBox

    lo, hi = world.object_aabb(instance_id)
    return ExclusionBox.axis_aligned((lo + hi) / 2, (hi - lo) / 2 + margin_m, label=instance_id)


def _frames(seeds: int, width: int, height: int):
    """(scene, seed, observation, exclusion boxes, reach goal, carry goal) per clutter frame.

    The frame is taken from a view pose above the middle of target and container; frames
    in which either is still outside the image are skipped (and counted).
    """
    from functools import lru_cache

    from unimanip.errors import UnreachableError
    from unimanip.geometry import top_down
    from unimanip.motion.kinematics import RobotKinematics
    from unimanip.motion.trajectory import smoothstep_move
    from unimanip.motion.views import look_at
    from unimanip.sim.config import SimConfig
    from unimanip.sim.embodiment import SimEmbodiment
    from unimanip.sim.scene import named_scenes
    from unimanip.sim.world import SimWorld

    kin = lru_cache(maxsize=None)(RobotKinematics)
    out, skipped = [], []
    for name, scene in named_scenes().items():
        if scene.suite != "clutter":
            continue
        for seed in range(seeds):
            with SimWorld(scene, seed=seed, config=SimConfig(wrist_width=width,
                                                              wrist_height=height)) as world:
                body = SimEmbodiment(world)
                spec = body.spec
                task = scene.task
                t_lo, t_hi = world.object_aabb(task.target)
                c_lo, c_hi = world.object_aabb(task.container)
                t_c, c_c = (t_lo + t_hi) / 2, (c_lo + c_hi) / 2
                # Look down at the middle of the two, as a perceive step would.
                try:
                    q_view = look_at(kin(spec), (t_c + c_c) / 2 * [1, 1, 0], spec.observe_q).q
                except UnreachableError:
                    q_view = np.asarray(spec.observe_q)
                body.follow_joint_trajectory(smoothstep_move(world.arm_q(), q_view,
                                                             spec.velocity_limits))
                obs = body.observe()
                reach = top_down((t_c[0], t_c[1], t_hi[2] + 0.06), np.arctan2(t_c[1], t_c[0]))
                # Above the 10 cm ceiling of the unknown-space policy: a place pose lower
                # than that can sit in space the camera could not see (then: blocked).
                carry = top_down((c_c[0], c_c[1], max(c_hi[2] + 0.08, 0.12)),
                                 np.arctan2(c_c[1], c_c[0]))
                boxes = [_box(world, task.target), _box(world, task.container)]
                if not (_in_view(obs, t_c) and _in_view(obs, c_c)):
                    # One wrist view does not cover the whole placement region; a frame
                    # whose target or container it missed is no test of the planner
                    # (everything unseen below 10 cm counts as occupied).
                    skipped.append((name, seed))
                    continue
                out.append((name, seed, obs, boxes, reach, carry))
    return out, skipped


def _in_view(obs, point_m, margin: float = 0.1) -> bool:
    """Whether a base-frame point projects inside the image, ``margin`` of it from the edge."""
    from unimanip.motion.views import project

    uv = project(obs.base_T_camera, obs.intrinsics.K, point_m)
    w, h = obs.intrinsics.width, obs.intrinsics.height
    return uv is not None and margin * w <= uv[0] <= (1 - margin) * w \
        and margin * h <= uv[1] <= (1 - margin) * h


def _timed(fn, *args, **kwargs):
    t = time.perf_counter()
    out = fn(*args, **kwargs)
    return out, (time.perf_counter() - t) * 1e3


def real_frames(seeds: int, repeats: int, width: int = 640, height: int = 480) -> dict:
    """Part 1: the whole call on rendered clutter frames, with heapq and scipy baselines."""
    from unimanip.errors import PlanningError
    from unimanip.motion.esdf import compute_esdf, free_space
    from unimanip.motion.kinematics import RobotKinematics
    from unimanip.motion.occupancy import build_occupancy
    from unimanip.motion.planner import MotionPlanner
    from unimanip.motion.search import astar, heapq_astar
    from unimanip.robots import get_robot

    frames, skipped = _frames(seeds, width, height)
    planners: dict[str, MotionPlanner] = {}
    rows, stage_samples = [], {s: [] for s in _STAGES}
    for name, seed, obs, boxes, reach, carry in frames:
        spec_name = "a1"
        planner = planners.setdefault(spec_name, MotionPlanner(RobotKinematics(get_robot(spec_name))))
        row = {"scene": name, "seed": seed}
        try:
            for _ in range(repeats):
                motion = planner.plan_from_observation(obs, reach, exclude_boxes=boxes)
                for s in _STAGES:
                    stage_samples[s].append(motion.timings_ms.get(s, float("nan")))
            row.update(reach_ok=True, reach_total_ms=motion.timings_ms["total"],
                       reach_waypoints=len(motion.waypoints),
                       reach_relaxed=motion.relaxed_waypoints)
            # The carry: same frame, start at the pre-grasp, both objects excluded.
            q_pre = motion.trajectory.positions[-1]
            occ = build_occupancy(obs.depth, obs.intrinsics.K, obs.base_T_camera,
                                  planner.config.occupancy, exclude_boxes=[
                                      *boxes, planner.gripper_box(obs.joint_positions)])
            carry_motion, carry_ms = _timed(planner.plan, q_pre, carry, occ)
            row.update(carry_ok=True, carry_plan_ms=carry_ms)
            # Baselines on this frame: the carry's search by heapq A*, the ESDF by scipy.
            phi = compute_esdf(occ)
            free = free_space(phi, planner.config.r_safe_m)
            s = carry_motion.search
            if s is not None and len(s.path_idx) > 1:
                a, b = tuple(s.path_idx[0]), tuple(s.path_idx[-1])
                c, c_ms = _timed(astar, free, a, b, backend="c")
                h, h_ms = _timed(heapq_astar, free, a, b)
                row.update(search_c_ms=c_ms, search_heapq_ms=h_ms,
                           search_cost_ratio=c.cost_m / h.cost_m if h.cost_m else 1.0)
            _, row["esdf_edt_ms"] = _timed(compute_esdf, occ, backend="edt")
            _, row["esdf_scipy_ms"] = _timed(compute_esdf, occ, backend="scipy")
        except PlanningError as exc:
            row.update(error=f"{type(exc).__name__}: {exc}")
            log.warning("%s seed %d: %s", name, seed, exc)
        rows.append(row)
    return {"rows": rows, "stages": stage_samples, "frame_size": f"{width}x{height}",
            "skipped_out_of_view": skipped}


def figures(out_dir: Path, width: int, height: int) -> list[Path]:
    """The paper's Figs. 6-7 for the first clutter frame: occupancy voxels and ESDF slice."""
    from unimanip.motion.kinematics import RobotKinematics
    from unimanip.motion.occupancy import build_occupancy
    from unimanip.motion.esdf import compute_esdf
    from unimanip.motion.planner import MotionPlanner
    from unimanip.motion.viz import plot_esdf_slice, plot_occupancy
    from unimanip.robots import get_robot

    frames, _ = _frames(1, width, height)
    name, seed, obs, boxes, reach, carry = frames[0]
    planner = MotionPlanner(RobotKinematics(get_robot("a1")))
    occ = build_occupancy(obs.depth, obs.intrinsics.K, obs.base_T_camera,
                          planner.config.occupancy,
                          exclude_boxes=[*boxes, planner.gripper_box(obs.joint_positions)])
    q_pre = planner.plan(obs.joint_positions, reach, occ).trajectory.positions[-1]
    carry_motion = planner.plan(q_pre, carry, occ)
    phi = compute_esdf(occ)
    top = 0.06  # through the objects; the path above is drawn projected
    return [plot_occupancy(occ, out_dir / "occupancy.png", carry_motion.path_m,
                           title=f"{name} seed {seed}: M_final, the carry in red"),
            plot_esdf_slice(phi, occ.grid, out_dir / "esdf.png", top, carry_motion.path_m,
                            title="ESDF")]


def hard_cases(repeats_c: int = 15, repeats_heapq: int = 3) -> list[dict]:
    """Part 2: C A* vs heapq A* on the synthetic hard cases (best-of times, same costs)."""
    from unimanip.motion.search import astar, heapq_astar
    from unimanip.motion.synthetic import hard_cases as cases

    out = []
    for name, case in cases().items():
        c_times, h_times = [], []
        for _ in range(repeats_c):
            c, ms = _timed(astar, case.free, case.start_idx, case.goal_idx, backend="c")
            c_times.append(ms)
        for _ in range(repeats_heapq):
            h, ms = _timed(heapq_astar, case.free, case.start_idx, case.goal_idx)
            h_times.append(ms)
        out.append({"case": name, "shape": list(case.free.shape),
                    "c_ms": statistics.median(c_times), "heapq_ms": statistics.median(h_times),
                    "speedup": statistics.median(h_times) / statistics.median(c_times),
                    "cost_c_m": c.cost_m, "cost_heapq_m": h.cost_m,
                    "cost_ratio": c.cost_m / h.cost_m, "expanded_c": c.expanded,
                    "expanded_heapq": h.expanded})
    return out


def summarise(real: dict, hard: list[dict], ik: list[dict]) -> dict:
    rows = real["rows"]
    ok = [r for r in rows if r.get("reach_ok")]
    stages = real["stages"]
    out = {
        "frames": len(rows), "frame_size": real["frame_size"],
        "frames_out_of_view": len(real["skipped_out_of_view"]),
        "reach_success": len(ok) / max(1, len(rows)),
        "carry_success": sum(1 for r in rows if r.get("carry_ok")) / max(1, len(rows)),
        "plan_p50_ms": _pct(stages["total"], 50), "plan_p95_ms": _pct(stages["total"], 95),
        "stages_p50_ms": {s: round(_pct(v, 50), 3) for s, v in stages.items()},
        "stages_p95_ms": {s: round(_pct(v, 95), 3) for s, v in stages.items()},
        "carry_plan_p50_ms": _pct([r["carry_plan_ms"] for r in rows if "carry_plan_ms" in r], 50),
        "esdf_edt_p50_ms": _pct([r["esdf_edt_ms"] for r in rows if "esdf_edt_ms" in r], 50),
        "esdf_scipy_p50_ms": _pct([r["esdf_scipy_ms"] for r in rows if "esdf_scipy_ms" in r], 50),
        "scene_search_speedup_vs_heapq": _pct(
            [r["search_heapq_ms"] / r["search_c_ms"] for r in rows if "search_c_ms" in r], 50),
        "search_speedup_vs_heapq": statistics.median(h["speedup"] for h in hard),
        "path_cost_ratio_vs_heapq": statistics.median(h["cost_ratio"] for h in hard),
        "hard_cases": hard,
        "failures": [r for r in rows if "error" in r],
    }
    for r in ik:
        out[r["arm"]] = {k: r[k] for k in ("ik_success_relaxed", "ik_success_strict",
                                           "ik_success_pybullet", "ik_median_ms", "ik_p95_ms",
                                           "ik_success_relaxed_warm", "ik_success_pybullet_warm",
                                           "n_targets")}
    return out


def format_report(s: dict) -> str:
    lines = [f"Depth frame -> checked trajectory, {s['frames']} clutter frames at "
             f"{s['frame_size']}, 1 cm voxels (reach ok {s['reach_success']:.0%}, "
             f"carry ok {s['carry_success']:.0%}; {s['frames_out_of_view']} more frames skipped: "
             "target or container outside the wrist view)", "",
             f"{'stage':26s} {'p50 ms':>9s} {'p95 ms':>9s}"]
    for st in _STAGES:
        lines.append(f"{st:26s} {s['stages_p50_ms'][st]:9.2f} {s['stages_p95_ms'][st]:9.2f}")
    lines += ["", f"whole call (reach)          p50 {s['plan_p50_ms']:.1f} ms, "
                  f"p95 {s['plan_p95_ms']:.1f} ms   (target p50 <= 100 ms)",
              f"carry on the same map       p50 {s['carry_plan_p50_ms']:.1f} ms",
              f"ESDF: edt {s['esdf_edt_p50_ms']:.1f} ms vs scipy baseline "
              f"{s['esdf_scipy_p50_ms']:.1f} ms (p50)",
              f"A* on the scenes' carries: {s['scene_search_speedup_vs_heapq']:.0f}x faster "
              "than heapq (p50)", "",
              f"{'hard case':16s} {'grid':>12s} {'C ms':>8s} {'heapq ms':>9s} {'speedup':>8s} "
              f"{'cost C/heapq':>13s}"]
    for h in s["hard_cases"]:
        lines.append(f"{h['case']:16s} {'x'.join(map(str, h['shape'])):>12s} {h['c_ms']:8.2f} "
                     f"{h['heapq_ms']:9.1f} {h['speedup']:7.0f}x {h['cost_ratio']:13.6f}")
    lines.append(f"median speedup {s['search_speedup_vs_heapq']:.0f}x (target >= 10x), "
                 f"cost ratio {s['path_cost_ratio_vs_heapq']:.6f} (target 1 +- 1%)")
    arms = [a for a in ("a1", "rm65") if a in s]
    if arms:
        lines += ["", f"{'IK, cold start':16s} {'relaxed':>8s} {'strict':>8s} {'pybullet':>9s} "
                      f"{'median ms (warm)':>17s}"]
        for a in arms:
            r = s[a]
            lines.append(f"{a + ' (' + str(r['n_targets']) + ')':16s} "
                         f"{r['ik_success_relaxed']:8.1%} {r['ik_success_strict']:8.1%} "
                         f"{r['ik_success_pybullet']:9.1%} {r['ik_median_ms']:17.3f}")
    for f in s["failures"]:
        lines.append(f"FAILED {f['scene']} seed {f['seed']}: {f['error']}")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5, help="seeds per clutter scene")
    ap.add_argument("--repeats", type=int, default=3, help="timed calls per frame")
    ap.add_argument("--ik-targets", type=int, default=500, help="IK targets per arm (0: skip)")
    ap.add_argument("--size", default="640x480", help="wrist frame WxH")
    ap.add_argument("--figures", type=Path, default=None,
                    help="also write the occupancy and ESDF pictures of the first frame here")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.WARNING)
    w, h = (int(v) for v in args.size.lower().split("x"))
    real = real_frames(args.seeds, args.repeats, w, h)
    hard = hard_cases()
    ik = []
    if args.ik_targets > 0:
        from ik import run_ik_benchmark

        ik = [run_ik_benchmark(arm, n_targets=args.ik_targets, n_marginal=0)
              for arm in ("a1", "rm65")]
    s = summarise(real, hard, ik)
    if args.figures is not None:
        s["figures"] = [str(f) for f in figures(args.figures, w, h)]
    if args.json:
        s["rows"] = real["rows"]
        print(json.dumps(s, default=float))
    else:
        print(format_report(s))
    return 0


if __name__ == "__main__":
    sys.exit(main())
