"""Write ``heldout_cases.jsonl``, the prompt harness's held-out split.

The held-out split is written from its **own** templates, word lists and layouts (this
file), with a fixed seed, under the same conventions as the main split (README.md). It
shares only the machinery of ``make_cases.py``: the Scene builder, the op helpers and the
schema check. Nobody tunes a brain (its prompt, its grammar, its lexicon) on these cases:
they measure whether what was tuned on the main split carries over. Do not copy a
held-out command into the main generator or into a brain; to change the held-out split,
edit this file and regenerate::

    .venv/bin/python prompts/harness/make_heldout.py

Deterministic: ``numpy.random.default_rng(SEED)`` draws the layouts and words. No command
here is also a command of the main split (checked when the file is written).
"""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
OUT = HERE / "heldout_cases.jsonl"
SEED = 20250613

_spec = importlib.util.spec_from_file_location("_harness_make_cases_for_heldout",
                                               HERE / "make_cases.py")
mc = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(mc)

Scene, Cases = mc.Scene, mc.Cases
grasp, place, put, rel_op, reach = mc.grasp, mc.place, mc.put, mc.rel_op, mc.reach
to_region, beside, any_of, each_to = mc.to_region, mc.beside, mc.any_of, mc.each_to
press, open_drawer, close_drawer = mc.press, mc.open_drawer, mc.close_drawer
insert, pour = mc.insert, mc.pour
stack_ops, unstack_ops, matching_ops = mc.stack_ops, mc.unstack_ops, mc.matching_ops
TABLEAU, WORKSPACE = mc.TABLEAU, mc.WORKSPACE

# --------------------------------------------------------------------------- word lists
# (the held-out split's own: objects, colours, verbs and frames the main split avoids)

KINDS = {
    # kind: (category, extents, shape, role, material, aperture)
    "pear": ("pear", (0.06, 0.06, 0.08), "sphere", "manipulatable", "organic", 0.058),
    "peach": ("peach", (0.06, 0.06, 0.06), "sphere", "manipulatable", "organic", 0.058),
    "plum": ("plum", (0.045, 0.045, 0.045), "sphere", "manipulatable", "organic", None),
    "lemon": ("lemon", (0.07, 0.05, 0.05), "sphere", "manipulatable", "organic", None),
    "lime": ("lime", (0.045, 0.045, 0.045), "sphere", "manipulatable", "organic", None),
    "kiwi": ("kiwi", (0.05, 0.05, 0.045), "sphere", "manipulatable", "organic", None),
    "potato": ("potato", (0.08, 0.05, 0.045), "sphere", "manipulatable", "organic", None),
    "onion": ("onion", (0.055, 0.055, 0.055), "sphere", "manipulatable", "organic", None),
    "zucchini": ("zucchini", (0.18, 0.04, 0.04), "elongated", "manipulatable", "organic", None),
    "radish": ("radish", (0.035, 0.035, 0.035), "sphere", "manipulatable", "organic", None),
    "block": ("block", (0.04, 0.04, 0.04), "box", "manipulatable", "wood", None),
    "cube": ("cube", (0.04, 0.04, 0.04), "box", "manipulatable", "wood", None),
    "mug": ("mug", (0.07, 0.07, 0.09), "open_top_concave", "manipulatable", "ceramic", 0.055),
    "glass": ("glass", (0.065, 0.065, 0.10), "open_top_concave", "manipulatable", "glass",
              0.055),
    "pencil": ("pencil", (0.15, 0.01, 0.01), "elongated", "manipulatable", "wood", None),
    "marker": ("marker", (0.13, 0.016, 0.016), "elongated", "manipulatable", "plastic", None),
    "peg": ("peg", (0.02, 0.02, 0.08), "elongated", "manipulatable", "wood", None),
    "bowl": ("bowl", (0.15, 0.15, 0.06), "open_top_concave", "container", "ceramic", None),
    "plate": ("plate", (0.18, 0.18, 0.02), "flat_disc", "container", "ceramic", None),
    "tray": ("tray", (0.26, 0.17, 0.02), "box", "container", "plastic", None),
    "bin": ("bin", (0.20, 0.15, 0.10), "open_top_concave", "container", "plastic", None),
    "pot": ("pot", (0.17, 0.17, 0.10), "open_top_concave", "container", "metal", None),
    "pencil cup": ("pencil cup", (0.08, 0.08, 0.10), "open_top_concave", "container", "metal",
                   None),
    "peg board": ("peg board", (0.20, 0.12, 0.03), "box", "support", "wood", None),
}
FRUIT = ["pear", "peach", "plum", "lemon", "lime", "kiwi"]
NATURAL = {"pear": "green", "peach": "orange", "plum": "purple", "lemon": "yellow",
           "lime": "green", "kiwi": "brown", "potato": "brown", "onion": "white",
           "zucchini": "green", "radish": "red"}
PLURAL = {"peach": "peaches", "potato": "potatoes"}
VEG = ["potato", "onion", "zucchini", "radish"]
COLOURS = ["red", "orange", "yellow", "green", "blue", "purple", "pink", "white", "brown",
           "black"]
WRAPPERS = [lambda c: f"would you {c}?", lambda c: f"kindly {c}", lambda c: f"I need you to {c}",
            lambda c: f"{c[0].upper()}{c[1:]}, thanks.", lambda c: f"please, {c}!",
            lambda c: f"Hey robot, {c}", lambda c: f"Robot: {c}.",
            lambda c: f"when you get a chance, {c}"]


