"""Perception benchmark: grounding, poses and time per frame, classic beside oracle.

    python benchmarks/perception.py [--seeds 5] [--backends classic,oracle] [--size 640x480]
                                    [--variation none|standard|wide] [--suite S]
                                    [--scenes named|external|all] [--workers 2] [--json]

Every scene x ``--seeds``: the simulator scans the table with the wrist camera (the scan
views of ``unimanip.motion.views``), the pipeline builds the SOSG from the frames alone,
and phrases naming the scene's objects are grounded on it. The scenes are the 24 named
pick-and-place scenes (the vla and clutter suites) and the external suites' scenes
(CLIPort, Code-as-Policies, VIMA, CALVIN: ``unimanip.sim.external``), rendered with the
simulator's variation level (``--variation``, default ``standard``: object scale,
colour, light, table, exposure and white balance drawn per episode; see
docs/variation.md). Only here, in the benchmark, is the result compared with the
simulator's ground truth.

The phrases: on a named scene, the command's target and container ("the orange", "the
yellow plate", as the object library names them); on an external scene, every object
as the suite's own words name it ("the cyan bowl", "the red block": its colour word and
kind). A phrase's *referents* are the true objects it names (same library entry on a
named scene; same colour word and kind on an external one). A phrase is

* **right** when it names one object and resolves "unique" to a node that is that object
  (the node's centre inside the object's footprint, else its nearest true centre within
  5 cm), or names several and resolves "ambiguous";
* **confident-wrong** when it resolves "unique" to a node of another object, or to one
  of several equal referents (a guess the robot would act on);
* otherwise **hedged** (ambiguous or not found where one object was meant): safe, but a
  failure of grounding.

Reported per backend, overall and per suite: ``grounding_accuracy`` (share of phrases
right), ``confident_wrong`` (share of phrases confident-wrong), ``episode_grounding_
accuracy`` (episodes with every phrase right), distractor confusion, centroid and
extents errors (cm) of every node matched to a true object of its category (nearest
centre within 5 cm) and of the phrases' nodes, time per frame (the pipeline's own time,
rendering excluded). Beside them: ``palette_accuracy`` (the external suites' colour
palettes named under the simulator's lighting, ``unimanip.sim.palette_check``) and
``unseen_noun_accuracy`` (the lexicon on the held-out half of
``tests/data/unseen_nouns.yaml``: the odd-indexed positives, which no setting was tuned
on; ``unseen_noun_accuracy_all`` is the whole list).

The oracle backend reads the simulator's segmentation: it is the upper bound, labelled
as such. ``--json`` prints ``{"backends": {name: {...}}, "palette_accuracy": ...,
"unseen_noun_accuracy": ...}``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from unimanip.sim.evaluation import VARIATION_LEVELS

ROOT = Path(__file__).resolve().parents[1]
_MATCH_M = 0.05


def phrase_of(spec) -> str:
    """How a named scene's command names an object: "the yellow plate", "the orange"."""
    return "the " + spec.name.replace("_", " ")


def external_phrase_of(spec) -> str:
    """How an external suite's instruction names an object: its colour word and kind."""
    words = [spec.colour or "", spec.category.replace("_", " ")]
    return "the " + " ".join(w for w in words if w)


def _phrases(scene, lib, external: bool) -> list[tuple[str, list[str]]]:
    """(phrase, the instance ids it names) for the objects a scene's grounding is judged on."""
    spec_of = {o.instance_id: lib[o.object] for o in scene.objects}
    if external:
        key = lambda sp: external_phrase_of(sp)     # noqa: E731
        ids = [o.instance_id for o in scene.objects]
    else:
        key = lambda sp: phrase_of(sp)              # noqa: E731
        ids = [i for i in (scene.task.target, scene.task.container) if i]
    out, seen = [], set()
    for iid in ids:
        phrase = key(spec_of[iid])
        if phrase in seen:
            continue
        seen.add(phrase)
        out.append((phrase, [j for j, sp in spec_of.items() if key(sp) == phrase]))
    return out


def _sim_config(size, variation: str):
    from unimanip.sim.config import SimConfig

    w, h = size
    return SimConfig(wrist_width=w, wrist_height=h, variation=variation)


