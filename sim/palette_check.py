"""How well the colour namer names the benchmarks' palettes under the simulator's light.

A held-out check of :mod:`unimanip.perception.colour`, which is calibrated on the XKCD
colour survey, never on these palettes: a cube and a bowl of every plain colour of the
CLIPort, Code-as-Policies and VIMA palettes (and CALVIN's three blocks) are rendered by
the simulator (TinyRenderer, the default :class:`~unimanip.sim.camera.Lighting`) under
the wrist camera, the pixels of each object (the simulator's segmentation: this is an
evaluation tool, like the perception benchmark, and lives in ``sim/`` for that reason)
are named with :func:`~unimanip.perception.colour.dominant_colour`, and the name is
compared with the palette's own word for the colour.

The rule for "right": the name given is the palette word's colour name
(``lexicon.normalise_colour(word)``: "gray" -> grey) or a near name of it, i.e.
``lexicon.colour_similarity(word, name) >= NEAR`` with ``NEAR`` the near-colour
threshold of :mod:`unimanip.perception.colour` (``NEAR_COLOUR_SIMILARITY``; the query
resolver accepts a near colour when no exact one is seen at the same threshold). Exact
agreement is reported too.

Lighting variation is applied to the rendered pixels afterwards, in linear light, the
way :class:`~unimanip.sim.camera.ColourResponse` does it (exposure error in stops,
white-balance gains): see :func:`palette_accuracy`'s ``responses``.

Run it::

    python -m unimanip.sim.palette_check            # default light, plus the variations
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Optional, Sequence

import numpy as np

log = logging.getLogger(__name__)

__all__ = ["PaletteObject", "RenderedObject", "lighting_variations", "palette_accuracy",
           "palette_objects", "render_palette", "score_palette"]

_EXTERNAL = Path(__file__).parent / "external" / "data"
SUITES: dict[str, str] = {
    "cliport": "cliport_objects.yaml",  # cliport/utils/utils.py COLORS (Tableau palette)
    "cap": "cap_objects.yaml",          # code_as_policies Interactive_Demo.ipynb COLORS
    "vima": "vima_objects.yaml",        # vima_bench textures.py plain RGB textures
    "calvin": "calvin_objects.yaml",    # calvin_env block URDFs (red, blue, pink)
}
"""Suite -> its object library in ``sim/external/data`` (each file cites its source)."""
KINDS = ("block", "bowl")


@dataclass(frozen=True)
class PaletteObject:
    """One object of a palette colour, as its suite's object library defines it."""

    suite: str
    word: str
    """The palette's word for the colour ("cyan", "gray", "olive")."""
    kind: str
    """"block" or "bowl"."""
    key: str
    """Object-library key (``cliport_cyan_bowl``)."""
    rgb: tuple[int, int, int]
    """The library's albedo, sRGB 0-255."""


@dataclass
class RenderedObject:
    """A palette object as the wrist camera saw it."""

    obj: PaletteObject
    pixels: np.ndarray
    """(N, 3) uint8 sRGB of the object's pixels (ground-truth segmentation)."""


def palette_objects(suites: Sequence[str] = tuple(SUITES)) -> list[PaletteObject]:
    """Every ``{suite}_{colour}_block`` / ``_bowl`` of the suites' object libraries."""
    from unimanip.sim.objects import library_for

    out: list[PaletteObject] = []
    for suite in suites:
        lib = library_for((_EXTERNAL / SUITES[suite],))
        for key, spec in lib.items():
            for kind in KINDS:
                if key == f"{suite}_{spec.colour.replace(' ', '_')}_{kind}":
                    rgb = tuple(int(round(255 * float(c))) for c in spec.rgba[:3])
                    out.append(PaletteObject(suite, spec.colour, kind, key, rgb))
    return out


# Two colours a view: their bowls behind, their blocks in front (base frame, metres),
# inside the default observation view and clear of each other.
_SLOTS = {"bowl": [(0.45, -0.09), (0.45, 0.09)], "block": [(0.33, -0.07), (0.33, 0.07)]}