def kit(name: str, rng, items, fixed=None, mirror: bool = False, gap: float = 0.02) -> Scene:
    """A scene of ``items`` ((key, kind, colour) or (key, kind, colour, extents)); those in
    ``fixed`` (key -> (x, y) or (x, y, z)) are placed there, the others at random."""
    sc = Scene(name, mirror)
    fixed = fixed or {}
    specs = []
    for it in items:
        key, kind, colour = it[:3]
        cat, ext, shape, role, material, ap = KINDS[kind]
        if len(it) > 3:
            ext = it[3]
        specs.append((key, cat, tuple(ext), shape, role, material, ap, colour))
    taken = [(xy[:2], mc._radius(s[2])) for s in specs for k, xy in fixed.items() if k == s[0]]
    free = [s for s in specs if s[0] not in fixed]
    order = sorted(range(len(free)), key=lambda i: -mc._radius(free[i][2]))
    xys = mc._scatter(rng, [free[i][2] if free[i][3] != "sphere" and free[i][4] != "container"
                            else max(free[i][2][:2]) / 2 + 0.005 for i in order],
                      WORKSPACE, gap, taken=taken)
    where = {free[i][0]: xy for i, xy in zip(order, xys)}
    for key, cat, ext, shape, role, material, ap, colour in specs:
        xy = fixed.get(key, where.get(key))
        z = xy[2] if len(xy) > 2 else None
        sc.add(key, cat, xy[:2], list(ext), colour, shape, role=role, material=material,
               aperture=ap, z=z, rgb=TABLEAU.get(colour) if colour in TABLEAU else None,
               yaw=float(rng.uniform(0, math.pi)) if shape == "elongated" and key not in fixed
               else 0.0)
    return sc


# --------------------------------------------------------------------------- cases