def _episode(args) -> dict:
    name, seed, backend, size, variation = args
    from unimanip.perception.grounding import ground
    from unimanip.sim.perception_run import perceive_scene

    scene = _all_scenes()[name]
    external = scene.suite not in _named_suites()
    lib = scene.library()
    run = perceive_scene(scene, seed=seed, backend=backend, config=_sim_config(size, variation))
    truth = run.truth
    sosg = run.result.sosg
    row = {"scene": name, "suite": scene.suite, "seed": seed, "backend": backend,
           "views": len(run.frames), "ms": run.result.timings_ms.get("total", 0.0),
           "nodes": len(sosg)}

    def nearest_true(p):
        """The true object a node at ``p`` is: of those whose footprint (box in the
        plane, 1 cm margin) holds ``p`` -- a cabinet's node sits where its front was
        seen, not at its box's centre -- the one with the nearest centre in 3-D (a block
        on a plate, the plate under it), else the nearest centre in the plane; and the
        distance (0 inside a footprint)."""
        inside = [t for t in truth.values()
                  if np.all(np.abs(p[:2] - t.centre_m[:2]) <= t.extents_m[:2] / 2 + 0.01)]
        if inside:
            return min(inside, key=lambda t: float(np.linalg.norm(t.centre_m - p))), 0.0
        best = min(truth.values(), key=lambda t: np.linalg.norm(t.centre_m[:2] - p[:2]))
        return best, float(np.linalg.norm(best.centre_m[:2] - p[:2]))

    named = {i for _, ids in _phrases(scene, lib, external) for i in ids}
    phrases = []
    for phrase, referents in _phrases(scene, lib, external):
        g = ground(phrase, sosg)
        entry = {"phrase": phrase, "referents": referents, "outcome": g.kind,
                 "verdict": "hedged", "distractor": False}
        if g.found:
            t, d = nearest_true(g.node.position_m)
            entry.update(node=g.node.id, nearest=t.instance_id, dist_m=d)
            hit = t.instance_id in referents and d <= _MATCH_M
            entry["verdict"] = "right" if hit and len(referents) == 1 else "confident_wrong"
            entry["distractor"] = t.instance_id not in named
            if hit:
                entry["centroid_err_cm"] = 100 * float(np.linalg.norm(g.node.position_m - t.centre_m))
        elif len(referents) > 1 and g.kind == "ambiguous":
            entry["verdict"] = "right"
        phrases.append(entry)
    row["phrases"] = phrases
    row["grounded"] = all(p["verdict"] == "right" for p in phrases)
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


def _named_suites() -> tuple[str, ...]:
    from unimanip.sim.scene import PICK_AND_PLACE_SUITES

    return tuple(PICK_AND_PLACE_SUITES)


def _all_scenes() -> dict:
    from unimanip.sim.external import external_scenes
    from unimanip.sim.scene import named_scenes

    scenes = {n: s for n, s in named_scenes().items() if s.suite in _named_suites()}
    scenes.update(external_scenes())
    return scenes


def select_scenes(which: str, suite: str | None) -> list[str]:
    """Scene names for ``--scenes`` (named | external | all) and ``--suite``."""
    named = _named_suites()
    out = []
    for n, s in _all_scenes().items():
        kind = "named" if s.suite in named else "external"
        if which != "all" and kind != which:
            continue
        if suite is not None and s.suite != suite:
            continue
        out.append(n)
    return out


def unseen_noun_accuracy() -> dict:
    """The lexicon on tests/data/unseen_nouns.yaml: the share of everyday unseen nouns
    mapped right on the held-out half (odd-indexed positives: the WordNet settings were
    set on the even half, see perception/data/lexicon.yaml) and on the whole list, the
    misses, and the share of unrelated nouns correctly mapped to nothing."""
    import yaml

    from unimanip.perception.lexicon import default_lexicon

    data = yaml.safe_load((ROOT / "tests" / "data" / "unseen_nouns.yaml").read_text())
    lex = default_lexicon()
    rows = [(noun, expected, lex.resolve_noun(noun).category)
            for noun, expected in data["positives"].items()]
    heldout = rows[1::2]
    negatives = data.get("negatives", [])
    kept_out = sum(lex.resolve_noun(n).category is None for n in negatives)
    share = lambda rs: sum(e == g for _, e, g in rs) / max(1, len(rs))   # noqa: E731
    return {"heldout": share(heldout), "all": share(rows),
            "misses": [r for r in rows if r[1] != r[2]],
            "unrelated_rejected": kept_out / max(1, len(negatives))}


def palette_accuracy() -> dict:
    """The external suites' palettes named under the simulator's lighting."""
    from unimanip.sim.palette_check import palette_accuracy as check

    return check()


def _rate(phrases: list[dict], verdict: str) -> float:
    return sum(p["verdict"] == verdict for p in phrases) / max(1, len(phrases))


