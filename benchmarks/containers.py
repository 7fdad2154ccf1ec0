"""Containers of every size and shape: a confusion table of the classic pipeline.

    python benchmarks/containers.py [--seeds 1] [--scenes a,b] [--external] [--json]

Renders the scenes of ``tests/perception/container_layouts.py`` (bowls of 10-25 cm in
several colours, plates, trays, frames, pallets, pans, open boxes, bins, rings, peg
boards, cubes, packing boxes), scans each with the wrist camera, runs the classic
pipeline and matches every true object to the node nearest its centre (within 5 cm, or a
quarter of its narrow side for a big one). Prints, per true kind, the labels given
(``-`` for nothing found). Only here is the simulator's ground truth read, to judge.

``--external`` also perceives the external suites' scenes that hold containers and
tables, per (suite, library category), the labels their containers get.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "perception"))

import container_layouts as layouts  # noqa: E402

SIZE = (320, 240)


def _match(run, iid) -> str:
    truth = run.truth[iid]
    limit = max(0.05, 0.25 * float(min(truth.extents_m[:2])))
    best, label = limit, "-"
    for n in run.result.sosg.nodes():
        d = float(np.linalg.norm(n.position_m[:2] - truth.centre_m[:2]))
        if d < best:
            best, label = d, n.category
    return label


def confusion(seeds=(0,), names=None) -> dict[str, Counter]:
    from unimanip.sim.config import SimConfig
    from unimanip.sim.perception_run import perceive_scene

    table: dict[str, Counter] = defaultdict(Counter)
    cfg = SimConfig(wrist_width=SIZE[0], wrist_height=SIZE[1])
    for name in names or layouts.SCENES:
        for seed in seeds:
            run = perceive_scene(layouts.load(name), seed=seed, config=cfg)
            for iid, kind in layouts.true_kinds(name).items():
                table[kind][_match(run, iid)] += 1
    return table


def external(seeds=(0,)) -> dict[str, Counter]:
    from unimanip.sim.config import SimConfig
    from unimanip.sim.external import external_scenes
    from unimanip.sim.perception_run import perceive_scene

    table: dict[str, Counter] = defaultdict(Counter)
    cfg = SimConfig(wrist_width=SIZE[0], wrist_height=SIZE[1])
    for name, scene in external_scenes().items():
        lib = scene.library()
        places = [o for o in scene.objects if lib[o.object].is_container
                  and lib[o.object].shape != "cabinet"]
        if not places:
            continue
        for seed in seeds:
            run = perceive_scene(scene, seed=seed, config=cfg)
            for o in places:
                spec = lib[o.object]
                table[f"{scene.suite}:{spec.category}"][_match(run, o.instance_id)] += 1
    return table


def _print(table: dict[str, Counter], title: str) -> None:
    print(title)
    for kind in sorted(table):
        c = table[kind]
        n = sum(c.values())
        cells = ", ".join(f"{lab} {k}" for lab, k in c.most_common())
        print(f"  {kind:<22} n={n:<3} {cells}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=1)
    ap.add_argument("--scenes", default="")
    ap.add_argument("--external", action="store_true")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    seeds = tuple(range(a.seeds))
    names = [s for s in a.scenes.split(",") if s] or None
    out = {"layouts": confusion(seeds, names)}
    if a.external:
        out["external"] = external(seeds)
    if a.json:
        print(json.dumps({k: {kk: dict(vv) for kk, vv in v.items()} for k, v in out.items()}))
    else:
        _print(out["layouts"], "true kind -> labels given (container layouts)")
        if "external" in out:
            _print(out["external"], "external suites: suite:category -> labels given")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
