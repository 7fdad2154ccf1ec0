"""Agent benchmark: the 24 named pick-and-place scenes x seeds, with and without faults.

For every scene and seed it runs the full agent (``rule`` brain + ``classic``
perception) in the simulator and asks the physics judge, in three settings:

- V3 (the full system), no fault                 -> ``success_rate``
- V3 and V2 with ``grasp_slip`` injected          -> ``success_rate_fault``: recovery (FDR,
  which V2 lacks) must be what makes the difference
- the agent's own overhead per node visit (everything but simulation, rendering,
  perception, planning, tool motion, brain and memory) -> ``overhead_ms_per_node``

The V2 column under the fault is the baseline measured in the same run. Episodes run in
parallel worker processes (``--workers``). ``--json`` prints one object.

    python benchmarks/agent.py --seeds 3 --workers 2
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor


def _episode(job: tuple) -> dict:
    name, seed, variant, fault, size = job
    logging.basicConfig(level=logging.ERROR)
    from unimanip.sim.agent_episode import run_agent_episode
    from unimanip.sim.config import SimConfig
    from unimanip.sim.scene import load_scene

    w, h = size
    t = time.perf_counter()
    try:
        ep = run_agent_episode(load_scene(name), seed=seed, variant=variant, faults=fault or (),
                               sim_config=SimConfig(wrist_width=w, wrist_height=h),
                               use_memory=False, record_video=False)
    except Exception as exc:  # a crash is a failed episode, reported as such
        return {"scene": name, "seed": seed, "variant": variant, "fault": fault,
                "success": False, "error": f"{type(exc).__name__}: {exc}",
                "wall_s": time.perf_counter() - t}
    return {"scene": name, "seed": seed, "variant": variant, "fault": fault,
            "success": ep.success, "status": ep.status, "reason": ep.judge.reason,
            "reflections": [r["diagnosis"] + ":" + r["action"] for r in ep.reflections],
            "visits": int(ep.timings_ms.get("visits", 0)),
            "overhead_ms": ep.overhead_ms_per_node,
            "wall_s": time.perf_counter() - t}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1))
    ap.add_argument("--size", default="320x240", help="wrist camera WxH")
    ap.add_argument("--scenes", default="", help="comma-separated subset (default: all)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    from unimanip.sim.scene import pick_and_place_scenes

    size = tuple(int(v) for v in args.size.split("x"))
    names = sorted(pick_and_place_scenes()) if not args.scenes else args.scenes.split(",")
    settings = [("V3", None), ("V3", "grasp_slip"), ("V2", "grasp_slip")]
    jobs = [(n, s, v, f, size) for v, f in settings for n in names for s in range(args.seeds)]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        rows = list(pool.map(_episode, jobs))
    wall = time.perf_counter() - t0

    def rate(variant, fault):
        sel = [r for r in rows if r["variant"] == variant and r["fault"] == fault]
        return sum(r["success"] for r in sel) / max(1, len(sel)), sel

    sr, base = rate("V3", None)
    sr3, f3 = rate("V3", "grasp_slip")
    sr2, f2 = rate("V2", "grasp_slip")
    overhead = [r["overhead_ms"] for r in rows if "overhead_ms" in r]
    summary = {
        "episodes": len(rows), "scenes": len(names), "seeds": args.seeds,
        "image_size": args.size, "success_rate": sr,
        "success_rate_fault": {"V2": sr2, "V3": sr3},
        "recovery_gain_points": round(100 * (sr3 - sr2), 1),
        "overhead_ms_per_node": statistics.median(overhead) if overhead else None,
        "overhead_ms_per_node_p95": sorted(overhead)[int(0.95 * (len(overhead) - 1))]
        if overhead else None,
        "wall_time_s": round(wall, 1),
        "failures": [{k: r.get(k) for k in ("scene", "seed", "variant", "fault", "reason",
                                            "status", "reflections", "error")}
                     for r in rows if not r["success"]],
    }
    if args.json:
        print(json.dumps(summary))
        return 0
    print(f"agent benchmark: {len(names)} scenes x {args.seeds} seeds, rule + classic, "
          f"{args.size} wrist images, {args.workers} workers, {wall:.0f} s")
    print(f"{'setting':32s} {'episodes':>8s} {'success':>8s}")
    print(f"{'V3, no fault':32s} {len(base):8d} {100 * sr:7.1f}%")
    print(f"{'V3, grasp_slip':32s} {len(f3):8d} {100 * sr3:7.1f}%")
    print(f"{'V2, grasp_slip (baseline)':32s} {len(f2):8d} {100 * sr2:7.1f}%")
    print(f"recovery gain V3 - V2 under grasp_slip: {100 * (sr3 - sr2):.1f} points")
    print(f"agent overhead per node visit: median {summary['overhead_ms_per_node']:.2f} ms, "
          f"p95 {summary['overhead_ms_per_node_p95']:.2f} ms")
    for f in summary["failures"]:
        print(f"  failed: {f['scene']} s{f['seed']} {f['variant']} {f['fault'] or ''}: "
              f"{f.get('reason') or f.get('error')} {f.get('reflections') or ''}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