def summarise(rows: list[dict], backend: str, unseen: float | None) -> dict:
    mine = [r for r in rows if r["backend"] == backend]
    errs = [e for r in mine for e in r["centroid_errs_cm"]]
    ext = [e for r in mine for e in r["extents_errs_cm"]]
    phrases = [p for r in mine for p in r["phrases"]]
    tgt = [p["centroid_err_cm"] for p in phrases if "centroid_err_cm" in p]
    frames = sum(r["views"] for r in mine)
    pct = (lambda v, q: float(np.percentile(v, q)) if v else float("nan"))
    suites = {}
    for suite in sorted({r["suite"] for r in mine}):
        sp = [p for r in mine if r["suite"] == suite for p in r["phrases"]]
        suites[suite] = {"phrases": len(sp), "grounding_accuracy": _rate(sp, "right"),
                         "confident_wrong": _rate(sp, "confident_wrong"),
                         "hedged": _rate(sp, "hedged")}
    return {
        "backend": backend, "ground_truth": backend == "oracle", "episodes": len(mine),
        "phrases": len(phrases),
        "grounding_accuracy": _rate(phrases, "right"),
        "confident_wrong": _rate(phrases, "confident_wrong"),
        "hedged": _rate(phrases, "hedged"),
        "episode_grounding_accuracy": sum(r["grounded"] for r in mine) / max(1, len(mine)),
        "distractor_confusion": sum(p["distractor"] for p in phrases) / max(1, len(phrases)),
        "centroid_err_median_cm": pct(errs, 50), "centroid_err_p95_cm": pct(errs, 95),
        "target_centroid_err_median_cm": pct(tgt, 50), "target_centroid_err_p95_cm": pct(tgt, 95),
        "extents_err_median_cm": pct(ext, 50), "extents_err_p95_cm": pct(ext, 95),
        "objects_missed": sum(r["missed"] for r in mine),
        "objects_total": sum(r["missed"] + len(r["centroid_errs_cm"]) for r in mine),
        "ms_per_frame": sum(r["ms"] for r in mine) / max(1, frames),
        "unseen_noun_accuracy": unseen,
        "suites": suites,
        "failures": [{"scene": r["scene"], "seed": r["seed"],
                      "phrases": [p for p in r["phrases"] if p["verdict"] != "right"]}
                     for r in mine if not r["grounded"]],
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--backends", default="classic,oracle")
    ap.add_argument("--size", default="640x480")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--variation", choices=VARIATION_LEVELS, default="standard")
    ap.add_argument("--scenes", choices=("named", "external", "all"), default="all")
    ap.add_argument("--suite", default=None, help="only this suite (vla, clutter, cliport, cap, vima, calvin)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)

    if args.seeds < 1 or args.workers < 1:
        ap.error("--seeds and --workers must be at least 1")
    try:
        w, h = (int(v) for v in args.size.lower().split("x"))
    except ValueError:
        ap.error(f"--size must be WIDTHxHEIGHT, got {args.size!r}")
    backends = [b.strip() for b in args.backends.split(",") if b.strip()]
    names = select_scenes(args.scenes, args.suite)
    if not names:
        ap.error(f"no scenes for --scenes {args.scenes} --suite {args.suite}")
    jobs = [(n, s, b, (w, h), args.variation) for b in backends for n in names
            for s in range(args.seeds)]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(_episode, jobs))
    wall = time.perf_counter() - t0
    nouns = unseen_noun_accuracy()
    palette = palette_accuracy()
    out = {"backends": {b: summarise(rows, b, nouns["heldout"] if b != "oracle" else None)
                        for b in backends},
           "palette_accuracy": palette["accuracy"],
           "palette": palette,
           "unseen_noun_accuracy": nouns["heldout"],
           "unseen_noun_accuracy_all": nouns["all"],
           "unseen_noun_misses": nouns["misses"],
           "unrelated_nouns_rejected": nouns["unrelated_rejected"],
           "variation": args.variation, "scenes": len(names), "seeds": args.seeds,
           "wall_time_s": round(wall, 1), "frame_size": f"{w}x{h}"}
    if args.json:
        print(json.dumps(out, default=float))
        return 0
    cols = ("grounding_accuracy", "confident_wrong", "hedged", "episode_grounding_accuracy",
            "distractor_confusion", "centroid_err_median_cm", "centroid_err_p95_cm",
            "target_centroid_err_median_cm", "extents_err_median_cm", "objects_missed",
            "ms_per_frame", "unseen_noun_accuracy")
    print(f"{len(names)} scenes x {args.seeds} seeds at {w}x{h}, variation {args.variation}, "
          f"{wall:.0f} s\n")
    print(f"{'metric':32s}" + "".join(f"{b:>14s}" for b in backends))
    for c in cols:
        vals = []
        for b in backends:
            v = out["backends"][b][c]
            vals.append("-" if v is None else (f"{v:14.3f}" if isinstance(v, float) else f"{v:14d}"))
        print(f"{c:32s}" + "".join(f"{v:>14s}" for v in vals))
    print("(oracle = the simulator's segmentation: an upper bound, not a result)\n")
    print(f"{'suite':10s}" + "".join(f"{b + ' right / wrong':>26s}" for b in backends))
    for suite in sorted({r["suite"] for r in rows}):
        cells = []
        for b in backends:
            st = out["backends"][b]["suites"].get(suite)
            cells.append(f"{st['grounding_accuracy']:12.3f} / {st['confident_wrong']:.3f}"
                         if st else "-")
        print(f"{suite:10s}" + "".join(f"{c:>26s}" for c in cells))
    print(f"\npalette naming: {palette['accuracy']:.3f}")
    print(f"unseen nouns (held-out half): {nouns['heldout']:.3f}; whole list {nouns['all']:.3f}")
    for b in backends:
        for f in out["backends"][b]["failures"][:12]:
            bad = "; ".join(f"{p['phrase']} -> {p['outcome']} ({p['verdict']})" for p in f["phrases"])
            print(f"{b} FAILED {f['scene']} seed {f['seed']}: {bad}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