def render_palette(objects: Sequence[PaletteObject], config=None,
                   min_pixels: int = 30) -> list[RenderedObject]:
    """Render ``objects`` a few at a time from the arm's observation pose (seed 0).

    ``config`` is a :class:`~unimanip.sim.config.SimConfig` (default: a 320 x 240 wrist
    image). Objects seen by fewer than ``min_pixels`` pixels are left out (logged).
    """
    from unimanip.motion.trajectory import smoothstep_move
    from unimanip.sim.config import SimConfig
    from unimanip.sim.embodiment import SimEmbodiment
    from unimanip.sim.scene import parse_scene
    from unimanip.sim.world import SimWorld

    config = config or SimConfig(wrist_width=320, wrist_height=240, video_width=96,
                                 video_height=72)
    groups: dict[tuple[str, str], dict[str, PaletteObject]] = {}
    for o in objects:
        groups.setdefault((o.suite, o.word), {})[o.kind] = o
    # Two colours of one suite a view (a scene draws from one suite's library).
    batches: list[list[dict[str, PaletteObject]]] = []
    for (suite, _), view in groups.items():
        if batches and len(batches[-1]) < 2 and next(iter(batches[-1][0].values())).suite == suite:
            batches[-1].append(view)
        else:
            batches.append([view])
    out: list[RenderedObject] = []
    for start, views in enumerate(batches):
        placed = []
        for slot, view in enumerate(views):
            for kind, o in view.items():
                placed.append((o, _SLOTS[kind][slot]))
        suite = placed[0][0].suite
        blocks = [o.key for o, _ in placed if o.kind == "block"]
        bowls = [o.key for o, _ in placed if o.kind == "bowl"]
        task = ({"family": "put_in", "target": blocks[0], "container": bowls[0]}
                if blocks and bowls else {"family": "lift", "target": blocks[0]})
        scene = parse_scene({
            "name": f"palette_{suite}_{start}", "command": "look", "task": task,
            "object_library": [str(_EXTERNAL / SUITES[suite])],
            "placement": {"min_gap_m": 0.01},
            "objects": [{"object": o.key, "xy": list(xy), "yaw": 0.0} for o, xy in placed],
        })
        with SimWorld(scene, seed=0, config=config) as world:
            body = SimEmbodiment(world)
            body.follow_joint_trajectory(smoothstep_move(world.arm_q(), world.spec.observe_q,
                                                         world.spec.velocity_limits))
            obs = body.observe()
            seg = body.last_segmentation
            by_key = {inst.spec.name: inst for inst in world.objects.values()}
            for o in [p for p, _ in placed]:
                mask = seg == by_key[o.key].body_id
                if mask.sum() < min_pixels:
                    log.warning("%s: only %d pixels in view, left out", o.key, int(mask.sum()))
                    continue
                out.append(RenderedObject(o, obs.rgb[mask].copy()))
    return out


def lighting_variations() -> dict[str, tuple[float, tuple[float, float, float]]]:
    """Named ``(exposure_ev, white-balance gains)`` to name the rendered pixels under.

    * ``exposure -0.3 / +0.3 EV``: the exposure error the evaluation varies.
    * ``daylight 4000 K / 10000 K``: a camera balanced for D65 under CIE daylight of
      another correlated colour temperature (:func:`~unimanip.sim.camera.white_balance_gains`;
      4000 K is the daylight locus' lower end, 10000 K a clear-sky shade).
    * ``gains (r, g, b)``: the six non-uniform corners of per-channel linear gains
      {0.85, 1.15}^3 (channel ratios 0.74-1.35: a white-balance error in any direction,
      inside the 0.7-1.3 per-channel range the issue names).
    """
    from unimanip.sim.camera import white_balance_gains

    out: dict[str, tuple[float, tuple[float, float, float]]] = {"default": (0.0, (1.0, 1.0, 1.0))}
    for ev in (-0.3, 0.3):
        out[f"exposure {ev:+.1f} EV"] = (ev, (1.0, 1.0, 1.0))
    for k in (4000.0, 10000.0):
        out[f"daylight {k:.0f} K"] = (0.0, white_balance_gains(k))
    for r in (0.85, 1.15):
        for g in (0.85, 1.15):
            for b in (0.85, 1.15):
                if r == g == b:
                    continue   # a pure exposure change, covered above
                out[f"gains ({r}, {g}, {b})"] = (0.0, (r, g, b))
    return out