def build() -> Cases:
    rng = np.random.default_rng(SEED)
    C = Cases("heldout")

    def pick_words(pool, n):
        return [str(w) for w in rng.choice(pool, n, replace=False)]

    # a few shared layouts
    def pantry(i, mirror=False):
        f = pick_words(FRUIT, 3)
        v = pick_words(VEG, 1)
        sc = kit(f"h_pantry_{i}", np.random.default_rng(SEED + i), [
            ("f0", f[0], NATURAL[f[0]]), ("f1", f[1], NATURAL[f[1]]),
            ("f2", f[2], NATURAL[f[2]]), ("v0", v[0], NATURAL[v[0]]),
            ("tray", "tray", "white"), ("bin", "bin", "gray"),
            ("bowl", "bowl", "blue")], mirror=mirror)
        return sc, f, v

    pantries = [pantry(i, i % 2 == 1) for i in range(6)]

    # ---- place
    F = "place"
    tpl = ["place the {x} into the {d}", "put the {x} onto the {d}",
           "set the {x} down in the {d}", "move the {x} into the {d}",
           "put the {x} down inside the {d}", "drop the {x} onto the {d}"]
    for i, t in enumerate(tpl):
        sc, f, v = pantries[i]
        d = ["tray", "bin", "bowl"][i % 3]
        word = "on" if "onto" in t else "in"
        C.ops(F, sc, t.format(x=f[i % 3], d=d), put(sc, sc[f"f{i % 3}"], sc[d], word))

    # ---- place_near
    F = "place_near"
    tpl = ["set the {x} down beside the {y}", "put the {x} close to the {y}",
           "move the {x} so that it is next to the {y}", "place the {x} near to the {y}",
           "put the {x} alongside the {y}"]
    for i, t in enumerate(tpl):
        sc, f, v = pantries[(i + 1) % 6]
        y = ["bin", "bowl", f"v0", "tray", "f2"][i]
        yname = {"v0": v[0], "f2": f[2]}.get(y, y)
        C.ops(F, sc, t.format(x=f[0], y=yname), place(sc, sc["f0"], sc[y], "near"))

    # ---- pick
    F = "pick"
    tpl = ["pick the {x} up", "lift up the {x}", "grab hold of the {x}", "take hold of the {x}",
           "pick up the {c} {x}"]
    for i, t in enumerate(tpl):
        sc, f, v = pantries[(i + 2) % 6]
        k = i % 3
        C.ops(F, sc, t.format(x=f[k], c=NATURAL[f[k]]), [grasp(sc[f"f{k}"])])

    # ---- sequence
    F = "sequence"
    tpl = ["put the {a} in the {d1} and then the {b} on the {d2}",
           "first put the {a} in the {d1}; afterwards put the {b} on the {d2}",
           "put the {a} in the {d1}, and after that put the {b} on the {d2}",
           "Put the {a} in the {d1}. Then put the {b} on the {d2}.",
           "put the {a} in the {d1} and next put the {b} on the {d2}"]
    for i, t in enumerate(tpl):
        sc, f, v = pantries[(i + 3) % 6]
        d1, d2 = ["bin", "bowl"][i % 2], "tray"
        C.ops(F, sc, t.format(a=f[1], b=v[0], d1=d1, d2=d2),
              put(sc, sc["f1"], sc[d1]) + put(sc, sc["v0"], sc[d2], "on"))

    # ---- sort
    F = "sort"
    for i in range(5):
        r = np.random.default_rng(SEED + 100 + i)
        fr = str(r.choice(FRUIT))
        c1, c2 = (str(c) for c in r.choice(["red", "green", "blue", "yellow", "purple"], 2,
                                             replace=False))
        items = [("a0", fr, NATURAL[fr]), ("a1", fr, NATURAL[fr]), ("b0", "block", c1),
                 ("b1", "block", c1), ("b2", "block", c2), ("bin", "bin", "gray"),
                 ("tray", "tray", "white")]
        sc = kit(f"h_sort_{i}", r, items, mirror=i % 2 == 1)
        if i < 2:
            cmd = f"sort the {PLURAL.get(fr, fr + 's')} into the bin and the blocks onto the tray"
            ops = (each_to(sc, mc.ids(sc, "a0", "a1"), sc["bin"])
                   + each_to(sc, mc.ids(sc, "b0", "b1", "b2"), sc["tray"], "on"))
        elif i < 4:
            cmd = f"put the {c1} blocks in the bin and the {c2} block on the tray"
            ops = (each_to(sc, mc.ids(sc, "b0", "b1"), sc["bin"])
                   + put(sc, sc["b2"], sc["tray"], "on"))
        else:
            cmd = "separate the fruit from the blocks: fruit into the bin, blocks onto the tray"
            ops = (each_to(sc, mc.ids(sc, "a0", "a1"), sc["bin"])
                   + each_to(sc, mc.ids(sc, "b0", "b1", "b2"), sc["tray"], "on"))
        C.ops(F, sc, cmd, ops, True)

    # ---- insert
    F = "insert"
    for i, (cmd, x, y) in enumerate((("insert the pencil into the pencil cup", "pencil", "cup"),
                                     ("stick the marker into the pencil cup", "marker", "cup"),
                                     ("insert the green peg into the peg board", "peg", "board"),
                                     ("slide the pencil into the pencil cup", "pencil", "cup"),
                                     ("push the peg down into the peg board", "peg", "board"))):
        sc = kit(f"h_desk_{i % 2}", np.random.default_rng(SEED + 200 + i % 2), [
            ("pencil", "pencil", "yellow"), ("marker", "marker", "black"),
            ("peg", "peg", "green"), ("cup", "pencil cup", "gray"),
            ("board", "peg board", "beige")], mirror=i % 2 == 1)
        C.ops(F, sc, cmd, insert(sc[x], sc[y]))

    # ---- pour
    F = "pour"
    for i, (cmd, x, y) in enumerate((("pour the mug into the pot", "mug", "pot"),
                                     ("empty the glass into the bowl", "glass", "bowl"),
                                     ("pour the tea into the pot", "mug", "pot"),
                                     ("tip the glass into the pot", "glass", "pot"),
                                     ("pour the juice out into the bowl", "glass", "bowl"))):
        sc = Scene(f"h_drinks_{i % 2}", i % 2 == 1)
        sc.add("mug", "mug", (0.30, 0.14), [0.07, 0.07, 0.09], "white", "open_top_concave",
               aperture=0.055, material="ceramic", context="a mug of tea")
        sc.add("glass", "glass", (0.29, -0.12), [0.065, 0.065, 0.10], "white",
               "open_top_concave", aperture=0.055, material="glass", context="a glass of juice")
        sc.add("pot", "pot", (0.47, 0.10), [0.17, 0.17, 0.10], "black", "open_top_concave",
               role="container", material="metal")
        mc._bowl(sc, "bowl", (0.46, -0.15), "green")
        C.ops(F, sc, cmd, pour(sc[x], sc[y]))

    # ---- press
    F = "press"
    for i, (cmd, keys) in enumerate((("press down the yellow button", ["y"]),
                                     ("push the black button", ["k"]),
                                     ("hit the button on the right", ["R"]),
                                     ("press the yellow button twice", ["y", "y"]),
                                     ("press the left-hand button", ["L"]))):
        sc = Scene(f"h_buttons_{i % 2}", i % 2 == 1)
        mc._button(sc, "y", (0.38, 0.14), "yellow")
        mc._button(sc, "k", (0.38, -0.14), "black")
        mc._fruit(sc, "plum", "plum", (0.28, 0.0), "purple", 0.045)
        alias = {"L": sc.side(["y", "k"], "left"), "R": sc.side(["y", "k"], "right")}
        C.ops(F, sc, cmd, [o for k in keys for o in press(alias.get(k) or sc[k])])

    # ---- drawer
    F = "drawer"
    sc = mc.two_drawers("closed", "closed", True)
    C.ops(F, sc, "pull open the right drawer", open_drawer(sc.side(["dL", "dR"], "right")))
    sc = mc.two_drawers("closed", "closed")
    C.ops(F, sc, "open up the drawer on the left", open_drawer(sc.side(["dL", "dR"], "left")))
    sc = mc.two_drawers("closed", "open", True)
    C.ops(F, sc, "shut the drawer that is open", close_drawer(sc["dR"]))
    sc = Scene("h_drawer_lime")
    mc._drawer(sc, "drawer", -0.05, "closed")
    mc._fruit(sc, "lime", "lime", (0.27, 0.15), "green", 0.045)
    C.ops(F, sc, "open the drawer and put the lime inside",
          open_drawer(sc["drawer"]) + place(sc, sc["lime"], sc["drawer"], "in"))
    sc = Scene("h_drawer_lime_open")
    mc._drawer(sc, "drawer", -0.05, "open")
    mc._fruit(sc, "lime", "lime", (0.27, 0.15), "green", 0.045)
    C.ops(F, sc, "push the drawer back in", close_drawer(sc["drawer"]))

    # ---- recipe
    F = "recipe"
    sc, f, v = pantries[0]
    C.ops(F, sc, f"make a fruit salad: put the {f[0]}, the {f[1]} and the {f[2]} in the bowl",
          each_to(sc, mc.ids(sc, "f0", "f1", "f2"), sc["bowl"]), True)
    sc, f, v = pantries[1]
    C.ops(F, sc, f"clear the table: put the {f[0]} in the bin, then the {v[0]} in the bin",
          put(sc, sc["f0"], sc["bin"]) + put(sc, sc["v0"], sc["bin"]))
    sc, f, v = pantries[2]
    C.ops(F, sc, f"prepare lunch: put the {v[0]} on the tray, then put the {f[2]} on the tray",
          put(sc, sc["v0"], sc["tray"], "on") + put(sc, sc["f2"], sc["tray"], "on"))
    sc = kit("h_desk_0", np.random.default_rng(SEED + 200), [
        ("pencil", "pencil", "yellow"), ("marker", "marker", "black"), ("peg", "peg", "green"),
        ("cup", "pencil cup", "gray"), ("board", "peg board", "beige")])
    C.ops(F, sc, "tidy the desk: put the pencil in the pencil cup and the marker in the pencil cup",
          put(sc, sc["pencil"], sc["cup"]) + put(sc, sc["marker"], sc["cup"]))
    sc, f, v = pantries[3]
    C.ops(F, sc, f"get ready to cook: put the {v[0]} in the bowl, then the {f[1]} on the tray",
          put(sc, sc["v0"], sc["bowl"]) + put(sc, sc["f1"], sc["tray"], "on"))

    # ---- external suites: their templates, other attribute draws than the main split's
    F = "external_cliport"
    r = np.random.default_rng(SEED + 300)
    for split, palette in (("seen", mc.CLIPORT_TRAIN), ("unseen", mc.CLIPORT_EVAL)):
        for j in range(2):
            while True:
                pick, place_c = (str(c) for c in r.choice(palette, 2, replace=False))
                cmd = f"put the {pick} blocks in a {place_c} bowl"
                if cmd not in MAIN_COMMANDS:
                    break
            n_bowls = int(r.integers(1, 4))
            n_blocks = int(r.integers(1, n_bowls + 1))
            others = [c for c in mc.CLIPORT_COLORS if c not in (pick, place_c)]
            sc, blocks, bowls = mc.cliport_bowls_scene(f"h_cliport_{split}_{j}", r, pick,
                                                       place_c, n_bowls, n_blocks, others)
            C.ops(F, sc, cmd, mc.blocks_into_any(sc, blocks, bowls), any_order=len(blocks) > 1)
    sc = Scene("h_cliport_packing")
    mc._brown_box(sc, "box", (0.36, 0.0), 0.20, 0.15, rgb=TABLEAU["brown"])
    for j, (c, xy) in enumerate((("cyan", (0.27, 0.18)), ("yellow", (0.48, 0.19)),
                                 ("cyan", (0.50, -0.17)), ("gray", (0.27, -0.19)),
                                 ("blue", (0.46, 0.05)))):
        mc._block(sc, f"b{j}", xy, c, (0.045, 0.045, 0.04), rgb=TABLEAU[c])
    C.ops(F, sc, "pack all the cyan and yellow blocks into the brown box",
          each_to(sc, mc.ids(sc, "b0", "b1", "b2"), sc["box"]), True)

    F = "external_cap"
    for j, (nb, nw, kind) in enumerate(((3, 3, "SI_0"), (3, 2, "SI_3"), (4, 2, "SI_6"),
                                        (4, 1, "SI_7"), (2, 2, "UI_3"), (3, 1, "SI_2"))):
        r = np.random.default_rng(SEED + 400 + j)
        ok = None
        if kind == "SI_6":
            def ok(sc, bl, bw):
                return mc.unique_extreme(sc, bl, lambda k: sc.dist(k, bw[0]), "max", 0.04)
        if kind == "SI_7":
            def ok(sc, bl, bw):
                v = sorted(sc.y(k) for k in bl)
                return all(b - a >= 0.04 for a, b in zip(v, v[1:]))
        if kind == "SI_2":
            def ok(sc, bl, bw):
                return all(mc.region_of(sc.xy(k)) != "top_right" for k in bl + bw)
        sc, blocks, bowls = mc.cap_scene(f"h_cap_{kind.lower()}", r, nb, nw, accept=ok,
                                         bowl_xy=(0.38, 0.0) if kind == "UI_3" else None)
        nm = {k: k.replace("_", " ") for k in blocks + bowls}
        if kind == "SI_0":
            C.ops(F, sc, f"Pick up the {nm[blocks[2]]} and place it on the {nm[bowls[1]]}",
                  [grasp(sc[blocks[2]]), rel_op(sc, sc[bowls[1]], "on")])
        elif kind == "SI_3":
            C.ops(F, sc, f"Put the blocks in the {nm[bowls[1]]}",
                  each_to(sc, [sc[k] for k in blocks], sc[bowls[1]]), True)
        elif kind == "SI_6":
            k = mc.unique_extreme(sc, blocks, lambda k: sc.dist(k, bowls[0]), "max", 0.04)
            C.ops(F, sc, f"Pick up the block farthest to the {nm[bowls[0]]} and place it on "
                         "the top side", [grasp(sc[k]), to_region("top_center")])
        elif kind == "SI_7":
            k = sorted(blocks, key=lambda k: sc.y(k))[1]
            C.ops(F, sc, "Pick up the second block from the right and place it on the bottom "
                         "left corner", [grasp(sc[k]), to_region("bottom_left")])
        elif kind == "UI_3":
            C.ops(F, sc, f"Pick up the {nm[blocks[1]]} and place it 10 cm to the right of the "
                         f"{nm[bowls[0]]}",
                  [grasp(sc[blocks[1]]), beside(sc[bowls[0]], "right_of")])
        else:
            C.ops(F, sc, "Put all the blocks on the top right corner",
                  [o for k in blocks for o in (grasp(sc[k]), to_region("top_right"))], True)

    F = "external_vima"
    combos = [("green", "blue", "container"), ("yellow", "purple", "frame"),
              ("purple", "green", "square"), ("orange", "cyan", "pan")]
    for j, (tex, btex, kind) in enumerate(combos):
        r = np.random.default_rng(SEED + 500 + j)
        sc = Scene(f"h_vima_{kind}")
        xys = mc._scatter(r, [mc.VIMA_BASE_R[kind], 0.035, 0.035], WORKSPACE, 0.025)
        base = mc._vima_base(sc, "base", kind, xys[0], btex)
        blk = mc._block(sc, "d", xys[1], tex, mc.VIMA_BLOCK, rgb=TABLEAU[tex])
        mc._block(sc, "x", xys[2], btex, mc.VIMA_BLOCK, rgb=TABLEAU[btex])
        C.ops(F, sc, f"Put the {tex} block into the {btex} {kind}.", [grasp(blk),
                                                                     rel_op(sc, base, "in")])
    sc = Scene("h_vima_same_texture")
    base = mc._vima_base(sc, "base", "container", (0.44, 0.14), "pink", scale=0.9)
    same = [mc._block(sc, f"s{j}", xy, "pink", (0.049, 0.049, 0.021), rgb=TABLEAU["pink"])
            for j, xy in enumerate(((0.30, -0.12), (0.46, -0.14)))]
    mc._block(sc, "o", (0.28, 0.10), "cyan", (0.049, 0.049, 0.021), rgb=TABLEAU["cyan"])
    C.ops(F, sc, "Put all objects with the same texture as pink container into it.",
          each_to(sc, same, base), True)

    F = "external_calvin"
    sc = mc.calvin_desk("h_calvin_lift_pink", SEED + 600, ("pink", "red"))
    C.ops(F, sc, "lift the pink block", [grasp(sc["pink"])])
    sc = mc.calvin_desk("h_calvin_blue_in_drawer", SEED + 601, ("pink",), drawer="open",
                        in_drawer="blue")
    C.ops(F, sc, "grasp the blue block in the drawer", [grasp(sc["blue"])])
    sc = mc.calvin_desk("h_calvin_chain", SEED + 602, ("blue", "pink"), led="on")
    C.ops(F, sc, "turn off the led light, then open the drawer, then pick up the blue block",
          press(sc["button"]) + open_drawer(sc["drawer"]) + [grasp(sc["blue"])])
    sc = mc.calvin_desk("h_calvin_bulb", SEED + 603, ("red",), led="off")
    C.refuse(F, sc, "turn off the light bulb", ["light bulb"])
    sc = mc.calvin_desk("h_calvin_slider", SEED + 604, ("blue",), drawer="open")
    C.refuse(F, sc, "pick up the red block in the sliding cabinet", ["sliding cabinet"])

    # ---- wrapper
    F = "wrapper"
    bases = []
    for i in range(4):
        sc, f, v = pantries[i]
        d = ["bin", "bowl", "tray", "bin"][i]
        word = "on" if d == "tray" else "in"
        base = f"put the {f[i % 3]} {'on' if word == 'on' else 'in'} the {d}"
        bases.append((sc, base, put(sc, sc[f"f{i % 3}"], sc[d], word)))
    for i, (sc, base, ops) in enumerate(bases):
        for j in range(2):
            C.ops(F, sc, WRAPPERS[(2 * i + j) % len(WRAPPERS)](base), ops, note=f"wraps: {base}")

    # ---- synonym
    F = "synonym"
    verbs = [("stow the {x} in the {d}", "in"), ("plop the {x} into the {d}", "in"),
             ("shift the {x} onto the {d}", "on"), ("chuck the {x} in the {d}", "in")]
    for i, (t, word) in enumerate(verbs):
        sc, f, v = pantries[(i + 4) % 6]
        d = ["bin", "bowl", "tray", "bin"][i]
        C.ops(F, sc, t.format(x=f[(i + 1) % 3], d=d), put(sc, sc[f"f{(i + 1) % 3}"], sc[d], word))
    sc, f, v = pantries[5]
    C.ops(F, sc, f"snatch the {v[0]}", [grasp(sc["v0"])])
    sc = Scene("h_buttons_1", True)
    mc._button(sc, "y", (0.38, 0.14), "yellow")
    mc._button(sc, "k", (0.38, -0.14), "black")
    mc._fruit(sc, "plum", "plum", (0.28, 0.0), "purple", 0.045)
    C.ops(F, sc, "depress the black button", press(sc["k"]))

    # ---- word_order
    F = "word_order"
    tpl = [("onto the {d} goes the {x}", "tray", "on"), ("the {x} belongs in the {d}", "bin", "in"),
           ("the {d} is where the {x} should go", "bowl", "in"),
           ("put, into the {d}, the {x}", "bin", "in"),
           ("the {x}? put it on the {d}", "tray", "on")]
    for i, (t, d, word) in enumerate(tpl):
        sc, f, v = pantries[(i + 2) % 6]
        C.ops(F, sc, t.format(x=f[2], d=d), put(sc, sc["f2"], sc[d], word))

    # ---- negation
    F = "negation"
    blocks_sc = kit("h_blocks", np.random.default_rng(SEED + 700), [
        ("r", "block", "red"), ("g", "block", "green"), ("b", "block", "blue"),
        ("w", "block", "white"), ("bin", "bin", "gray"), ("tray", "tray", "black")])
    C.ops(F, blocks_sc, "put all the blocks apart from the white one in the bin",
          each_to(blocks_sc, mc.ids(blocks_sc, "r", "g", "b"), blocks_sc["bin"]), True)
    sc, f, v = pantries[0]
    C.ops(F, sc, f"put every fruit save the {f[1]} on the tray",
          each_to(sc, mc.ids(sc, "f0", "f2"), sc["tray"], "on"), True)
    sc, f, v = pantries[1]
    C.ops(F, sc, f"move everything except the {f[0]} and the {v[0]} to the bin",
          each_to(sc, mc.ids(sc, "f1", "f2"), sc["bin"]), True)
    sc, f, v = pantries[2]
    C.ops(F, sc, f"put the {f[2]} in the bowl rather than the bin", put(sc, sc["f2"], sc["bowl"]))
    C.refuse(F, blocks_sc, "don't do anything", note="asks for nothing to be done")

    # ---- quantifier
    F = "quantifier"
    three = kit("h_three_plums", np.random.default_rng(SEED + 710), [
        ("p0", "plum", "purple"), ("p1", "plum", "purple"), ("p2", "plum", "purple"),
        ("k", "kiwi", "brown"), ("tray", "tray", "white"), ("pot", "pot", "black")])
    C.ops(F, three, "put all three plums on the tray",
          each_to(three, mc.ids(three, "p0", "p1", "p2"), three["tray"], "on"), True)
    C.ops(F, three, "put each of the plums in the pot",
          each_to(three, mc.ids(three, "p0", "p1", "p2"), three["pot"]), True)
    C.refuse(F, three, "put both of the plums in the pot", note="there are three plums")
    C.ops(F, blocks_sc, "place every single block on the tray",
          each_to(blocks_sc, mc.ids(blocks_sc, "r", "g", "b", "w"), blocks_sc["tray"], "on"), True)
    C.refuse(F, blocks_sc, "put the five blocks in the bin", note="there are four blocks")
    C.ops(F, blocks_sc, "put the four blocks in the bin",
          each_to(blocks_sc, mc.ids(blocks_sc, "r", "g", "b", "w"), blocks_sc["bin"]), True)

    # ---- indefinite
    F = "indefinite"
    C.ops(F, three, "place a plum on the tray",
          [any_of(grasp(three["p0"]), mc.ids(three, "p0", "p1", "p2")),
           rel_op(three, three["tray"], "on")])
    C.ops(F, three, "put any one of the plums in the pot",
          [any_of(grasp(three["p0"]), mc.ids(three, "p0", "p1", "p2")),
           rel_op(three, three["pot"])])
    pots = kit("h_two_pots", np.random.default_rng(SEED + 720), [
        ("pot0", "pot", "black"), ("pot1", "pot", "black"), ("onion", "onion", "brown"),
        ("radish", "radish", "red")])
    C.ops(F, pots, "put the onion in either pot",
          [grasp(pots["onion"]), any_of(rel_op(pots, pots["pot0"]), mc.ids(pots, "pot0", "pot1"))])
    C.ops(F, pots, "drop the radish into one of the pots",
          [grasp(pots["radish"]), any_of(rel_op(pots, pots["pot0"]), mc.ids(pots, "pot0", "pot1"))])
    C.ops(F, blocks_sc, "pick up any block",
          [any_of(grasp(blocks_sc["r"]), mc.ids(blocks_sc, "r", "g", "b", "w"))])

    # ---- ordinal
    F = "ordinal"
    line = Scene("h_line", False)
    for k, y, c in (("a", 0.21, "white"), ("b", 0.09, "black"), ("c", -0.03, "orange"),
                    ("d", -0.16, "purple")):
        mc._block(line, k, (0.30, y), c)
    mc._bowl(line, "bowl", (0.48, 0.0), "yellow")
    linem = Scene("h_line", True)
    for k, y, c in (("a", 0.21, "white"), ("b", 0.09, "black"), ("c", -0.03, "orange"),
                    ("d", -0.16, "purple")):
        mc._block(linem, k, (0.30, y), c)
    mc._bowl(linem, "bowl", (0.48, 0.0), "yellow")
    keys = ["a", "b", "c", "d"]
    C.ops(F, line, "put the third block counting from the right into the bowl",
          put(line, line.side(keys, "right", 3), line["bowl"]))
    C.ops(F, linem, "pick up the leftmost block", [grasp(linem.side(keys, "left", 1))])
    C.ops(F, linem, "put the last block on the left in the bowl",
          put(linem, linem.side(keys, "left", 1), linem["bowl"]))
    C.ops(F, line, "put the fourth block from the left in the bowl",
          put(line, line.side(keys, "left", 4), line["bowl"]))
    sizes = Scene("h_sizes")
    mc._block(sizes, "L", (0.30, 0.15), "black", 0.05)
    mc._block(sizes, "M", (0.42, -0.10), "white", 0.04)
    mc._block(sizes, "S", (0.30, -0.14), "orange", 0.03)
    mc._plate(sizes, "plate", (0.46, 0.16), "blue")
    C.ops(F, sizes, "put the second biggest block on the plate",
          put(sizes, sizes["M"], sizes["plate"], "on"))
    C.ops(F, sizes, "pick up the tiniest block", [grasp(sizes["S"])])

    # ---- spatial_ref
    F = "spatial_ref"
    ring = Scene("h_ring")
    mc._plate(ring, "plate", (0.38, 0.0), "black")
    for k, xy, c in (("L", (0.38, 0.15), "orange"), ("R", (0.38, -0.15), "purple"),
                     ("B", (0.52, 0.01), "white")):
        mc._block(ring, k, xy, c)
    mc._bowl(ring, "bowl", (0.26, -0.18), "yellow")
    ringm = Scene("h_ring", True)
    mc._plate(ringm, "plate", (0.38, 0.0), "black")
    for k, xy, c in (("L", (0.38, 0.15), "orange"), ("R", (0.38, -0.15), "purple"),
                     ("B", (0.52, 0.01), "white")):
        mc._block(ringm, k, xy, c)
    mc._bowl(ringm, "bowl", (0.26, -0.18), "yellow")
    def side_of(sc_, d):
        return sc_[mc.only(sc_, ["L", "R", "B"], lambda k: mc.in_direction(sc_, k, "plate", d))]
    C.ops(F, ring, "put the block on the right-hand side of the plate in the bowl",
          put(ring, side_of(ring, "right"), ring["bowl"]))
    C.ops(F, ringm, "put the block to the left of the plate in the bowl",
          put(ringm, side_of(ringm, "left"), ringm["bowl"]))
    C.ops(F, ring, "pick up the block beyond the plate",
          [grasp(side_of(ring, "behind"))],
          note="beyond = behind, farther from the robot")
    tw = Scene("h_tower")
    mc._block(tw, "bot", (0.40, -0.12), "white", 0.05)
    mc._block(tw, "top", (0.40, -0.12), "black", 0.04, z=mc._on_top(tw, "bot", 0.04))
    mc._block(tw, "free", (0.30, 0.12), "orange", 0.04)
    mc._bowl(tw, "bowl", (0.46, 0.14), "green")
    C.ops(F, tw, "put the block sitting on the white block in the bowl",
          put(tw, tw["top"], tw["bowl"]))
    C.ops(F, ring, "put the block closest to the bowl on the plate",
          put(ring, ring[mc.nearest(ring, ["L", "R", "B"], "bowl")], ring["plate"], "on"))
    C.ops(F, ringm, "put the block that is farthest from you on the plate",
          put(ringm, ringm[max(["L", "R", "B"], key=ringm.reach)], ringm["plate"], "on"))

    # ---- spatial_dest
    F = "spatial_dest"
    sc, f, v = pantries[4]
    C.ops(F, sc, f"put the {f[0]} on the right-hand side of the bowl",
          [grasp(sc["f0"]), beside(sc["bowl"], "right_of")])
    C.ops(F, sc, f"set the {f[1]} just behind the bin",
          [grasp(sc["f1"]), beside(sc["bin"], "behind")])
    C.ops(F, sc, f"put the {v[0]} to the front of the tray",
          [grasp(sc["v0"]), beside(sc["tray"], "in_front_of")])
    sc, f, v = pantries[5]
    C.ops(F, sc, f"put the {f[2]} in the upper left corner",
          [grasp(sc["f2"]), to_region("top_left")])
    C.ops(F, sc, f"move the {f[0]} to the lower right corner",
          [grasp(sc["f0"]), to_region("bottom_right")])
    C.ops(F, sc, f"put the {v[0]} in the very centre of the table",
          [grasp(sc["v0"]), to_region("center")])
    C.ops(F, blocks_sc, "move the green block over to the far side of the table",
          [grasp(blocks_sc["g"]), to_region("top_center")], note="far side = top_center")

    # ---- coreference
    F = "coreference"
    sc, f, v = pantries[3]
    C.ops(F, sc, f"grab the {f[0]} and set it in the bowl", put(sc, sc["f0"], sc["bowl"]))
    C.ops(F, sc, f"put the {f[1]} in the bin, and put the {f[2]} in there as well",
          put(sc, sc["f1"], sc["bin"]) + put(sc, sc["f2"], sc["bin"]))
    C.ops(F, sc, f"put the {f[2]} on the tray, then move it to the bowl",
          put(sc, sc["f2"], sc["tray"], "on") + put(sc, sc["f2"], sc["bowl"]))
    C.ops(F, three, "take the plums and drop them into the pot",
          each_to(three, mc.ids(three, "p0", "p1", "p2"), three["pot"]), True)
    sc = Scene("h_drawer_lime")
    mc._drawer(sc, "drawer", -0.05, "closed")
    mc._fruit(sc, "lime", "lime", (0.27, 0.15), "green", 0.045)
    C.ops(F, sc, "open the drawer, place the lime inside, and shut it",
          open_drawer(sc["drawer"]) + place(sc, sc["lime"], sc["drawer"], "in")
          + close_drawer(sc["drawer"]))
    sc = Scene("h_buttons_0")
    mc._button(sc, "y", (0.38, 0.14), "yellow")
    mc._button(sc, "k", (0.38, -0.14), "black")
    mc._fruit(sc, "plum", "plum", (0.28, 0.0), "purple", 0.045)
    C.ops(F, sc, "press the black button and then press it once more",
          press(sc["k"]) + press(sc["k"]))

    # ---- typo: one interior letter doubled (a one-letter insertion), drawn with the seed
    F = "typo"
    r = np.random.default_rng(SEED + 800)
    real = {"peer", "pooch"}
    tcases = []
    for i in range(6):
        sc, f, v = pantries[i]
        d = ["tray", "bin", "bowl"][i % 3]
        word = "on" if d == "tray" else "in"
        tcases.append((sc, f"put the {f[i % 3]} {word} the {d}", f[i % 3],
                       put(sc, sc[f"f{i % 3}"], sc[d], word)))
    for sc, cmd, target, ops in tcases:
        for _ in range(50):
            j = int(r.integers(1, len(target) - 1))
            typo = target[:j] + target[j] + target[j:]
            if mc.one_edit(target, typo) and typo not in real and typo not in KINDS:
                break
        C.ops(F, sc, cmd.replace(target, typo, 1), ops, note=f"{typo} = {target}")

    # ---- correspondence
    F = "correspondence"
    for j, cmd in enumerate(("put every block into the bowl sharing its colour",
                             "match each block with the bowl of the same color and put it there",
                             "put the blocks in the same-color bowls",
                             "put each block in whichever bowl has its colour",
                             "place the blocks into the bowls whose colours they match")):
        r = np.random.default_rng(SEED + 900 + j)
        pal = ["red", "green", "blue", "yellow", "purple", "orange", "pink", "cyan"]
        while True:
            bc = [str(c) for c in r.choice(pal, 3, replace=False)]
            wc = [str(c) for c in r.choice(pal, 3, replace=False)]
            if len(set(bc) & set(wc)) >= 2:
                break
        sc = Scene(f"h_match_{j}")
        wxy = mc._scatter(r, [0.065] * 3, WORKSPACE, 0.02)
        bxy = mc._scatter(r, [(0.04, 0.04)] * 3, WORKSPACE, 0.02, taken=[(xy, 0.065) for xy in wxy])
        for k, (c, xy) in enumerate(zip(wc, wxy)):
            mc._bowl(sc, f"w{k}", xy, c, 0.13, 0.05, rgb=TABLEAU[c])
        for k, (c, xy) in enumerate(zip(bc, bxy)):
            mc._block(sc, f"b{k}", xy, c, rgb=TABLEAU[c])
        C.ops(F, sc, cmd, matching_ops(sc, ["b0", "b1", "b2"], ["w0", "w1", "w2"]), True)

    # ---- stack
    F = "stack"
    C.ops(F, sizes, "pile up all the blocks", stack_ops(sizes, ["L", "M", "S"]))
    C.ops(F, blocks_sc, "stack every block", stack_ops(blocks_sc, ["r", "g", "b", "w"]))
    C.ops(F, line, "make one tower from the blocks", stack_ops(line, keys))
    C.ops(F, sizes, "stack the white block on top of the black block",
          place(sizes, sizes["M"], sizes["L"], "on"))
    C.ops(F, tw, "dismantle the tower", unstack_ops(tw, ["bot", "top"]))
    C.ops(F, tw, "unstack all the blocks", unstack_ops(tw, ["bot", "top"]))

    # ---- category
    F = "category"
    sc, f, v = pantries[0]
    C.ops(F, sc, "put all the fruit on the tray",
          each_to(sc, mc.ids(sc, "f0", "f1", "f2"), sc["tray"], "on"), True)
    veg = kit("h_veg", np.random.default_rng(SEED + 1000), [
        ("potato", "potato", "brown"), ("onion", "onion", "white"), ("zuc", "zucchini", "green"),
        ("pear", "pear", "yellow"), ("bin", "bin", "gray"), ("bowl", "bowl", "blue")])
    C.ops(F, veg, "put every vegetable in the bin",
          each_to(veg, mc.ids(veg, "potato", "onion", "zuc"), veg["bin"]), True)
    C.ops(F, veg, "put the green vegetable in the bowl", put(veg, veg["zuc"], veg["bowl"]))
    C.refuse(F, veg, "put the vegetable in the bowl", note="three vegetables")
    dish = kit("h_one_dish", np.random.default_rng(SEED + 1010), [
        ("plate", "plate", "white"), ("lime", "lime", "green"), ("onion", "onion", "white"),
        ("bin", "bin", "gray")])
    C.ops(F, dish, "put the lime in the dish", put(dish, dish["lime"], dish["plate"]),
          note="the plate is the only dish")
    C.refuse(F, dish, "put the onion in the container", note="a plate and a bin")

    # ---- refusals
    F = "refuse_missing"
    sc, f, v = pantries[1]
    absent = [w for w in FRUIT if w not in f]
    C.refuse(F, sc, f"put the {absent[0]} in the bowl", [absent[0]])
    C.refuse(F, sc, "put the spoon in the bin", ["spoon"])
    C.refuse(F, blocks_sc, "put the yellow block on the tray", ["yellow block"])
    C.refuse(F, blocks_sc, "put the red block in the pot", ["pot"])
    C.refuse(F, three, "put the kiwi next to the pear", ["pear"])
    C.refuse(F, pots, "put the onion in the white pot", ["white pot"])

    F = "refuse_ambiguous"
    C.refuse(F, three, "put the plum on the tray")
    C.refuse(F, pots, "put the radish in the pot")
    C.refuse(F, line, "pick up the block")
    C.refuse(F, blocks_sc, "put that in the bin", note="'that' has nothing to refer to")
    C.refuse(F, veg, "put the vegetable beside the bin", note="three vegetables")
    C.refuse(F, sizes, "stack the block on the plate")

    F = "refuse_too_big"
    C.refuse(F, blocks_sc, "pick up the tray")
    C.refuse(F, three, "put the pot on the tray")
    C.refuse(F, veg, "lift the bin")
    big = Scene("h_big_block")
    mc._block(big, "big", (0.34, 0.10), "black", 0.08)
    mc._bowl(big, "bowl", (0.45, -0.12), "white")
    C.refuse(F, big, "put the black block in the bowl", note="8 cm across")
    C.refuse(F, pots, "stack one pot on the other")

    F = "refuse_nonsense"
    C.refuse(F, three, "good morning")
    C.refuse(F, blocks_sc, "what colour is the sky?")
    C.refuse(F, three, "put the tray on the tray", note="onto itself")
    C.refuse(F, pots, "!!!")
    C.refuse(F, veg, "lift", note="no object")

    F = "refuse_unknown_word"
    for sc_, cmd, word in ((blocks_sc, "put the wet block in the bin", "wet"),
                           (three, "put the fresh kiwi on the tray", "fresh"),
                           (pots, "put the radish in the clean pot", "clean"),
                           (blocks_sc, "pick up the checkered block", "checkered"),
                           (veg, "put the rotten potato in the bin", "rotten")):
        C.refuse(F, sc_, cmd, names=[word], note=f"'{word}' is not perceivable")
    C.refuse(F, veg, "cut the zucchini", note="a verb no tool does")
    C.refuse(F, three, "toss the kiwi onto the tray", note="a verb no tool does")
    return C


def _main_commands() -> set[str]:
    return {r["command"] for r in mc.build().rows}


MAIN_COMMANDS = _main_commands()


def main() -> int:
    cases = build()
    clash = [r["command"] for r in cases.rows if r["command"] in MAIN_COMMANDS]
    if clash:
        raise SystemExit(f"held-out commands also in the main split: {clash}")
    mc.write(cases, OUT)
    return 0


if __name__ == "__main__":
    sys.exit(main())
