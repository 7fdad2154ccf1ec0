"""Write ``plan_cases.jsonl``, the prompt harness's dataset, from hand-made scene layouts.

Deterministic: the same code writes the same file (no randomness, no simulator). Run it
from the repository root after editing a layout or a case::

    .venv/bin/python prompts/harness/make_cases.py

Each layout builds an SOSG (every node id, pose, colour, role and part is written here),
usually in two variants: as drawn, and mirrored left to right (y -> -y), so that "the left
plate" names a different node in each. Expected node ids of a qualified phrase ("the left
plate", "the bowl farthest from the banana") are computed from the layout's own geometry,
never by the project's grounding, so the dataset does not just replay the rule brain.

Every expected op is checked against the real tool schemas (``MoveToArgs``,
``OperateArgs``) and against the snapshot's node ids before the file is written. The
conventions (what "open the drawer" or "pour" should be as ops) are in README.md.
"""

from __future__ import annotations

import json
import math
import sys
from collections import Counter
from pathlib import Path
from typing import Optional

import numpy as np

from unimanip.geometry import top_down
from unimanip.memory.sosg import SOSG, Part, Physical, Role
from unimanip.tools.move_to import MoveToArgs
from unimanip.tools.operate import OperateArgs

HERE = Path(__file__).resolve().parent
OUT = HERE / "plan_cases.jsonl"

RGB = {"red": (200, 35, 35), "orange": (240, 140, 25), "yellow": (230, 210, 40),
       "green": (45, 160, 60), "blue": (35, 65, 200), "white": (235, 235, 235),
       "brown": (130, 90, 50), "purple": (115, 45, 140), "pink": (240, 150, 180),
       "beige": (220, 200, 160), "black": (25, 25, 25), "grey": (128, 128, 128)}

# The operate conventions (README.md): metres and radians, base frame unless said.
PULL_M = 0.15    # open a drawer: pull along -x; close: push along +x
PRESS_M = 0.12   # press a button: down along -z, then back up
INSERT_M = 0.08  # insert: from above the receptacle straight down along -z, then let go
TILT_RAD = 2.0   # pour: roll the gripper about its own x axis, then back

# --------------------------------------------------------------------------- scenes


class Scene:
    """One SOSG snapshot being built, with short keys for its nodes."""

    def __init__(self, name: str, mirror: bool = False) -> None:
        self.name = name + ("_mirrored" if mirror else "")
        self.mirror = mirror
        self.g = SOSG()
        self.ids: dict[str, str] = {}
        self._dict: Optional[dict] = None

    def add(self, key: str, category: str, xy, ext, colour: str, shape: str, *,
            role: str = "manipulatable", z: Optional[float] = None,
            aperture: Optional[float] = None, material: str = "unknown",
            parts=(), articulated: bool = False, grasp_xyz=None, context: str = "",
            yaw: float = 0.0) -> str:
        x, y = xy
        if self.mirror:
            y = -y
        zc = ext[2] / 2 if z is None else z
        c, s = math.cos(yaw), math.sin(yaw)
        pose = np.eye(4)
        pose[:2, :2] = [[c, -s], [s, c]]
        pose[:3, 3] = [x, y, zc]
        grasp = None
        if role in ("manipulatable", "articulated"):
            gx = [x, y, zc] if grasp_xyz is None else [grasp_xyz[0],
                                                         -grasp_xyz[1] if self.mirror
                                                         else grasp_xyz[1], grasp_xyz[2]]
            grasp = top_down(gx, yaw)
        if aperture is None and role not in ("manipulatable", "articulated"):
            aperture = float(min(ext[0], ext[1]))
        node = self.g.add_node(category, pose, ext, role=Role(role), context=context,
                               aperture_m=aperture, articulated=articulated, grasp_T=grasp,
                               physical=Physical(colour=colour, rgb=RGB[colour], shape=shape,
                                                 material=material),
                               parts=parts, confidence=0.95, backend="harness")
        self.ids[key] = node.id
        return node.id

    def __getitem__(self, key: str) -> str:
        return self.ids[key]

    def y(self, key: str) -> float:
        return float(self.g.get(self.ids[key]).position_m[1])

    def x(self, key: str) -> float:
        return float(self.g.get(self.ids[key]).position_m[0])

    def side(self, keys: list[str], which: str, rank: int = 1) -> str:
        """Node id of the ``rank``-th leftmost / rightmost of ``keys`` (robot's view)."""
        ordered = sorted(keys, key=lambda k: -self.y(k) if which == "left" else self.y(k))
        return self.ids[ordered[rank - 1]]

    def gone(self, key: str) -> None:
        self.g.mark_absent(self.ids[key], stamp_s=1.0, source="harness")

    def snapshot(self) -> dict:
        if self._dict is None:
            g = self.g.copy()
            g.relations_from_geometry(0.0)
            d = g.to_dict()
            for n in d["nodes"]:
                n["history"] = []  # keeps the file small; no brain needs it for a plan
            self._dict = _rounded(d)
        return self._dict