def _respond(pixels: np.ndarray, exposure_ev: float, gains) -> np.ndarray:
    from unimanip.sim.camera import ColourResponse

    resp = ColourResponse(exposure_ev=exposure_ev, white_balance_gains=tuple(gains))
    return resp.apply(pixels.reshape(-1, 1, 3)).reshape(-1, 3)


def _near_threshold() -> float:
    from unimanip.perception import colour

    return float(getattr(colour, "NEAR_COLOUR_SIMILARITY", 0.45))


def score_palette(rendered: Iterable[RenderedObject], exposure_ev: float = 0.0,
                  gains=(1.0, 1.0, 1.0), lex=None) -> dict:
    """``{accuracy, exact, per_palette: {suite: accuracy}, misses: [...], n}`` of the
    rendered objects named under one exposure / white balance (see the module doc)."""
    from unimanip.perception.colour import dominant_colour
    from unimanip.perception.lexicon import default_lexicon

    lex = lex or default_lexicon()
    near = _near_threshold()
    right = exact = n = 0
    per: dict[str, list[int]] = {}
    misses = []
    for r in rendered:
        px = r.pixels if (exposure_ev == 0.0 and tuple(gains) == (1.0, 1.0, 1.0)) \
            else _respond(r.pixels, exposure_ev, gains)
        name, mean = dominant_colour(px)
        want = lex.normalise_colour(r.obj.word)
        is_exact = want == name
        ok = is_exact or lex.colour_similarity(r.obj.word, name) >= near
        n += 1
        right += ok
        exact += is_exact
        per.setdefault(r.obj.suite, [0, 0])
        per[r.obj.suite][0] += ok
        per[r.obj.suite][1] += 1
        if not ok:
            misses.append({"suite": r.obj.suite, "object": r.obj.key, "word": r.obj.word,
                           "albedo_rgb": r.obj.rgb, "named": name,
                           "mean_rgb": tuple(int(round(v)) for v in mean),
                           "similarity": round(lex.colour_similarity(r.obj.word, name), 3)})
    return {"accuracy": right / max(n, 1), "exact": exact / max(n, 1), "n": n,
            "per_palette": {s: a / b for s, (a, b) in per.items()}, "misses": misses}


def palette_accuracy(suites: Sequence[str] = tuple(SUITES), config=None,
                     responses: Optional[dict] = None, lex=None) -> dict:
    """Render every palette colour of ``suites`` and score the colour namer on them.

    Returns :func:`score_palette`'s dict for the simulator's default light, with
    ``"variations": {name: score}`` for each entry of ``responses`` (default
    :func:`lighting_variations`; pass ``{}`` to skip) and ``"variation_accuracy"``
    their mean accuracy.
    """
    rendered = render_palette(palette_objects(suites), config)
    result = score_palette(rendered, lex=lex)
    responses = lighting_variations() if responses is None else responses
    result["variations"] = {k: score_palette(rendered, ev, g, lex=lex)
                            for k, (ev, g) in responses.items() if k != "default"}
    accs = [v["accuracy"] for v in result["variations"].values()]
    result["variation_accuracy"] = float(np.mean(accs)) if accs else float("nan")
    return result


def _main() -> None:  # pragma: no cover - a report
    import argparse
    import json

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--suites", nargs="*", default=list(SUITES))
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    res = palette_accuracy(args.suites)
    if args.json:
        print(json.dumps(res, indent=1, default=str))
        return
    def line(name, r):
        per = " ".join(f"{s} {a:.0%}" for s, a in r["per_palette"].items())
        print(f"{name:28s} right {r['accuracy']:.1%}  exact {r['exact']:.1%}  ({per})")
    line("default light", res)
    for m in res["misses"]:
        print(f"    miss: {m}")
    for k, v in res["variations"].items():
        line(k, v)
        for m in v["misses"]:
            print(f"    miss: {m['object']} named {m['named']} (mean {m['mean_rgb']})")
    print(f"mean over variations: {res['variation_accuracy']:.1%}")


if __name__ == "__main__":  # pragma: no cover
    _main()
