"""Perception benchmark: grounding, poses and time per frame, classic beside oracle.

    python benchmarks/perception.py [--seeds 5] [--backends classic,oracle] [--size 640x480]
                                    [--workers 2] [--json]

Every named scene x ``--seeds``: the simulator scans the table with the wrist camera
(the scan views of ``unimanip.motion.views``), the pipeline builds the SOSG from the
frames alone, and the command's target and container phrases ("the orange", "the
yellow plate") are grounded on it. Only here, in the benchmark, is the result compared
with the simulator's ground truth:

* grounding accuracy: both phrases resolve to a node whose nearest true object is the
  right one (within 5 cm);
* distractor confusion: a phrase resolved to a distractor object;
* centroid error (cm) and extents error (cm) of every node matched to a true object of
  its category (nearest centre within 5 cm), and of the targets alone;
* time per frame: the pipeline's own time (detector + 3-D + SOSG), rendering excluded;
* unseen-noun accuracy: the lexicon + sentence embedder on ``tests/data/unseen_nouns.yaml``.

The oracle backend reads the simulator's segmentation: it is the upper bound, labelled
as such. ``--json`` prints ``{"backends": {name: {...}}}`` with ``grounding_accuracy``,
``distractor_confusion``, ``centroid_err_median_cm``, ``centroid_err_p95_cm``,
``unseen_noun_accuracy`` and ``ms_per_frame`` per backend.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
_MATCH_M = 0.05


def phrase_of(spec) -> str:
    """How a command names an object: "the yellow plate", "the orange"."""
    return "the " + spec.name.replace("_", " ")


def _episode(args) -> dict:
    name, seed, backend, size = args
    from unimanip.perception.grounding import ground
    from unimanip.sim.config import SimConfig
    from unimanip.sim.objects import load_object_library
    from unimanip.sim.perception_run import perceive_scene
    from unimanip.sim.scene import named_scenes

    scene = named_scenes()[name]
    lib = load_object_library()
    w, h = size
    run = perceive_scene(scene, seed=seed, backend=backend,
                         config=SimConfig(wrist_width=w, wrist_height=h))
    truth = run.truth
    sosg = run.result.sosg
    task = scene.task
    row = {"scene": name, "seed": seed, "backend": backend, "views": len(run.frames),
           "ms": run.result.timings_ms.get("total", 0.0), "nodes": len(sosg)}

    def nearest_true(p):
        best = min(truth.values(), key=lambda t: np.linalg.norm(t.centre_m[:2] - p[:2]))
        return best, float(np.linalg.norm(best.centre_m[:2] - p[:2]))

    ok = True
    for role, iid in (("target", task.target), ("container", task.container)):
        spec = lib[scene_object(scene, iid)]
        g = ground(phrase_of(spec), sosg)
        entry = {"phrase": phrase_of(spec), "outcome": g.kind}
        if g.found:
            t, d = nearest_true(g.node.position_m)
            entry.update(node=g.node.id, nearest=t.instance_id, dist_m=d)
            right = t.instance_id == iid and d <= _MATCH_M
            entry["correct"] = right
            entry["distractor"] = t.instance_id not in (task.target, task.container)
            if right:
                entry["centroid_err_cm"] = 100 * float(np.linalg.norm(g.node.position_m - t.centre_m))
        else:
            entry.update(correct=False, distractor=False)
        ok &= entry["correct"]
        row[role] = entry
    row["grounded"] = bool(ok)
    # Every node against the true object of its category nearest to it.
    errs, ext = [], []
    for node in sosg.nodes():
        cands = [t for t in truth.values() if t.category == node.category]
        if not cands:
            continue
        t = min(cands, key=lambda t: np.linalg.norm(t.centre_m - node.position_m))
        e = float(np.linalg.norm(t.centre_m - node.position_m))
        if e <= _MATCH_M:
            errs.append(100 * e)
            est = np.sort(node.kinematic.extents_m[:2])
            ext.append(100 * float(np.abs(np.append(est, node.kinematic.extents_m[2])
                                          - np.append(np.sort(t.extents_m[:2]), t.extents_m[2])).max()))
    row["centroid_errs_cm"] = errs
    row["extents_errs_cm"] = ext
    row["missed"] = len(truth) - len(errs)
    return row


def scene_object(scene, instance_id: str) -> str:
    return next(o.object for o in scene.objects if o.instance_id == instance_id)


def unseen_noun_accuracy() -> tuple[float, list, float]:
    """(share of the everyday unseen nouns mapped right, the misses, share of unrelated
    nouns correctly mapped to nothing), from tests/data/unseen_nouns.yaml."""
    import yaml

    from unimanip.perception.lexicon import default_lexicon

    data = yaml.safe_load((ROOT / "tests" / "data" / "unseen_nouns.yaml").read_text())
    lex = default_lexicon()
    wrong = []
    for noun, expected in data["positives"].items():
        got = lex.resolve_noun(noun).category
        if got != expected:
            wrong.append((noun, expected, got))
    negatives = data.get("negatives", [])
    kept_out = sum(lex.resolve_noun(n).category is None for n in negatives)
    return (1.0 - len(wrong) / max(1, len(data["positives"])), wrong,
            kept_out / max(1, len(negatives)))


def summarise(rows: list[dict], backend: str, unseen: float | None) -> dict:
    mine = [r for r in rows if r["backend"] == backend]
    errs = [e for r in mine for e in r["centroid_errs_cm"]]
    ext = [e for r in mine for e in r["extents_errs_cm"]]
    tgt = [r[k]["centroid_err_cm"] for r in mine for k in ("target", "container")
           if "centroid_err_cm" in r[k]]
    phrases = [r[k] for r in mine for k in ("target", "container")]
    frames = sum(r["views"] for r in mine)
    pct = (lambda v, q: float(np.percentile(v, q)) if v else float("nan"))
    return {
        "backend": backend, "ground_truth": backend == "oracle", "episodes": len(mine),
        "grounding_accuracy": sum(r["grounded"] for r in mine) / max(1, len(mine)),
        "distractor_confusion": sum(p.get("distractor", False) for p in phrases) / max(1, len(phrases)),
        "not_found_or_ambiguous": sum(p["outcome"] != "unique" for p in phrases) / max(1, len(phrases)),
        "centroid_err_median_cm": pct(errs, 50), "centroid_err_p95_cm": pct(errs, 95),
        "target_centroid_err_median_cm": pct(tgt, 50), "target_centroid_err_p95_cm": pct(tgt, 95),
        "extents_err_median_cm": pct(ext, 50), "extents_err_p95_cm": pct(ext, 95),
        "objects_missed": sum(r["missed"] for r in mine),
        "objects_total": sum(r["missed"] + len(r["centroid_errs_cm"]) for r in mine),
        "ms_per_frame": sum(r["ms"] for r in mine) / max(1, frames),
        "unseen_noun_accuracy": unseen,
        "failures": [{"scene": r["scene"], "seed": r["seed"], "target": r["target"],
                      "container": r["container"]} for r in mine if not r["grounded"]],
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--backends", default="classic,oracle")
    ap.add_argument("--size", default="640x480")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--suite", default=None, help="only this suite (vla, clutter)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    from unimanip.sim.scene import PICK_AND_PLACE_SUITES, named_scenes

    w, h = (int(v) for v in args.size.lower().split("x"))
    backends = [b.strip() for b in args.backends.split(",") if b.strip()]
    names = [n for n, s in named_scenes().items()
             if (s.suite in PICK_AND_PLACE_SUITES if args.suite is None else s.suite == args.suite)]
    jobs = [(n, s, b, (w, h)) for b in backends for n in names for s in range(args.seeds)]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(_episode, jobs))
    wall = time.perf_counter() - t0
    unseen, wrong, kept_out = unseen_noun_accuracy()
    out = {"backends": {b: summarise(rows, b, unseen if b != "oracle" else None)
                        for b in backends},
           "unseen_noun_misses": wrong, "unrelated_nouns_rejected": kept_out,
           "wall_time_s": round(wall, 1),
           "frame_size": f"{w}x{h}"}
    if args.json:
        print(json.dumps(out, default=float))
        return 0
    cols = ("grounding_accuracy", "distractor_confusion", "not_found_or_ambiguous",
            "centroid_err_median_cm", "centroid_err_p95_cm", "target_centroid_err_median_cm",
            "extents_err_median_cm", "objects_missed", "ms_per_frame", "unseen_noun_accuracy")
    print(f"{len(names)} scenes x {args.seeds} seeds at {w}x{h}, {wall:.0f} s\n")
    print(f"{'metric':32s}" + "".join(f"{b:>14s}" for b in backends))
    for c in cols:
        vals = []
        for b in backends:
            v = out["backends"][b][c]
            vals.append("-" if v is None else (f"{v:14.3f}" if isinstance(v, float) else f"{v:14d}"))
        print(f"{c:32s}" + "".join(f"{v:>14s}" for v in vals))
    print("(oracle = the simulator's segmentation: an upper bound, not a result)")
    for b in backends:
        for f in out["backends"][b]["failures"][:10]:
            print(f"{b} FAILED {f['scene']} seed {f['seed']}: target {f['target']}, "
                  f"container {f['container']}")
    if wrong:
        print("unseen nouns missed:", ", ".join(f"{n}->{g} (want {e})" for n, e, g in wrong))
    return 0


if __name__ == "__main__":
    sys.exit(main())