def _rounded(x):
    """Floats to 8 decimals (0.30000000000000004 -> 0.3; rotations stay orthonormal)."""
    if isinstance(x, float):
        return round(x, 8) + 0.0
    if isinstance(x, dict):
        return {k: _rounded(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_rounded(v) for v in x]
    return x


def _fruit(sc: Scene, key: str, cat: str, xy, colour: str, size: float = 0.055, **kw) -> str:
    return sc.add(key, cat, xy, [size, size, size], colour, "sphere", material="organic",
                  aperture=size, **kw)


def _long(sc: Scene, key: str, cat: str, xy, colour: str, length: float, width: float,
          **kw) -> str:
    return sc.add(key, cat, xy, [length, width, width], colour, "elongated",
                  aperture=width, **kw)


def _cube(sc: Scene, key: str, xy, colour: str, size: float = 0.04, **kw) -> str:
    return sc.add(key, "cube", xy, [size, size, size], colour, "box", material="wood",
                  aperture=size, **kw)


def _plate(sc: Scene, key: str, xy, colour: str, d: float = 0.16) -> str:
    return sc.add(key, "plate", xy, [d, d, 0.02], colour, "flat_disc", role="container",
                  material="ceramic")


def _bowl(sc: Scene, key: str, xy, colour: str, d: float = 0.14) -> str:
    return sc.add(key, "bowl", xy, [d, d, 0.06], colour, "open_top_concave",
                  role="container", material="ceramic")


def _basket(sc: Scene, key: str, xy) -> str:
    return sc.add(key, "basket", xy, [0.26, 0.18, 0.10], "brown", "open_top_concave",
                  role="container", material="wicker")


def _drawer(sc: Scene, key: str, y: float, state: str) -> str:
    """A drawer unit: the node is the drawer, its grasp pose the handle's (the affordance
    move_to uses), the handle part says whether it is open or closed."""
    pulled = PULL_M if state == "open" else 0.0
    hx, hz = 0.41 - pulled, 0.10
    hy = -y if sc.mirror else y
    # The handle's frame as perception gives it (unimanip.perception.parts): +y is the
    # opening direction, here -x (the drawer faces the robot).
    handle = Part("handle", function="pull along -x to open the drawer, push along +x to "
                  "close it", state=state, pose=top_down([hx, hy, hz], -math.pi / 2))
    return sc.add(key, "drawer", (0.58 - pulled, y), [0.30, 0.24, 0.16], "white", "box",
                  role="articulated", articulated=True, aperture=0.02, material="wood",
                  parts=[handle], grasp_xyz=(hx, y, hz))


def _button(sc: Scene, key: str, xy, colour: str) -> str:
    return sc.add(key, "button", xy, [0.04, 0.04, 0.02], colour, "box", role="fixture",
                  aperture=0.0, material="plastic",
                  parts=[Part("cap", function="press down along -z to activate",
                              state="released")])


def _cup(sc: Scene, key: str, xy, colour: str, context: str = "") -> str:
    return sc.add(key, "cup", xy, [0.07, 0.07, 0.09], colour, "open_top_concave",
                  aperture=0.055, material="plastic", context=context)


# Layouts. Coordinates are (x forward, y left) in metres in the robot base frame.

def fruit_table(mirror=False):
    sc = Scene("fruit_table", mirror)
    _fruit(sc, "orange", "orange", (0.36, 0.12), "orange")
    _fruit(sc, "apple", "apple", (0.28, -0.04), "red", 0.06)
    _long(sc, "banana", "banana", (0.47, 0.03), "yellow", 0.17, 0.035, material="organic")
    _plate(sc, "plate", (0.34, -0.20), "yellow")
    _bowl(sc, "bowl", (0.47, 0.22), "white")
    _cube(sc, "cube", (0.24, 0.20), "red")
    return sc


def two_plates(mirror=False):
    sc = Scene("two_plates", mirror)
    _plate(sc, "plateL", (0.36, 0.20), "yellow")
    _plate(sc, "plateR", (0.36, -0.20), "yellow")
    _fruit(sc, "apple", "apple", (0.27, 0.02), "red", 0.06)
    _fruit(sc, "strawberry", "strawberry", (0.45, 0.06), "red", 0.035)
    _long(sc, "carrot", "carrot", (0.47, -0.06), "orange", 0.14, 0.03, material="organic")
    _cube(sc, "cube", (0.25, -0.12), "blue")
    return sc


def bowls_banana(mirror=False):
    sc = Scene("bowls_banana", mirror)
    _bowl(sc, "bowlA", (0.30, 0.05), "blue")
    _bowl(sc, "bowlB", (0.30, -0.25), "blue")
    _long(sc, "banana", "banana", (0.30, 0.21), "yellow", 0.17, 0.035, material="organic")
    _fruit(sc, "orange", "orange", (0.46, -0.08), "orange")
    _cube(sc, "cube", (0.46, 0.12), "green")
    _fruit(sc, "grape", "grape", (0.42, -0.01), "purple", 0.025)
    return sc


def cube_stack(mirror=False):
    sc = Scene("cube_stack", mirror)
    _cube(sc, "red", (0.30, 0.10), "red")
    _cube(sc, "blue", (0.30, -0.10), "blue")
    _cube(sc, "green", (0.42, 0.00), "green")
    _cube(sc, "yellow", (0.42, 0.18), "yellow")
    _plate(sc, "plate", (0.42, -0.22), "white")
    return sc


def two_red_cubes(mirror=False):
    sc = Scene("two_red_cubes", mirror)
    _cube(sc, "redL", (0.30, 0.14), "red")
    _cube(sc, "redR", (0.33, -0.10), "red")
    _cube(sc, "blue", (0.44, 0.02), "blue")
    _bowl(sc, "bowl", (0.46, 0.22), "green")
    _basket(sc, "basket", (0.46, -0.22))
    return sc


def veg_basket(mirror=False):
    sc = Scene("veg_basket", mirror)
    _basket(sc, "basket", (0.46, -0.16))
    _fruit(sc, "tomato", "tomato", (0.30, 0.10), "red", 0.045)
    _long(sc, "eggplant", "eggplant", (0.28, -0.06), "purple", 0.15, 0.05, material="organic")
    sc.add("pepper", "pepper", (0.40, 0.18), [0.06, 0.06, 0.07], "green", "sphere",
           aperture=0.055, material="organic")
    _long(sc, "cucumber", "cucumber", (0.40, 0.02), "green", 0.16, 0.04, material="organic")
    sc.add("mango", "mango", (0.52, 0.10), [0.09, 0.06, 0.06], "yellow", "sphere",
           aperture=0.058, material="organic")
    _plate(sc, "plate", (0.30, 0.27), "white")
    return sc


def on_and_in(mirror=False):
    """Things resting in and on containers, for "the apple on the plate" qualifiers."""
    sc = Scene("on_and_in", mirror)
    _plate(sc, "plate", (0.34, 0.16), "blue", 0.18)
    _fruit(sc, "apple_on", "apple", (0.34, 0.16), "red", 0.06, z=0.05)
    _fruit(sc, "apple_off", "apple", (0.30, -0.08), "red", 0.06)
    _bowl(sc, "bowl", (0.46, -0.16), "white")
    _fruit(sc, "orange", "orange", (0.46, -0.16), "orange", z=0.055)
    _long(sc, "banana", "banana", (0.50, 0.10), "yellow", 0.17, 0.035, material="organic")
    return sc


def three_bowls(mirror=False):
    sc = Scene("three_bowls", mirror)
    _bowl(sc, "b1", (0.46, 0.22), "green")
    _bowl(sc, "b2", (0.46, 0.00), "green")
    _bowl(sc, "b3", (0.46, -0.22), "green")
    _cube(sc, "cube", (0.28, 0.12), "red")
    _fruit(sc, "strawberry", "strawberry", (0.28, -0.12), "red", 0.035)
    _long(sc, "banana", "banana", (0.30, 0.00), "yellow", 0.17, 0.035, material="organic",
          yaw=math.pi / 2)
    return sc


def front_back(mirror=False):
    sc = Scene("front_back", mirror)
    _plate(sc, "front", (0.27, 0.05), "white")
    _plate(sc, "back", (0.52, 0.05), "white")
    _cube(sc, "cube", (0.395, 0.05), "yellow")
    _fruit(sc, "apple", "apple", (0.36, -0.20), "red", 0.06)
    _long(sc, "banana", "banana", (0.40, 0.25), "yellow", 0.17, 0.035, material="organic")
    return sc


def one_drawer(state="closed", mirror=False):
    sc = Scene(f"one_drawer_{state}", mirror)
    _drawer(sc, "drawer", 0.0, state)
    _fruit(sc, "apple", "apple", (0.26, -0.18), "red", 0.06)
    _cube(sc, "cube", (0.27, 0.18), "yellow")
    _bowl(sc, "bowl", (0.36, -0.30), "blue")
    return sc


def two_drawers(left="closed", right="closed", mirror=False):
    sc = Scene(f"two_drawers_{left}_{right}", mirror)
    _drawer(sc, "dL", 0.16, left)
    _drawer(sc, "dR", -0.16, right)
    _fruit(sc, "orange", "orange", (0.24, 0.05), "orange")
    _cube(sc, "cube", (0.24, -0.08), "green")
    return sc


def one_button(mirror=False):
    sc = Scene("one_button", mirror)
    _button(sc, "button", (0.40, 0.00), "red")
    _fruit(sc, "apple", "apple", (0.28, 0.14), "red", 0.06)
    _bowl(sc, "bowl", (0.34, -0.20), "white")
    _long(sc, "banana", "banana", (0.48, 0.20), "yellow", 0.17, 0.035, material="organic")
    return sc


def two_buttons(mirror=False):
    sc = Scene("two_buttons", mirror)
    _button(sc, "red", (0.40, 0.12), "red")
    _button(sc, "green", (0.40, -0.12), "green")
    _cube(sc, "cube", (0.28, 0.00), "blue")
    _plate(sc, "plate", (0.30, 0.26), "white")
    return sc


def cups(mirror=False):
    sc = Scene("cups", mirror)
    _cup(sc, "red", (0.30, 0.14), "red", context="a cup of water")
    _cup(sc, "blue", (0.30, -0.14), "blue", context="a cup of beans")
    _bowl(sc, "bowl", (0.46, 0.00), "white")
    _plate(sc, "plate", (0.46, 0.25), "yellow")
    return sc


def one_cup(mirror=False):
    sc = Scene("one_cup", mirror)
    _cup(sc, "cup", (0.30, 0.10), "green", context="a cup of water")
    _bowl(sc, "bowl", (0.44, -0.12), "white")
    _plate(sc, "plate", (0.46, 0.20), "yellow")
    _fruit(sc, "orange", "orange", (0.28, -0.20), "orange")
    return sc


def insertion(mirror=False):
    sc = Scene("insertion", mirror)
    _long(sc, "pen", "pen", (0.30, 0.12), "black", 0.14, 0.012, material="plastic")
    sc.add("holder", "pen holder", (0.44, -0.10), [0.08, 0.08, 0.10], "grey",
           "open_top_concave", role="container", material="metal")
    sc.add("pegR", "peg", (0.30, -0.12), [0.02, 0.02, 0.08], "red", "elongated",
           aperture=0.02, material="wood")
    sc.add("pegB", "peg", (0.26, 0.00), [0.02, 0.02, 0.08], "blue", "elongated",
           aperture=0.02, material="wood")
    sc.add("board", "peg board", (0.46, 0.14), [0.20, 0.12, 0.03], "beige", "box",
           role="support", material="wood",
           parts=[Part("hole", function="a peg goes in straight down", state="empty")])
    return sc


def straw_cup(mirror=False):
    sc = Scene("straw_cup", mirror)
    _long(sc, "straw", "straw", (0.28, -0.10), "white", 0.20, 0.008, material="plastic")
    _cup(sc, "cup", (0.42, 0.10), "blue")
    _fruit(sc, "apple", "apple", (0.30, 0.20), "red", 0.06)
    return sc


def sort_fruit_cubes(mirror=False):
    sc = Scene("sort_fruit_cubes", mirror)
    _fruit(sc, "a1", "apple", (0.28, 0.15), "red", 0.06)
    _fruit(sc, "a2", "apple", (0.34, -0.05), "red", 0.06)
    _cube(sc, "c1", (0.28, 0.00), "blue")
    _cube(sc, "c2", (0.38, 0.14), "blue")
    _bowl(sc, "bowl", (0.46, -0.20), "white")
    _basket(sc, "basket", (0.50, 0.20))
    return sc


def sort_colours(mirror=False):
    sc = Scene("sort_colours", mirror)
    _cube(sc, "r1", (0.27, 0.12), "red")
    _cube(sc, "r2", (0.33, -0.04), "red")
    _cube(sc, "b1", (0.27, -0.14), "blue")
    _cube(sc, "b2", (0.36, 0.08), "blue")
    _bowl(sc, "redbowl", (0.48, 0.18), "red")
    _bowl(sc, "bluebowl", (0.48, -0.18), "blue")
    return sc


def breakfast(mirror=False):
    sc = Scene("breakfast", mirror)
    sc.add("bread", "bread", (0.28, 0.14), [0.09, 0.05, 0.05], "beige", "box", aperture=0.05,
           material="organic")
    _plate(sc, "plate", (0.36, -0.16), "white")
    _fruit(sc, "apple", "apple", (0.28, -0.02), "red", 0.06)
    _bowl(sc, "bowl", (0.48, 0.16), "blue")
    _long(sc, "banana", "banana", (0.48, -0.02), "yellow", 0.17, 0.035, material="organic")
    _fruit(sc, "orange", "orange", (0.40, 0.30), "orange")
    return sc


def kitchen(mirror=False):
    """A drawer, a button, a basket and things to tidy up."""
    sc = Scene("kitchen", mirror)
    _drawer(sc, "drawer", 0.18, "closed")
    _button(sc, "button", (0.42, -0.10), "green")
    _basket(sc, "basket", (0.34, -0.28))
    _cube(sc, "cube", (0.26, 0.04), "red")
    _long(sc, "banana", "banana", (0.30, -0.12), "yellow", 0.17, 0.035, material="organic")
    _fruit(sc, "orange", "orange", (0.24, 0.22), "orange")
    return sc


# --------------------------------------------------------------------------- ops


def grasp(n: str) -> dict:
    return {"tool": "move_to", "args": {"node": n, "grasp": True}}


def release(sc: Scene, n: str, rel: str) -> dict:
    op = {"tool": "move_to", "args": {"node": n, "release": True, "relation": rel}}
    # A plate is shallow: "in" and "on" a plate are the same placement.
    if sc.g.get(n).category == "plate" and rel in ("in", "on"):
        op["accept"] = {"relation": ["in", "on"]}
    return op


def place(sc: Scene, x: str, y: str, rel: str) -> list[dict]:
    return [grasp(x), release(sc, y, rel)]


def reach(n: str) -> dict:
    return {"tool": "move_to", "args": {"node": n}}


def operate(t=(0.0, 0.0, 0.0), r=(0.0, 0.0, 0.0), frame="base", gripper=None,
            accept=None) -> dict:
    args = {"frame": frame, "t": [float(v) for v in t], "r": [float(v) for v in r]}
    if gripper is not None:
        args["gripper"] = gripper
    op = {"tool": "operate", "args": args}
    if accept:
        op["accept"] = accept
    return op


def open_drawer(n: str) -> list[dict]:
    return [grasp(n), operate(t=(-PULL_M, 0, 0), gripper="open")]


def close_drawer(n: str) -> list[dict]:
    return [grasp(n), operate(t=(PULL_M, 0, 0), gripper="open")]


def press(n: str) -> list[dict]:
    return [reach(n), operate(t=(0, 0, -PRESS_M)), operate(t=(0, 0, PRESS_M))]


def insert(x: str, y: str) -> list[dict]:
    return [grasp(x), reach(y), operate(t=(0, 0, -INSERT_M), gripper="open")]


def pour(x: str, y: str) -> list[dict]:
    tilts = [[TILT_RAD, 0, 0], [-TILT_RAD, 0, 0], [0, TILT_RAD, 0], [0, -TILT_RAD, 0]]
    return [grasp(x), reach(y),
            operate(r=tilts[0], frame="ee", accept={"r": tilts[1:]}),
            operate(r=[-v for v in tilts[0]], frame="ee",
                    accept={"r": [[-v for v in t] for t in tilts[1:]]})]


# --------------------------------------------------------------------------- cases


class Cases:
    def __init__(self) -> None:
        self.rows: list[dict] = []
        self.counts: Counter = Counter()

    def ops(self, family: str, sc: Scene, command: str, ops: list[dict],
            any_order: bool = False, note: str = "") -> None:
        expected: dict = {"ops": ops}
        if any_order:
            expected["any_order"] = True
        self._add(family, sc, command, expected, note)

    def refuse(self, family: str, sc: Scene, command: str, missing=(), note: str = "") -> None:
        self._add(family, sc, command, {"refusal": True, "missing": list(missing)}, note)

    def _add(self, family: str, sc: Scene, command: str, expected: dict, note: str) -> None:
        self.counts[family] += 1
        row = {"id": f"{family}-{self.counts[family]:03d}", "family": family,
               "command": command, "scene": sc.name, "sosg": sc.snapshot(),
               "expected": expected}
        if note:
            row["note"] = note
        _check(row, sc)
        self.rows.append(row)


def _check(row: dict, sc: Scene) -> None:
    """Expected ops follow the real tool schemas and name present nodes."""
    present = {n.id for n in sc.g.nodes()}
    for op in row["expected"].get("ops", []):
        model = {"move_to": MoveToArgs, "operate": OperateArgs}[op["tool"]]
        args = model.model_validate(op["args"])
        for key, values in op.get("accept", {}).items():
            for v in values:
                model.model_validate({**op["args"], key: v})
        if op["tool"] == "move_to" and args.node not in present:
            raise SystemExit(f"{row['id']}: node {args.node!r} is not in {sc.name}")


def build() -> Cases:
    C = Cases()
    A, Am = fruit_table(), fruit_table(True)
    B, Bm = two_plates(), two_plates(True)
    Cb, Cbm = bowls_banana(), bowls_banana(True)
    D, Dm = cube_stack(), cube_stack(True)
    E, Em = two_red_cubes(), two_red_cubes(True)
    F, Fm = veg_basket(), veg_basket(True)
    G = on_and_in()
    T3, T3m = three_bowls(), three_bowls(True)
    FB = front_back()

    # ---- place: put/place/move X in/on/to Y, with colour and spatial qualifiers
    P = "place"
    C.ops(P, A, "put the orange in the plate", place(A, A["orange"], A["plate"], "in"))
    C.ops(P, Am, "Place the apple on the yellow plate.",
          place(Am, Am["apple"], Am["plate"], "on"))
    C.ops(P, A, "move the banana to the bowl", place(A, A["banana"], A["bowl"], "in"))
    C.ops(P, Am, "Put the red cube into the white bowl.", place(Am, Am["cube"], Am["bowl"], "in"))
    C.ops(P, A, "drop the orange into the bowl", place(A, A["orange"], A["bowl"], "in"))
    C.ops(P, Am, "could you place the banana on the plate",
          place(Am, Am["banana"], Am["plate"], "on"))
    C.ops(P, A, "put the apple inside the bowl", place(A, A["apple"], A["bowl"], "in"))
    C.ops(P, Am, "transfer the cube onto the plate", place(Am, Am["cube"], Am["plate"], "on"))
    C.ops(P, A, "Please move the orange to the yellow plate",
          place(A, A["orange"], A["plate"], "in"))
    C.ops(P, Am, "set the apple in the white bowl", place(Am, Am["apple"], Am["bowl"], "in"))
    for sc in (B, Bm):
        C.ops(P, sc, "put the apple on the left plate",
              place(sc, sc["apple"], sc.side(["plateL", "plateR"], "left"), "on"))
        C.ops(P, sc, "put the strawberry in the right plate",
              place(sc, sc["strawberry"], sc.side(["plateL", "plateR"], "right"), "in"))
    C.ops(P, B, "place the carrot on the plate on the left",
          place(B, B["carrot"], B.side(["plateL", "plateR"], "left"), "on"))
    C.ops(P, Bm, "move the apple to the right-hand plate",
          place(Bm, Bm["apple"], Bm.side(["plateL", "plateR"], "right"), "in"))
    C.ops(P, B, "put the blue cube on the plate on the right side",
          place(B, B["cube"], B.side(["plateL", "plateR"], "right"), "on"))
    C.ops(P, Bm, "place the strawberry onto the leftmost plate",
          place(Bm, Bm["strawberry"], Bm.side(["plateL", "plateR"], "left"), "on"))
    for sc in (B, Bm):
        # The plate on the strawberry's left side: the strawberry is at y = +-0.06.
        left_of = sc["plateL"] if not sc.mirror else sc["plateR"]
        C.ops(P, sc, "put the cube on the plate to the left of the strawberry",
              place(sc, sc["cube"], left_of, "on"))
    for sc in (Cb, Cbm):
        C.ops(P, sc, "put the orange in the bowl next to the banana",
              place(sc, sc["orange"], sc["bowlA"], "in"))
        C.ops(P, sc, "put the grape in the bowl on the right",
              place(sc, sc["grape"], sc.side(["bowlA", "bowlB"], "right"), "in"))
    C.ops(P, Cb, "place the green cube into the bowl beside the banana",
          place(Cb, Cb["cube"], Cb["bowlA"], "in"))
    C.ops(P, Cbm, "put the orange in the bowl farthest from the banana",
          place(Cbm, Cbm["orange"], Cbm["bowlB"], "in"))
    C.ops(P, Cb, "put the purple grape into the blue bowl on the left",
          place(Cb, Cb["grape"], Cb.side(["bowlA", "bowlB"], "left"), "in"))
    for sc in (D, Dm):
        C.ops(P, sc, "stack the red cube on the blue cube", place(sc, sc["red"], sc["blue"], "on"))
    C.ops(P, D, "put the green cube on top of the yellow cube",
          place(D, D["green"], D["yellow"], "on"))
    C.ops(P, Dm, "place the blue cube on the red one", place(Dm, Dm["blue"], Dm["red"], "on"))
    C.ops(P, D, "put the yellow cube onto the plate", place(D, D["yellow"], D["plate"], "on"))
    C.ops(P, Em, "put the blue cube in the basket", place(Em, Em["blue"], Em["basket"], "in"))
    C.ops(P, E, "drop the blue cube into the green bowl", place(E, E["blue"], E["bowl"], "in"))
    for sc in (E, Em):
        C.ops(P, sc, "put the left red cube in the basket",
              place(sc, sc.side(["redL", "redR"], "left"), sc["basket"], "in"))
    C.ops(P, E, "put the red cube that is on the right into the bowl",
          place(E, E.side(["redL", "redR"], "right"), E["bowl"], "in"))
    C.ops(P, Em, "put the red cube on the right into the bowl",
          place(Em, Em.side(["redL", "redR"], "right"), Em["bowl"], "in"),
          note="the first 'on' belongs to the target phrase")
    C.ops(P, F, "put the eggplant in the basket", place(F, F["eggplant"], F["basket"], "in"))
    C.ops(P, Fm, "place the tomato into the basket", place(Fm, Fm["tomato"], Fm["basket"], "in"))
    C.ops(P, F, "move the cucumber to the basket", place(F, F["cucumber"], F["basket"], "in"))
    C.ops(P, Fm, "put the green pepper on the white plate",
          place(Fm, Fm["pepper"], Fm["plate"], "on"))
    C.ops(P, G, "move the apple that is on the plate to the bowl",
          place(G, G["apple_on"], G["bowl"], "in"))
    C.ops(P, G, "move the apple on the plate into the bowl",
          place(G, G["apple_on"], G["bowl"], "in"),
          note="the first 'on' belongs to the target phrase")
    C.ops(P, G, "put the orange that is in the bowl on the plate",
          place(G, G["orange"], G["plate"], "on"))
    C.ops(P, G, "take the orange out of the bowl and put it on the plate",
          place(G, G["orange"], G["plate"], "on"), note="pronoun; 'out of'")
    for sc in (T3, T3m):
        C.ops(P, sc, "put the red cube in the middle bowl", place(sc, sc["cube"], sc["b2"], "in"))
        C.ops(P, sc, "put the banana in the rightmost bowl",
              place(sc, sc["banana"], sc.side(["b1", "b2", "b3"], "right"), "in"))
    C.ops(P, T3, "put the strawberry in the second bowl from the left",
          place(T3, T3["strawberry"], T3.side(["b1", "b2", "b3"], "left", 2), "in"))
    C.ops(P, T3m, "place the strawberry into the bowl on the left",
          place(T3m, T3m["strawberry"], T3m.side(["b1", "b2", "b3"], "left"), "in"))
    C.ops(P, FB, "put the apple on the front plate", place(FB, FB["apple"], FB["front"], "on"))
    C.ops(P, FB, "place the banana on the plate in the back",
          place(FB, FB["banana"], FB["back"], "on"))
    C.ops(P, FB, "put the apple on the plate behind the cube",
          place(FB, FB["apple"], FB["back"], "on"))
    C.ops(P, FB, "move the banana to the plate in front of the cube",
          place(FB, FB["banana"], FB["front"], "in"))

    # ---- place_near: next to / beside / near / to a non-container
    N = "place_near"
    C.ops(N, A, "put the orange next to the banana", place(A, A["orange"], A["banana"], "near"))
    C.ops(N, Am, "place the apple beside the bowl", place(Am, Am["apple"], Am["bowl"], "near"))
    C.ops(N, A, "move the cube near the plate", place(A, A["cube"], A["plate"], "near"))
    C.ops(N, Am, "put the apple by the banana", place(Am, Am["apple"], Am["banana"], "near"))
    C.ops(N, A, "move the orange to the banana", place(A, A["orange"], A["banana"], "near"))
    C.ops(N, Cb, "put the grape next to the banana", place(Cb, Cb["grape"], Cb["banana"], "near"))
    C.ops(N, D, "put the red cube next to the green cube",
          place(D, D["red"], D["green"], "near"))
    C.ops(N, Dm, "move the green cube beside the plate",
          place(Dm, Dm["green"], Dm["plate"], "near"))
    C.ops(N, Fm, "put the mango next to the tomato", place(Fm, Fm["mango"], Fm["tomato"], "near"))
    C.ops(N, B, "place the strawberry close to the carrot",
          place(B, B["strawberry"], B["carrot"], "near"))
    C.ops(N, T3, "move the strawberry to the banana",
          place(T3, T3["strawberry"], T3["banana"], "near"))
    C.ops(N, E, "put the blue cube beside the left red cube",
          place(E, E["blue"], E.side(["redL", "redR"], "left"), "near"))

    # ---- pick: pick up / grasp / lift X
    K = "pick"
    C.ops(K, A, "pick up the banana", [grasp(A["banana"])])
    C.ops(K, Am, "grasp the red cube", [grasp(Am["cube"])])
    C.ops(K, A, "lift the apple", [grasp(A["apple"])])
    C.ops(K, D, "grab the green cube", [grasp(D["green"])])
    C.ops(K, Dm, "lift the yellow cube up", [grasp(Dm["yellow"])])
    C.ops(K, F, "pick up the cucumber", [grasp(F["cucumber"])])
    C.ops(K, G, "grab the apple beside the bowl", [grasp(G["apple_off"])])
    C.ops(K, E, "pick the right red cube up", [grasp(E.side(["redL", "redR"], "right"))])

    # ---- sequence: clauses joined by then / and
    S = "sequence"
    C.ops(S, A, "put the orange in the plate, then put the apple in the bowl",
          place(A, A["orange"], A["plate"], "in") + place(A, A["apple"], A["bowl"], "in"))
    C.ops(S, Am, "put the banana in the bowl and move the cube to the plate",
          place(Am, Am["banana"], Am["bowl"], "in") + place(Am, Am["cube"], Am["plate"], "in"))
    C.ops(S, A, "place the apple on the plate and then put the orange next to the banana",
          place(A, A["apple"], A["plate"], "on") + place(A, A["orange"], A["banana"], "near"))
    C.ops(S, Am, "put the cube in the bowl; put the apple on the plate",
          place(Am, Am["cube"], Am["bowl"], "in") + place(Am, Am["apple"], Am["plate"], "on"))
    C.ops(S, A, "Put the orange in the bowl. Then put the banana on the plate.",
          place(A, A["orange"], A["bowl"], "in") + place(A, A["banana"], A["plate"], "on"))
    C.ops(S, A, "pick up the banana and put it in the bowl",
          place(A, A["banana"], A["bowl"], "in"), note="pronoun")
    C.ops(S, D, "stack the red cube on the blue cube, then stack the green cube on the red cube",
          place(D, D["red"], D["blue"], "on") + place(D, D["green"], D["red"], "on"))
    C.ops(S, Dm, "put the blue cube on the plate and then put the yellow cube on the blue cube",
          place(Dm, Dm["blue"], Dm["plate"], "on") + place(Dm, Dm["yellow"], Dm["blue"], "on"))
    for sc in (B, Bm):
        C.ops(S, sc, "put the apple on the left plate, then put the strawberry on the right plate",
              place(sc, sc["apple"], sc.side(["plateL", "plateR"], "left"), "on")
              + place(sc, sc["strawberry"], sc.side(["plateL", "plateR"], "right"), "on"))
    C.ops(S, F, "put the tomato in the basket, then put the mango in the basket, then put "
          "the eggplant on the plate",
          place(F, F["tomato"], F["basket"], "in") + place(F, F["mango"], F["basket"], "in")
          + place(F, F["eggplant"], F["plate"], "on"))
    C.ops(S, T3, "put the cube in the left bowl and put the strawberry in the right bowl",
          place(T3, T3["cube"], T3.side(["b1", "b2", "b3"], "left"), "in")
          + place(T3, T3["strawberry"], T3.side(["b1", "b2", "b3"], "right"), "in"))
    C.ops(S, Cbm, "first put the orange in the bowl next to the banana, then put the grape "
          "next to the banana",
          place(Cbm, Cbm["orange"], Cbm["bowlA"], "in")
          + place(Cbm, Cbm["grape"], Cbm["banana"], "near"), note="'first'")
    C.ops(S, E, "pick up the blue cube, then put it in the basket",
          place(E, E["blue"], E["basket"], "in"), note="pronoun")
    C.ops(S, FB, "put the apple on the front plate and the banana on the back plate",
          place(FB, FB["apple"], FB["front"], "on") + place(FB, FB["banana"], FB["back"], "on"),
          note="second verb left out")

    # ---- sort: A into X and B into Y (pairs in any order)
    SO = "sort"
    for sc in (sort_fruit_cubes(), sort_fruit_cubes(True)):
        ops = (place(sc, sc["a1"], sc["bowl"], "in") + place(sc, sc["a2"], sc["bowl"], "in")
               + place(sc, sc["c1"], sc["basket"], "in") + place(sc, sc["c2"], sc["basket"], "in"))
        C.ops(SO, sc, "sort the apples into the bowl and the cubes into the basket", ops, True)
        C.ops(SO, sc, "sort the objects: fruit in the bowl, cubes in the basket"
              if not sc.mirror else "put the apples in the bowl and the cubes in the basket",
              ops, True)
    for sc in (sort_colours(), sort_colours(True)):
        ops = (place(sc, sc["r1"], sc["redbowl"], "in") + place(sc, sc["r2"], sc["redbowl"], "in")
               + place(sc, sc["b1"], sc["bluebowl"], "in")
               + place(sc, sc["b2"], sc["bluebowl"], "in"))
        C.ops(SO, sc, "sort the cubes by colour into the matching bowls", ops, True)
        C.ops(SO, sc, "sort the red cubes into the red bowl and the blue cubes into the blue bowl",
              ops, True)
    for sc in (E, Em):
        C.ops(SO, sc, "put all the red cubes in the basket",
              place(sc, sc["redL"], sc["basket"], "in") + place(sc, sc["redR"], sc["basket"], "in"),
              True)
    C.ops(SO, E, "sort the cubes: red ones into the basket, the blue one into the bowl",
          place(E, E["redL"], E["basket"], "in") + place(E, E["redR"], E["basket"], "in")
          + place(E, E["blue"], E["bowl"], "in"), True)
    C.ops(SO, F, "sort: the eggplant and the cucumber into the basket, the tomato and the mango "
          "onto the plate",
          place(F, F["eggplant"], F["basket"], "in") + place(F, F["cucumber"], F["basket"], "in")
          + place(F, F["tomato"], F["plate"], "on") + place(F, F["mango"], F["plate"], "on"), True)
    C.ops(SO, Bm, "sort the fruit onto the left plate and the blue cube onto the right plate",
          place(Bm, Bm["apple"], Bm.side(["plateL", "plateR"], "left"), "on")
          + place(Bm, Bm["strawberry"], Bm.side(["plateL", "plateR"], "left"), "on")
          + place(Bm, Bm["cube"], Bm.side(["plateL", "plateR"], "right"), "on"), True,
          note="the fruit: the apple and the strawberry (the carrot stays)")

    # ---- insert X into Y: above Y, straight down, let go
    IN = "insert"
    for sc in (insertion(), insertion(True)):
        C.ops(IN, sc, "insert the pen into the pen holder", insert(sc["pen"], sc["holder"]))
        C.ops(IN, sc, "insert the red peg into the peg board", insert(sc["pegR"], sc["board"]))
        C.ops(IN, sc, "insert the peg on the left into the peg board",
              insert(sc.side(["pegR", "pegB"], "left"), sc["board"]))
    sc = insertion()
    C.ops(IN, sc, "slide the pen into the holder", insert(sc["pen"], sc["holder"]))
    C.ops(IN, sc, "insert the blue peg into the board", insert(sc["pegB"], sc["board"]))
    for sc in (straw_cup(), straw_cup(True)):
        C.ops(IN, sc, "insert the straw into the cup", insert(sc["straw"], sc["cup"]))
    C.ops(IN, straw_cup(), "stick the straw in the blue cup",
          insert(straw_cup()["straw"], straw_cup()["cup"]))

    # ---- pour X into Y: grasp, above Y, tilt, tilt back
    PO = "pour"
    for sc in (cups(), cups(True)):
        C.ops(PO, sc, "pour the red cup into the bowl", pour(sc["red"], sc["bowl"]))
        C.ops(PO, sc, "empty the blue cup into the bowl", pour(sc["blue"], sc["bowl"]))
        C.ops(PO, sc, "pour the cup on the left into the plate",
              pour(sc.side(["red", "blue"], "left"), sc["plate"]))
    C.ops(PO, cups(), "pour the water into the bowl", pour(cups()["red"], cups()["bowl"]),
          note="the red cup holds the water (its context)")
    for sc in (one_cup(), one_cup(True)):
        C.ops(PO, sc, "pour the cup into the bowl", pour(sc["cup"], sc["bowl"]))
        C.ops(PO, sc, "tip the green cup into the yellow plate", pour(sc["cup"], sc["plate"]))

    # ---- press the button: above it, down, back up
    PR = "press"
    for sc in (one_button(), one_button(True)):
        C.ops(PR, sc, "press the button", press(sc["button"]))
        C.ops(PR, sc, "push the red button", press(sc["button"]))
    C.ops(PR, one_button(), "Press the button.", press(one_button()["button"]))
    sc = one_button()
    C.ops(PR, sc, "press the button, then put the apple in the bowl",
          press(sc["button"]) + place(sc, sc["apple"], sc["bowl"], "in"))
    for sc in (two_buttons(), two_buttons(True)):
        C.ops(PR, sc, "press the green button", press(sc["green"]))
        C.ops(PR, sc, "push the button on the left", press(sc.side(["red", "green"], "left")))
    sc = two_buttons()
    C.ops(PR, sc, "press the red button and then the green one",
          press(sc["red"]) + press(sc["green"]))

    # ---- drawer: open / close
    DR = "drawer"
    for sc in (one_drawer("closed"), one_drawer("closed", True)):
        C.ops(DR, sc, "open the drawer", open_drawer(sc["drawer"]))
        C.ops(DR, sc, "pull the drawer open", open_drawer(sc["drawer"]))
    sc = one_drawer("closed")
    C.ops(DR, sc, "please open the drawer, then put the yellow cube in the drawer",
          open_drawer(sc["drawer"]) + place(sc, sc["cube"], sc["drawer"], "in"))
    for sc in (one_drawer("open"), one_drawer("open", True)):
        C.ops(DR, sc, "close the drawer", close_drawer(sc["drawer"]))
    sc = one_drawer("open")
    C.ops(DR, sc, "shut the drawer", close_drawer(sc["drawer"]))
    C.ops(DR, sc, "put the apple in the drawer, then close it",
          place(sc, sc["apple"], sc["drawer"], "in") + close_drawer(sc["drawer"]), note="pronoun")
    for sc in (two_drawers(), two_drawers(mirror=True)):
        C.ops(DR, sc, "open the left drawer", open_drawer(sc.side(["dL", "dR"], "left")))
        C.ops(DR, sc, "open the drawer on the right", open_drawer(sc.side(["dL", "dR"], "right")))
    sc = two_drawers("open", "closed")
    C.ops(DR, sc, "close the left drawer", close_drawer(sc["dL"]))
    C.ops(DR, sc, "close the open drawer", close_drawer(sc["dL"]),
          note="the handle's part state tells them apart")
    C.ops(DR, sc, "open the closed drawer", open_drawer(sc["dR"]))

    # ---- recipe: a named task spelled out as steps
    RE = "recipe"
    for sc in (breakfast(), breakfast(True)):
        C.ops(RE, sc, "prepare breakfast: put the bread on the plate, then the apple in the bowl",
              place(sc, sc["bread"], sc["plate"], "on") + place(sc, sc["apple"], sc["bowl"], "in"))
    sc = breakfast()
    C.ops(RE, sc, "prepare breakfast: put the bread on the plate, then put the apple in the bowl",
          place(sc, sc["bread"], sc["plate"], "on") + place(sc, sc["apple"], sc["bowl"], "in"))
    C.ops(RE, sc, "make a fruit bowl: put the banana, the orange and the apple in the bowl",
          place(sc, sc["banana"], sc["bowl"], "in") + place(sc, sc["orange"], sc["bowl"], "in")
          + place(sc, sc["apple"], sc["bowl"], "in"), True)
    C.ops(RE, breakfast(True), "set up breakfast: place the bread on the plate and put the "
          "banana next to the plate",
          place(breakfast(True), breakfast(True)["bread"], breakfast(True)["plate"], "on")
          + place(breakfast(True), breakfast(True)["banana"], breakfast(True)["plate"], "near"))
    for sc in (kitchen(), kitchen(True)):
        C.ops(RE, sc, "tidy up: put the cube in the basket, then put the banana in the basket",
              place(sc, sc["cube"], sc["basket"], "in")
              + place(sc, sc["banana"], sc["basket"], "in"))
        C.ops(RE, sc, "get ready to pack: open the drawer, then put the orange in the drawer",
              open_drawer(sc["drawer"]) + place(sc, sc["orange"], sc["drawer"], "in"))
    sc = kitchen()
    C.ops(RE, sc, "prepare a snack: put the orange in the basket, then press the button",
          place(sc, sc["orange"], sc["basket"], "in") + press(sc["button"]))
    C.ops(RE, sc, "put away the cube: open the drawer, put the cube in the drawer, then close "
          "the drawer",
          open_drawer(sc["drawer"]) + place(sc, sc["cube"], sc["drawer"], "in")
          + close_drawer(sc["drawer"]))

    # ---- refusals: an object that is not in the scene (the missing phrase is named)
    M = "refuse_missing"
    C.refuse(M, A, "put the mango in the plate", ["mango"])
    C.refuse(M, Am, "put the orange in the basket", ["basket"])
    C.refuse(M, A, "put the green cube in the bowl", ["green cube"])
    C.refuse(M, Am, "put the scissors in the bowl", ["scissors"])
    C.refuse(M, Cb, "put the orange in the bowl next to the carrot", ["carrot"])
    C.refuse(M, F, "put the carrot in the basket", ["carrot"])
    C.refuse(M, Fm, "place the banana on the plate", ["banana"])
    C.refuse(M, D, "stack the purple cube on the red cube", ["purple cube"])
    C.refuse(M, two_buttons(), "press the blue button", ["blue button"])
    C.refuse(M, one_cup(), "pour the cup into the basket", ["basket"])
    sc = fruit_table()
    sc.gone("orange")
    C.refuse(M, sc, "put the orange in the bowl", ["orange"],
             note="the orange's node is marked gone")
    C.refuse(M, B, "pick up the pineapple", ["pineapple"])
    C.refuse(M, T3, "put the cube in the white bowl", ["white bowl"])

    # ---- refusals: a phrase that fits several objects equally well
    AM = "refuse_ambiguous"
    C.refuse(AM, E, "put the red cube in the bowl")
    C.refuse(AM, Em, "put the cube in the basket")
    C.refuse(AM, E, "pick up the red cube")
    C.refuse(AM, B, "put the apple on the plate")
    C.refuse(AM, Bm, "put the strawberry in the yellow plate")
    C.refuse(AM, Cb, "put the orange in the bowl")
    C.refuse(AM, Cbm, "put the cube in the blue bowl")
    C.refuse(AM, D, "put the cube on the plate")
    C.refuse(AM, G, "put the apple in the bowl")
    C.refuse(AM, T3, "put the banana in the green bowl")
    C.refuse(AM, two_buttons(), "press the button")
    C.refuse(AM, two_drawers(), "open the drawer")
    C.refuse(AM, cups(), "pour the cup into the bowl")
    C.refuse(AM, sort_fruit_cubes(), "move the apple to the basket")

    # ---- refusals: the object is too big for the gripper (6 cm)
    TB = "refuse_too_big"
    C.refuse(TB, A, "pick up the bowl")
    C.refuse(TB, Am, "put the plate in the bowl")
    C.refuse(TB, D, "put the plate on the red cube")
    C.refuse(TB, E, "pick up the basket")
    C.refuse(TB, Em, "put the basket in the bowl")
    C.refuse(TB, F, "move the basket next to the plate")
    C.refuse(TB, B, "stack the left plate on the right plate")
    C.refuse(TB, Cb, "put the bowl next to the banana into the other bowl")

    # ---- refusals: nonsense, or nothing a tool can do
    NS = "refuse_nonsense"
    C.refuse(NS, A, "sing me a song")
    C.refuse(NS, Am, "asdf qwer zxcv")
    C.refuse(NS, D, "what is the capital of France?")
    C.refuse(NS, B, "fly to the moon")
    C.refuse(NS, F, "put")
    C.refuse(NS, A, "")
    C.refuse(NS, E, "make the red cube invisible")
    C.refuse(NS, Cb, "eat the banana")
    C.refuse(NS, G, "put the orange in the orange")
    C.refuse(NS, one_button(), "turn the button into a car")
    return C


def main() -> int:
    cases = build()
    with OUT.open("w", encoding="utf-8") as f:
        for row in cases.rows:
            f.write(json.dumps(row, separators=(",", ":")) + "\n")
    by_family = Counter(r["family"] for r in cases.rows)
    print(f"wrote {len(cases.rows)} cases to {OUT}")
    for fam, n in sorted(by_family.items()):
        print(f"  {fam:18s} {n}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
