"""Oracle success over the named scenes: is every task solvable in our physics?

    python benchmarks/oracle.py [--seeds 3] [--workers 2] [--json] [--suite vla]

Prints a table per scene (successes over seeds, the first failure's reason) and the
overall rate; the foundation's target is >= 95% over 24 scenes x 3 seeds.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor


def _episode(args):
    name, seed, robot = args
    from unimanip.sim.config import SimConfig
    from unimanip.sim.episode import run_oracle_episode
    from unimanip.sim.scene import named_scenes

    cfg = SimConfig(wrist_width=160, wrist_height=120)
    r = run_oracle_episode(named_scenes()[name], seed=seed, robot=robot, config=cfg)
    return {"scene": name, "seed": seed, "robot": r.robot, "success": r.success,
            "reason": r.judge.reason, "failure": r.failure, "sim_time_s": r.sim_time_s,
            "wall_time_s": r.wall_time_s, "target_grasped": r.judge.target_grasped,
            "distractors_grasped": r.judge.distractors_grasped}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--suite", default=None)
    ap.add_argument("--robot", default=None, help="override every scene's robot")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)

    from unimanip.sim.scene import PICK_AND_PLACE_SUITES, named_scenes

    names = [n for n, s in named_scenes().items()
             if (s.suite in PICK_AND_PLACE_SUITES if args.suite is None else s.suite == args.suite)]
    jobs = [(n, seed, args.robot) for n in names for seed in range(args.seeds)]
    start = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(_episode, jobs))
    wall = time.perf_counter() - start
    ok = sum(r["success"] for r in rows)
    summary = {"episodes": len(rows), "successes": ok, "success_rate": ok / len(rows),
               "wall_time_s": round(wall, 1),
               "mean_sim_time_s": round(sum(r["sim_time_s"] for r in rows) / len(rows), 2),
               "mean_wall_time_s": round(sum(r["wall_time_s"] for r in rows) / len(rows), 2),
               "failures": [r for r in rows if not r["success"]]}
    if args.json:
        print(json.dumps(summary))
        return 0
    print(f"{'scene':45s} {'ok':>5s}  first failure")
    for n in names:
        mine = [r for r in rows if r["scene"] == n]
        bad = [r for r in mine if not r["success"]]
        why = f"seed {bad[0]['seed']}: {bad[0]['reason']} {bad[0]['failure']}" if bad else ""
        print(f"{n:45s} {sum(r['success'] for r in mine):>2d}/{len(mine):<2d}  {why}")
    print(f"\noracle success: {ok}/{len(rows)} = {100 * ok / len(rows):.1f}%  "
          f"(mean {summary['mean_sim_time_s']} s simulated, {summary['mean_wall_time_s']} s wall "
          f"per episode; {wall:.0f} s total on {args.workers} workers)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
