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
       "beige": (220, 200, 160), "black": (25, 25, 25), "grey": (128, 128, 128),
       "gray": (186, 176, 172), "cyan": (118, 183, 178), "olive": (128, 128, 0)}
# The benchmarks' own palettes (sim/external: CLIPort's and CaP's Tableau COLORS, VIMA's
# plain textures, CALVIN's pure block colours), for the external suites' scenes.
TABLEAU = {"blue": (78, 121, 167), "red": (255, 87, 89), "green": (89, 169, 79),
           "orange": (242, 142, 43), "yellow": (237, 201, 72), "purple": (176, 122, 161),
           "pink": (255, 157, 167), "cyan": (118, 183, 178), "brown": (156, 117, 95),
           "white": (255, 255, 255), "gray": (186, 176, 172), "olive": (128, 128, 0)}
CALVIN_RGB = {"red": (255, 0, 0), "blue": (0, 0, 255), "pink": (255, 0, 255)}

REGIONS = ("top_left", "top_center", "top_right", "middle_left", "center", "middle_right",
           "bottom_left", "bottom_center", "bottom_right")
"""The 3 x 3 cells of the workspace a release may name instead of a node (top = far from
the robot, left = +y)."""
WORKSPACE = ((0.24, 0.52), (-0.24, 0.24))
"""The workspace the regions split (x, y ranges, metres; sim/regions.py's default)."""
SIDES = ("left_of", "right_of", "in_front_of", "behind")
"""Side relations of a release, ahead of move_to's schema (README: the arg check)."""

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
            yaw: float = 0.0, rgb=None) -> str:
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
                               physical=Physical(colour=colour,
                                                 rgb=RGB[colour] if rgb is None else rgb,
                                                 shape=shape, material=material),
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

    # -- geometry of the layout, for the qualifiers the generator resolves itself --------

    def node(self, key: str):
        return self.g.get(self.ids[key])

    def xy(self, key: str) -> np.ndarray:
        return np.asarray(self.node(key).position_m[:2], dtype=float)

    def area(self, key: str) -> float:
        """Horizontal footprint, m^2 (the stacking rule's "widest")."""
        e = self.node(key).kinematic.extents_m
        return round(float(e[0] * e[1]), 8)

    def reach(self, key: str) -> float:
        """Horizontal distance from the robot's base, metres."""
        return float(np.hypot(*self.xy(key)))

    def dist(self, a: str, b: str) -> float:
        return float(np.hypot(*(self.xy(a) - self.xy(b))))

    def keys(self, category=None, colour=None, role=None) -> list[str]:
        """Keys of the present nodes of a category (a str or a set), colour and role, in
        insertion order."""
        out = []
        for k, nid in self.ids.items():
            n = self.g.get(nid)
            if not n.present:
                continue
            cats = {category} if isinstance(category, str) else category
            if cats is not None and n.category not in cats:
                continue
            if colour is not None and n.physical.colour != colour:
                continue
            if role is not None and n.role.value != role:
                continue
            out.append(k)
        return out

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


def _bowl(sc: Scene, key: str, xy, colour: str, d: float = 0.14, h: float = 0.06,
          rgb=None) -> str:
    return sc.add(key, "bowl", xy, [d, d, h], colour, "open_top_concave",
                  role="container", material="ceramic", rgb=rgb)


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


def _button(sc: Scene, key: str, xy, colour: str, context: str = "") -> str:
    return sc.add(key, "button", xy, [0.04, 0.04, 0.02], colour, "box", role="fixture",
                  aperture=0.0, material="plastic", context=context,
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
    _cube(sc, "c2", (0.33, 0.10), "blue")   # clear of the basket (at 0.38 it lay in its footprint)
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
    def __init__(self, split: str = "main") -> None:
        self.rows: list[dict] = []
        self.counts: Counter = Counter()
        self.split = split
        self.prefix = "" if split == "main" else f"{split}-"
        self._seen: dict = {}

    def ops(self, family: str, sc: Scene, command: str, ops: list[dict],
            any_order: bool = False, note: str = "") -> None:
        expected: dict = {"ops": ops}
        if any_order:
            expected["any_order"] = True
        self._add(family, sc, command, expected, note)

    def refuse(self, family: str, sc: Scene, command: str, missing=(), note: str = "",
               names=()) -> None:
        """``missing``: phrases that match no object (the brain's ``missing`` must name
        them); ``names``: words the refusal's message must name (an unknown modifier:
        not an object to look for again, so not ``missing``)."""
        expected = {"refusal": True, "missing": list(missing)}
        if names:
            expected["names"] = list(names)
        self._add(family, sc, command, expected, note)

    def _add(self, family: str, sc: Scene, command: str, expected: dict, note: str) -> None:
        self.counts[family] += 1
        row = {"id": f"{self.prefix}{family}-{self.counts[family]:03d}", "family": family,
               "command": command, "scene": sc.name, "sosg": sc.snapshot(),
               "expected": expected}
        if note:
            row["note"] = note
        if self.split != "main":
            row["split"] = self.split
        key = (command, json.dumps(row["sosg"], sort_keys=True))
        if key in self._seen:
            raise SystemExit(f"{row['id']}: the same command on the same snapshot as "
                             f"{self._seen[key]}: {command!r}")
        self._seen[key] = row["id"]
        _check(row, sc)
        self.rows.append(row)


def _schema_has(model, field: str, value) -> bool:
    """Whether the tool's schema takes ``value`` for ``field`` (so no tolerance is used)."""
    try:
        model.model_validate({"node": "x", "release": True, field: value})
        return True
    except Exception:  # noqa: BLE001  (pydantic's ValidationError, or a model check)
        return False


def _check(row: dict, sc: Scene) -> None:
    """Expected ops follow the real tool schemas and name present nodes.

    Tolerated while ``move_to``'s schema lacks them, and only these: a release naming a
    ``region`` (one of REGIONS) and no node, and a release with a side relation (SIDES).
    Such an op is checked with the region dropped (and a present node put in for the
    check) and the relation read as "near"; every other argument must still parse. Once
    the schema has them, they are checked as they are."""
    present = {n.id for n in sc.g.nodes() if n.present}
    for op in row["expected"].get("ops", []):
        extra = set(op) - {"tool", "args", "accept", "same", "distinct"}
        if extra:
            raise SystemExit(f"{row['id']}: unknown op keys {sorted(extra)}")
        model = {"move_to": MoveToArgs, "operate": OperateArgs}[op["tool"]]
        accept = op.get("accept", {})
        if op["tool"] == "move_to":
            a = dict(op["args"])
            if "region" in a and "region" not in model.model_fields:
                if a["region"] not in REGIONS or "node" in a or not a.get("release"):
                    raise SystemExit(f"{row['id']}: a region release is release=true, "
                                     f"region in {REGIONS}, no node: {a}")
                a.pop("region")
                a["node"] = next(iter(present))
            if a.get("relation") in SIDES and not _schema_has(model, "relation", a["relation"]):
                if not a.get("release"):
                    raise SystemExit(f"{row['id']}: a side relation needs release=true")
                a["relation"] = "near"
            args = model.model_validate(a)
            if "region" in op["args"] and op["args"]["region"] not in REGIONS:
                raise SystemExit(f"{row['id']}: unknown region {op['args']['region']!r}")
            if "region" not in op["args"] and args.node not in present:
                raise SystemExit(f"{row['id']}: node {args.node!r} is not in {sc.name}")
            for n in accept.get("node", []):
                if n not in present:
                    raise SystemExit(f"{row['id']}: accepted node {n!r} is not in {sc.name}")
            for r in accept.get("region", []):
                if r not in REGIONS:
                    raise SystemExit(f"{row['id']}: accepted region {r!r} is not a region")
            for v in accept.get("relation", []):
                model.model_validate({**a, "relation": "near" if v in SIDES and not
                                      _schema_has(model, "relation", v) else v})
            if set(accept) - {"node", "region", "relation"}:
                raise SystemExit(f"{row['id']}: move_to accepts node, region, relation only")
        else:
            model.model_validate(op["args"])
            for key, values in accept.items():
                for v in values:
                    model.model_validate({**op["args"], key: v})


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

    external_cliport(C)
    external_cap(C)
    external_vima(C)
    external_calvin(C)
    language_families(C)
    return C


# =========================================================================== more cases
#
# The families below grow the dataset past the core set above: the external suites'
# instruction templates over their own attributes (sim/external, docs/external_suites.md),
# paraphrases of the core commands, and requests that must be refused. Scenes are hand
# placed or drawn with a fixed numpy seed per scene; every qualifier is resolved from the
# layout's own geometry here.

FLAT = {"plate", "pan", "pallet", "tray"}
"""Shallow containers and flat supports: a release "in" or "on" them is the same."""
BOWL_LIKE = {"bowl", "basket", "box", "bin", "frame", "square", "container", "drawer",
             "pen holder"}
"""Containers with walls: "on the bowl" means in it (relation in; on accepted too)."""


def _block(sc: Scene, key: str, xy, colour: str, size=0.04, *, cat: str = "block",
           rgb=None, yaw: float = 0.0, z: Optional[float] = None,
           role: str = "manipulatable", context: str = "") -> str:
    ext = [size] * 3 if isinstance(size, (int, float)) else [float(v) for v in size]
    return sc.add(key, cat, xy, ext, colour, "box", material="wood", rgb=rgb, yaw=yaw, z=z,
                  role=role, context=context)


def _on_top(sc: Scene, below: str, size: float) -> float:
    """The centre height of a cube of ``size`` resting on ``below``."""
    n = sc.node(below)
    return float(n.position_m[2] + n.kinematic.extents_m[2] / 2 + size / 2)


def _brown_box(sc: Scene, key: str, xy, w: float, l: float, rgb=None) -> str:
    return sc.add(key, "box", xy, [w, l, 0.05], "brown", "open_top_concave", role="container",
                  material="paper", rgb=rgb)


def _vima_base(sc: Scene, key: str, kind: str, xy, colour: str, scale: float = 0.7) -> str:
    """A VIMA base object at VIMA's size times ``scale`` (docs/external_suites.md)."""
    k = scale / 0.7
    rgb = TABLEAU[colour]
    if kind == "bowl":
        return _bowl(sc, key, xy, colour, 0.119 * k, 0.035, rgb=rgb)
    if kind in ("frame", "square"):
        d = (0.1575 if kind == "frame" else 0.168) * k
        return sc.add(key, kind, xy, [d, d, 0.01], colour, "open_top_concave",
                      role="container", material="plastic", rgb=rgb)
    if kind == "container":
        return sc.add(key, "container", xy, [0.112 * k, 0.112 * k, 0.032 * k], colour,
                      "open_top_concave", role="container", material="plastic", rgb=rgb)
    if kind == "pallet":
        return sc.add(key, "pallet", xy, [0.147 * k, 0.1225 * k, 0.0245 * k], colour, "box",
                      role="container", material="wood", rgb=rgb)
    if kind == "pan":
        return sc.add(key, "pan", xy, [0.112 * k, 0.112 * k, 0.021 * k], colour, "flat_disc",
                      role="container", material="metal", rgb=rgb)
    raise ValueError(kind)


def _radius(ext) -> float:
    return float(math.hypot(ext[0], ext[1]) / 2)


def _scatter(rng, sizes, region=WORKSPACE, gap: float = 0.015, taken=(), tries: int = 5000):
    """Collision-free centres (rounded to mm) for footprints ``sizes`` ((w, l) or a
    radius), placed in order inside ``region``; ``taken`` are (xy, radius) already there."""
    for _attempt in range(40):
        placed = [(np.asarray(xy, float), r) for xy, r in taken]
        out = []
        for sz in sizes:
            r = float(sz) if isinstance(sz, (int, float)) else _radius(sz)
            for _ in range(tries // 10):
                xy = np.round([rng.uniform(*region[0]), rng.uniform(*region[1])], 3)
                if all(np.hypot(*(xy - q)) >= r + rq + gap for q, rq in placed):
                    break
            else:
                break   # start again from the first footprint
            placed.append((xy, r))
            out.append((float(xy[0]), float(xy[1])))
        else:
            return out
    raise SystemExit(f"cannot place footprints {sizes} in {region}")


# --------------------------------------------------------------------------- geometry

_AXES = {"left": (0.0, 1.0), "right": (0.0, -1.0), "top": (1.0, 0.0), "bottom": (-1.0, 0.0),
         "behind": (1.0, 0.0), "front": (-1.0, 0.0)}


def off_axis_deg(sc: Scene, k: str, ref: str, direction: str) -> float:
    """Angle (degrees) between the ``direction`` axis and the line from ``ref`` to ``k``."""
    d = sc.xy(k) - sc.xy(ref)
    a = np.asarray(_AXES[direction])
    return float(math.degrees(math.atan2(abs(d[0] * a[1] - d[1] * a[0]), float(d @ a))))


def in_direction(sc: Scene, k: str, ref: str, direction: str) -> bool:
    """"k is to the <direction> of ref": within 45 degrees of that axis (no distance
    limit when it selects; the layouts keep every case at most 35 or at least 55)."""
    ang = off_axis_deg(sc, k, ref, direction)
    if 35.0 < ang < 55.0:
        raise SystemExit(f"{sc.name}: {k} is {ang:.0f} deg off {direction} of {ref}: unclear")
    return ang <= 35.0


def region_of(xy) -> str:
    """The workspace cell a point lies in (REGIONS' names)."""
    (x0, x1), (y0, y1) = WORKSPACE
    fx, fy = (xy[0] - x0) / (x1 - x0), (xy[1] - y0) / (y1 - y0)
    row = "bottom" if fx < 1 / 3 else ("top" if fx > 2 / 3 else "middle")
    col = "right" if fy < 1 / 3 else ("left" if fy > 2 / 3 else "center")
    name = f"{row}_{col}"
    return {"middle_center": "center"}.get(name, name)


def region_centre(name: str) -> np.ndarray:
    (x0, x1), (y0, y1) = WORKSPACE
    row, col = {"center": ("middle", "center")}.get(name, tuple(name.split("_")))
    fx = {"bottom": 1 / 6, "middle": 0.5, "top": 5 / 6}[row]
    fy = {"right": 1 / 6, "center": 0.5, "left": 5 / 6}[col]
    return np.array([x0 + fx * (x1 - x0), y0 + fy * (y1 - y0)])


CORNERS = ("top_left", "top_right", "bottom_left", "bottom_right")
SIDE_CELLS = ("top_center", "middle_left", "middle_right", "bottom_center")

REGION_WORDS = {
    "top left corner": "top_left", "top right corner": "top_right",
    "bottom left corner": "bottom_left", "bottom right corner": "bottom_right",
    "top side": "top_center", "bottom side": "bottom_center", "left side": "middle_left",
    "right side": "middle_right", "middle": "center",
}
"""Code-as-Policies' corner_or_side words -> regions (the robot's view: top = far)."""


def unique_extreme(sc: Scene, keys: list[str], score, which: str = "min",
                   margin: float = 0.03) -> Optional[str]:
    """The key with the smallest (largest) score when it beats the runner-up by
    ``margin``, else None."""
    ordered = sorted(keys, key=score, reverse=(which == "max"))
    if len(ordered) > 1 and abs(score(ordered[0]) - score(ordered[1])) < margin:
        return None
    return ordered[0]


# --------------------------------------------------------------------------- more ops


def rel_op(sc: Scene, n: str, word: str = "in") -> dict:
    """The release at ``n`` for a destination word (in / on / to): in a container with
    walls ("on the bowl" too: on accepted), in or on a flat one, on anything else, near a
    non-container for "to"."""
    cat, role = sc.g.get(n).category, sc.g.get(n).role.value
    if cat in FLAT:
        return {"tool": "move_to", "args": {"node": n, "release": True,
                                            "relation": "on" if word == "on" else "in"},
                "accept": {"relation": ["in", "on"]}}
    if role in ("container", "articulated") or cat in BOWL_LIKE:
        op = {"tool": "move_to", "args": {"node": n, "release": True, "relation": "in"}}
        if word == "on":
            op["accept"] = {"relation": ["on"]}
        return op
    return {"tool": "move_to", "args": {"node": n, "release": True,
                                        "relation": "near" if word == "to" else "on"}}


def put(sc: Scene, x: str, y: str, word: str = "in") -> list[dict]:
    return [grasp(x), rel_op(sc, y, word)]


def to_region(name: str) -> dict:
    if name not in REGIONS:
        raise ValueError(name)
    return {"tool": "move_to", "args": {"release": True, "region": name}}


def beside(n: str, rel: str) -> dict:
    return {"tool": "move_to", "args": {"node": n, "release": True, "relation": rel}}


def any_of(op: dict, nodes: list[str], same: str = "") -> dict:
    """``op`` with every node of ``nodes`` counted right (an indefinite "a bowl"); with
    ``same``, all ops of that tag must choose one node."""
    op = json.loads(json.dumps(op))
    others = [n for n in nodes if n != op["args"]["node"]]
    if others:
        op.setdefault("accept", {})["node"] = others
    if same:
        op["same"] = same
    return op


def any_region(op: dict, regions, distinct: str = "") -> dict:
    op = json.loads(json.dumps(op))
    others = [r for r in regions if r != op["args"]["region"]]
    if others:
        op.setdefault("accept", {})["region"] = others
    if distinct:
        op["distinct"] = distinct
    return op


def each_to(sc: Scene, objs: list[str], dest: str, word: str = "in") -> list[dict]:
    """One pick-and-place of each of ``objs`` (node ids) to ``dest``."""
    return [o for x in objs for o in put(sc, x, dest, word)]


def stack_order(sc: Scene, keys: list[str]) -> list[str]:
    """The stacking rule: widest footprint first (the base), ties by reach from the
    robot (nearest first), then by larger y. A tie-break must be clear: equal widths
    differ in reach by 1 cm or more, or reach exactly as far and differ in y by 1 cm."""
    order = sorted(keys, key=lambda k: (-sc.area(k), round(sc.reach(k), 6), -sc.y(k)))
    for a, b in zip(order, order[1:]):
        if sc.area(a) != sc.area(b):
            continue
        dr = abs(round(sc.reach(a), 6) - round(sc.reach(b), 6))
        if (0 < dr < 0.01) or (dr == 0 and abs(sc.y(a) - sc.y(b)) < 0.01):
            raise SystemExit(f"{sc.name}: {a} and {b} are as wide and about as near "
                             f"({dr * 100:.1f} cm): the stacking order is unclear")
    return order


def clear_stack(sc: Scene, keys: list[str]) -> bool:
    """Whether the stacking order of ``keys`` is clear (see :func:`stack_order`)."""
    try:
        stack_order(sc, keys)
    except SystemExit:
        return False
    return True


def stack_ops(sc: Scene, keys: list[str], base_region: Optional[str] = None) -> list[dict]:
    order = stack_order(sc, keys)
    ops = [grasp(sc[order[0]]), to_region(base_region)] if base_region else []
    for below, k in zip(order, order[1:]):
        ops += place(sc, sc[k], sc[below], "on")
    return ops


def unstack_ops(sc: Scene, tower: list[str]) -> list[dict]:
    """``tower`` bottom first: the top block first, each released near the bottom one."""
    return [o for k in reversed(tower[1:]) for o in place(sc, sc[k], sc[tower[0]], "near")]


def matching_ops(sc: Scene, blocks: list[str], bowls: list[str]) -> list[dict]:
    """Each block that has a bowl of its colour, into that bowl."""
    colour = {k: sc.node(k).physical.colour for k in blocks + bowls}
    ops = []
    for b in blocks:
        same = [w for w in bowls if colour[w] == colour[b]]
        if same:
            ops += [grasp(sc[b]), any_of(rel_op(sc, sc[same[0]]), [sc[w] for w in same])]
    return ops


def mismatched_ops(sc: Scene, blocks: list[str], bowls: list[str]) -> list[dict]:
    """Each block into any bowl of another colour (CaP UI_1)."""
    colour = {k: sc.node(k).physical.colour for k in blocks + bowls}
    ops = []
    for b in blocks:
        other = [w for w in bowls if colour[w] != colour[b]]
        ops += [grasp(sc[b]), any_of(rel_op(sc, sc[other[0]]), [sc[w] for w in other])]
    return ops


# --------------------------------------------------------------------------- CLIPort

CLIPORT_TRAIN = ["blue", "red", "green", "yellow", "brown", "gray", "cyan"]
CLIPORT_EVAL = ["blue", "red", "green", "orange", "purple", "pink", "white"]
CLIPORT_COLORS = ["blue", "red", "green", "orange", "yellow", "purple", "pink", "cyan",
                  "brown", "white", "gray"]
CLIPORT_REGION = ((0.22, 0.56), (-0.30, 0.30))
"""CLIPort's scenes are dense (up to six 12 cm bowls and twelve objects): a wider area."""
STAND_RGB = {"lightest": (234, 175, 142), "middle": (156, 117, 95), "darkest": (78, 58, 47)}


def cliport_bowls_scene(name: str, rng, pick: str, place_c: str, n_bowls: int,
                        n_blocks: int, distractor_colours: list[str],
                        block_colours=None, bowl_colours=None) -> tuple[Scene, list, list]:
    """put-block-in-bowl / place-red-in-green: the task's bowls and blocks, then six
    distractors, each a block if rand > 0.5 else a bowl, coloured in turn."""
    sc = Scene(name)
    kinds = [("bowl", place_c)] * n_bowls + [("block", pick)] * n_blocks
    for i in range(6):
        kind = "block" if rng.random() > 0.5 else "bowl"
        pool = (block_colours if kind == "block" else bowl_colours) or distractor_colours
        kinds.append((kind, pool[i % len(pool)]))
    order = sorted(range(len(kinds)), key=lambda i: kinds[i][0] != "bowl")   # bowls first
    sizes = [0.06 if kinds[i][0] == "bowl" else (0.04, 0.04) for i in order]
    xys = _scatter(rng, sizes, CLIPORT_REGION, gap=0.012)
    bowls, blocks = [], []
    for j, i in enumerate(order):
        kind, c = kinds[i]
        key = f"{kind}{i}"
        if kind == "bowl":
            _bowl(sc, key, xys[j], c, 0.12, 0.03, rgb=TABLEAU[c])
            if i < n_bowls:
                bowls.append(key)
        else:
            _block(sc, key, xys[j], c, rgb=TABLEAU[c], yaw=float(rng.uniform(0, math.pi / 2)))
            if n_bowls <= i < n_bowls + n_blocks:
                blocks.append(key)
    return sc, blocks, bowls


def blocks_into_any(sc: Scene, blocks: list[str], bowls: list[str]) -> list[dict]:
    """Every block into one bowl of ``bowls``, the same one for all (CLIPort's "a cyan
    bowl")."""
    ops = []
    for b in blocks:
        ops += [grasp(sc[b]), any_of(rel_op(sc, sc[bowls[0]]), [sc[w] for w in bowls],
                                     same="bowl" if len(blocks) > 1 else "")]
    return ops


def external_cliport(C: Cases) -> None:
    F = "external_cliport"
    used: set = {("red", "green")}
    for split, palette, seed0 in (("seen", CLIPORT_TRAIN, 101), ("unseen", CLIPORT_EVAL, 201)):
        made, seed = 0, seed0
        while made < 6:
            rng = np.random.default_rng(seed)
            seed += 1
            pick, place_c = (str(c) for c in rng.choice(palette, 2, replace=False))
            if split == "unseen" and not {pick, place_c} & {"orange", "purple", "pink", "white"}:
                continue
            if (pick, place_c) in used:
                continue
            used.add((pick, place_c))
            n_bowls = int(rng.integers(1, 4))
            n_blocks = int(rng.integers(1, n_bowls + 1))
            others = [c for c in CLIPORT_COLORS if c not in (pick, place_c)]
            sc, blocks, bowls = cliport_bowls_scene(
                f"cliport_put_block_in_bowl_{split}_{made + 1:02d}", rng, pick, place_c,
                n_bowls, n_blocks, others)
            C.ops(F, sc, f"put the {pick} blocks in a {place_c} bowl",
                  blocks_into_any(sc, blocks, bowls), any_order=len(blocks) > 1,
                  note=f"put-block-in-bowl-{split}-colors: {n_blocks} block(s), {n_bowls} "
                       "bowl(s) of the colour, any of them (one for all)")
            made += 1
    for i, (n_bowls, n_blocks) in enumerate(((2, 1), (2, 2), (3, 3))):
        rng = np.random.default_rng(301 + i)
        sc, blocks, bowls = cliport_bowls_scene(
            f"cliport_place_red_in_green_{i + 1:02d}", rng, "red", "green", n_bowls, n_blocks,
            [], block_colours=[c for c in CLIPORT_COLORS if c != "red"],
            bowl_colours=[c for c in CLIPORT_COLORS if c != "green"])
        C.ops(F, sc, "put the red blocks in a green bowl", blocks_into_any(sc, blocks, bowls),
              any_order=len(blocks) > 1, note="place-red-in-green")
    # packing-boxes-pairs: the two colours' blocks into the brown box
    for i, (split, palette) in enumerate((("seen", CLIPORT_TRAIN), ("seen", CLIPORT_TRAIN),
                                          ("unseen", CLIPORT_EVAL), ("unseen", CLIPORT_EVAL))):
        rng = np.random.default_rng(401 + i)
        while True:
            c1, c2 = (str(c) for c in rng.choice([c for c in palette if c != "brown"], 2,
                                                  replace=False))
            if split == "seen" or {c1, c2} & {"orange", "purple", "pink", "white"}:
                break
        n = int(rng.integers(2, 5))
        cols = [c1, c2] + [str(rng.choice([c1, c2])) for _ in range(n - 2)]
        other = [c for c in palette if c not in (c1, c2)]
        dcols = [str(c) for c in rng.choice(other, 4)]
        sc = Scene(f"cliport_packing_boxes_pairs_{split}_{i % 2 + 1:02d}")
        w, l = float(rng.uniform(0.15, 0.22)), float(rng.uniform(0.13, 0.18))
        bxy = (round(float(rng.uniform(0.30, 0.40)), 3), round(float(rng.uniform(-0.12, 0.12)), 3))
        _brown_box(sc, "box", bxy, w, l, rgb=TABLEAU["brown"])
        sizes = [tuple(float(round(v, 3)) for v in rng.uniform(0.04, 0.05, 2))
                 for _ in cols + dcols]
        xys = _scatter(rng, sizes, CLIPORT_REGION, 0.015, taken=[(bxy, _radius((w, l)))])
        keys = []
        for j, (c, sz, xy) in enumerate(zip(cols + dcols, sizes, xys)):
            _block(sc, f"b{j}", xy, c, (sz[0], sz[1], 0.04), rgb=TABLEAU[c])
            keys.append(f"b{j}")
        relevant = [sc[k] for k in keys[:n]]
        C.ops(F, sc, f"pack all the {c1} and {c2} blocks into the brown box",
              each_to(sc, relevant, sc["box"]), any_order=True,
              note=f"packing-boxes-pairs-{split}-colors: {n} blocks of the two colours")
    for i in range(2):
        rng = np.random.default_rng(451 + i)
        sc = Scene(f"cliport_packing_boxes_{i + 1:02d}")
        w, l = float(rng.uniform(0.16, 0.22)), float(rng.uniform(0.14, 0.18))
        bxy = (round(float(rng.uniform(0.30, 0.40)), 3), round(float(rng.uniform(-0.12, 0.12)), 3))
        _brown_box(sc, "box", bxy, w, l, rgb=TABLEAU["brown"])
        n = 3 + i
        cols = [str(c) for c in rng.choice([c for c in CLIPORT_COLORS if c != "brown"], n)]
        sizes = [tuple(float(round(v, 3)) for v in rng.uniform(0.04, 0.05, 2)) for _ in cols]
        xys = _scatter(rng, sizes, CLIPORT_REGION, 0.015, taken=[(bxy, _radius((w, l)))])
        items = [_block(sc, f"b{j}", xy, c, (sz[0], sz[1], 0.04), cat="box", rgb=TABLEAU[c])
                 for j, (c, sz, xy) in enumerate(zip(cols, sizes, xys))]
        C.ops(F, sc, "pack all the boxes inside the brown box", each_to(sc, items, sc["box"]),
              any_order=True, note="packing-boxes: every box but the brown one")
    # stack-block-pyramid-seq: the bottom row, one step at a time (and once as a chain)
    stand_poses = [((0.44, -0.02), 0.0), ((0.30, 0.10), math.pi / 2), ((0.44, 0.06), math.pi / 6)]
    for i, ((sx, sy), yaw) in enumerate(stand_poses):
        palette = CLIPORT_TRAIN if i != 1 else CLIPORT_EVAL
        rng = np.random.default_rng(501 + i)
        # no brown block among the six: the stand's squares are "the brown blocks"
        cols = [str(c) for c in rng.permutation(palette) if c != "brown"][:6]
        sc = Scene(f"cliport_stack_block_pyramid_seq_{i + 1:02d}")
        pads = []
        for j, shade in enumerate(("lightest", "middle", "darkest")):
            off = (j - 1) * 0.076
            xy = (round(sx - math.sin(yaw) * off, 3), round(sy + math.cos(yaw) * off, 3))
            pads.append(_block(sc, shade, xy, "brown", (0.05, 0.05, 0.005), rgb=STAND_RGB[shade],
                               yaw=yaw, role="support"))
        taken = [((sc.x(k), sc.y(k)), 0.04) for k in ("lightest", "middle", "darkest")]
        xys = _scatter(rng, [(0.04, 0.04)] * 6, WORKSPACE, 0.01, taken=taken)
        for j, (c, xy) in enumerate(zip(cols, xys)):
            _block(sc, c, xy, c, rgb=TABLEAU[c], yaw=float(rng.uniform(0, math.pi / 2)))
        for c, shade in zip(cols[:3], ("lightest", "middle", "darkest")):
            C.ops(F, sc, f"put the {c} block on the {shade} brown block",
                  place(sc, sc[c], sc[shade], "on"),
                  note="stack-block-pyramid-seq: the stand's squares are brown blocks told "
                       "apart by lightness")
        if i == 0:
            C.ops(F, sc, ", then ".join(f"put the {c} block on the {shade} brown block"
                                        for c, shade in zip(cols[:3], ("lightest", "middle",
                                                                       "darkest"))),
                  [o for c, shade in zip(cols[:3], ("lightest", "middle", "darkest"))
                   for o in place(sc, sc[c], sc[shade], "on")],
                  note="the bottom row's three steps as one command")


# --------------------------------------------------------------------------- CaP

CAP_COLOURS = ["blue", "red", "green", "orange", "yellow", "pink", "cyan", "brown"]
"""tester.py ATTRIBUTES' block / bowl colours."""


def cap_scene(name: str, rng, n_blocks: int, n_bowls: int, accept=None,
              block_region=WORKSPACE, bowl_xy=None, tries: int = 400):
    """Blocks and bowls with colours drawn without replacement from CAP_COLOURS (each
    kind on its own), bowls placed first; ``accept(sc, blocks, bowls)`` rejects a draw."""
    for _ in range(tries):
        bcols = [str(c) for c in rng.choice(CAP_COLOURS, n_blocks, replace=False)]
        wcols = [str(c) for c in rng.choice(CAP_COLOURS, n_bowls, replace=False)]
        sc = Scene(name)
        if bowl_xy is not None:
            wxy = [bowl_xy] + _scatter(rng, [0.06] * (n_bowls - 1), WORKSPACE, 0.02,
                                       taken=[(bowl_xy, 0.06)])
        else:
            wxy = _scatter(rng, [0.06] * n_bowls, WORKSPACE, 0.02)
        bowls = []
        for c, xy in zip(wcols, wxy):
            _bowl(sc, f"{c}_bowl", xy, c, 0.12, 0.045, rgb=TABLEAU[c])
            bowls.append(f"{c}_bowl")
        try:
            bxy = _scatter(rng, [(0.04, 0.04)] * n_blocks, block_region, 0.02,
                           taken=[(xy, 0.06) for xy in wxy], tries=300)
        except SystemExit:
            continue
        blocks = []
        for c, xy in zip(bcols, bxy):
            _block(sc, f"{c}_block", xy, c, rgb=TABLEAU[c])
            blocks.append(f"{c}_block")
        if accept is None or accept(sc, blocks, bowls):
            return sc, blocks, bowls
    raise SystemExit(f"{name}: no draw accepted")


def external_cap(C: Cases) -> None:
    F = "external_cap"
    T = {"SI_0": "Pick up the {block} and place it on the {object1}",
         "SI_1": "Stack all the blocks",
         "SI_2": "Put all the blocks on the {corner_or_side}",
         "SI_3": "Put the blocks in the {bowl}",
         "SI_4": "Put all the blocks in the bowls with matching colors",
         "SI_5": "Pick up all blocks that are located to the {direction} of the {bowl} and "
                 "place them on the {corner_or_side}",
         "SI_6": "Pick up the block {distance} to the {bowl} and place it on the "
                 "{corner_or_side}",
         "SI_7": "Pick up the {nth} block from the {direction} and place it on the "
                 "{corner_or_side}",
         "UI_0": "Put all the blocks in different corners",
         "UI_1": "Put the blocks in the bowls with mismatched colors",
         "UI_2": "Stack all the blocks on the {corner_or_side}",
         "UI_3": "Pick up the {block} and place it {magnitude} to the {direction} of the "
                 "{bowl}",
         "UI_4": "Pick up the {block} and place it in the corner {distance} to the {bowl}",
         "UI_6": "Put all the blocks in different sides"}

    def name(k):
        """'red_block' -> 'red block'."""
        return k.replace("_", " ")

    # SI_0: onto a block (on) or a bowl (in; "on" accepted)
    for i, (nb, nw, onto) in enumerate(((2, 2, "block"), (3, 2, "bowl"), (4, 3, "block"),
                                        (3, 4, "bowl"))):
        sc, blocks, bowls = cap_scene(f"cap_si0_{i + 1:02d}", np.random.default_rng(601 + i),
                                      nb, nw)
        x = blocks[0]
        y = blocks[1] if onto == "block" else bowls[-1]
        C.ops(F, sc, T["SI_0"].format(block=name(x), object1=name(y)),
              [grasp(sc[x]), rel_op(sc, sc[y], "on")], note="SI_0")
    # SI_1: stack all the blocks (all 4 cm: the nearest block is the base)
    for i, (nb, nw) in enumerate(((3, 2), (4, 1))):
        sc, blocks, bowls = cap_scene(f"cap_si1_{i + 1:02d}", np.random.default_rng(611 + i),
                                      nb, nw, accept=lambda sc, bl, bw: clear_stack(sc, bl))
        C.ops(F, sc, T["SI_1"], stack_ops(sc, blocks),
              note="SI_1: equal blocks, so the nearest is the base, then by reach")
    # SI_2: every block to a corner or side
    for i, (nb, nw, where) in enumerate(((2, 1, "top left corner"), (3, 2, "bottom side"),
                                         (4, 2, "right side"))):
        reg = REGION_WORDS[where]
        sc, blocks, bowls = cap_scene(
            f"cap_si2_{i + 1:02d}", np.random.default_rng(621 + i), nb, nw,
            accept=lambda sc, bl, bw, reg=reg: all(region_of(sc.xy(k)) != reg for k in bl + bw))
        C.ops(F, sc, T["SI_2"].format(corner_or_side=where),
              [o for k in blocks for o in (grasp(sc[k]), to_region(reg))], any_order=True,
              note=f"SI_2: region {reg}")
    # SI_3: the blocks into one bowl
    for i, (nb, nw) in enumerate(((2, 2), (3, 1), (4, 3))):
        sc, blocks, bowls = cap_scene(f"cap_si3_{i + 1:02d}", np.random.default_rng(631 + i),
                                      nb, nw)
        w = bowls[-1]
        C.ops(F, sc, T["SI_3"].format(bowl=name(w)), each_to(sc, [sc[k] for k in blocks],
                                                                  sc[w]),
              any_order=True, note="SI_3")
    # SI_4 / UI_1: matching and mismatched colours
    for i, n_match in enumerate((2, 3)):
        sc, blocks, bowls = cap_scene(
            f"cap_si4_{i + 1:02d}", np.random.default_rng(641 + i), 4, 4,
            accept=lambda sc, bl, bw, m=n_match: len({k.split("_")[0] for k in bl}
                                                     & {k.split("_")[0] for k in bw}) == m)
        C.ops(F, sc, T["SI_4"], matching_ops(sc, blocks, bowls), any_order=True,
              note=f"SI_4: {n_match} blocks have a bowl of their colour; the others stay")
    for i in range(2):
        sc, blocks, bowls = cap_scene(f"cap_ui1_{i + 1:02d}", np.random.default_rng(651 + i),
                                      4, 4)
        C.ops(F, sc, T["UI_1"], mismatched_ops(sc, blocks, bowls), any_order=True,
              note="UI_1: each block into any bowl of another colour")
    # SI_5: the blocks on one side of a bowl, to a region (hand placed: two blocks
    # well inside the side's 45 degree cone, the others on the far side of the bowl)
    si5 = [("left", "green", {}, {"pink": (0.33, 0.14), "cyan": (0.44, 0.16),
                                  "yellow": (0.30, -0.17), "green": (0.48, -0.15)},
            (0.38, -0.02), "bottom side"),
           ("top", "brown", {"pink": (0.40, -0.16)},
            {"red": (0.47, 0.02), "cyan": (0.50, 0.12), "blue": (0.27, -0.12),
             "green": (0.26, 0.19)}, (0.34, 0.05), "left side")]
    for i, (direction, bowl_c, other_bowls, blocks_xy, bowl_xy, where) in enumerate(si5):
        sc = Scene(f"cap_si5_{i + 1:02d}")
        _bowl(sc, f"{bowl_c}_bowl", bowl_xy, bowl_c, 0.12, 0.045, rgb=TABLEAU[bowl_c])
        for c, xy in other_bowls.items():
            _bowl(sc, f"{c}_bowl", xy, c, 0.12, 0.045, rgb=TABLEAU[c])
        for c, xy in blocks_xy.items():
            _block(sc, f"{c}_block", xy, c, rgb=TABLEAU[c])
        ref = f"{bowl_c}_bowl"
        blocks = [f"{c}_block" for c in blocks_xy]
        meant = [k for k in blocks if in_direction(sc, k, ref, direction)]
        assert len(meant) == 2 and all(off_axis_deg(sc, k, ref, direction) > 90
                                       for k in blocks if k not in meant)
        reg = REGION_WORDS[where]
        assert all(region_of(sc.xy(k)) != reg for k in blocks)
        C.ops(F, sc, T["SI_5"].format(direction=direction, bowl=f"{bowl_c} bowl",
                                      corner_or_side=where),
              [o for k in meant for o in (grasp(sc[k]), to_region(reg))], any_order=True,
              note=f"SI_5: {direction} of the bowl = within 45 deg of that axis")
    # SI_6: the block closest / farthest to a bowl
    for i, (distance, nw, where) in enumerate((("closest", 2, "top right corner"),
                                               ("farthest", 3, "bottom right corner"),
                                               ("closest", 3, "left side"))):
        which = "min" if distance == "closest" else "max"

        def ok(sc, bl, bw, which=which):
            return unique_extreme(sc, bl, lambda k: sc.dist(k, bw[0]), which, 0.04) is not None
        sc, blocks, bowls = cap_scene(f"cap_si6_{i + 1:02d}", np.random.default_rng(671 + i),
                                      4, nw, accept=ok)
        k = unique_extreme(sc, blocks, lambda k: sc.dist(k, bowls[0]), which, 0.04)
        C.ops(F, sc, T["SI_6"].format(distance=distance, bowl=name(bowls[0]),
                                      corner_or_side=where),
              [grasp(sc[k]), to_region(REGION_WORDS[where])], note="SI_6")
    # SI_7: the nth block from a direction
    for i, (nth, direction, where) in enumerate((("second", "left", "top left corner"),
                                                 ("first", "top", "right side"),
                                                 ("third", "right", "bottom left corner"))):
        axis = np.asarray(_AXES[direction])

        def ok(sc, bl, bw, axis=axis):
            v = sorted(float(sc.xy(k) @ axis) for k in bl)
            return all(b - a >= 0.04 for a, b in zip(v, v[1:]))
        sc, blocks, bowls = cap_scene(f"cap_si7_{i + 1:02d}", np.random.default_rng(681 + i),
                                      4, 1 + i % 2, accept=ok)
        order = sorted(blocks, key=lambda k: -float(sc.xy(k) @ axis))
        k = order[["first", "second", "third", "fourth"].index(nth)]
        C.ops(F, sc, T["SI_7"].format(nth=nth, direction=direction, corner_or_side=where),
              [grasp(sc[k]), to_region(REGION_WORDS[where])],
              note=f"SI_7: counted from the {direction} edge"
                   + (" (top = far from the robot)" if direction == "top" else ""))
    # UI_0 / UI_6: different corners / sides (any assignment, none used twice)
    for tag, cells, seed in (("UI_0", CORNERS, 691), ("UI_6", SIDE_CELLS, 692)):
        sc, blocks, bowls = cap_scene(f"cap_{tag.lower().replace('_', '')}_01",
                                      np.random.default_rng(seed), 4, 2)
        C.ops(F, sc, T[tag], [o for k, c in zip(blocks, cells) for o in
                              (grasp(sc[k]), any_region(to_region(c), cells, "cell"))],
              any_order=True, note=f"{tag}: any one-to-one assignment of the cells")
    # UI_2: stack all the blocks on a region (the base goes there first)
    for i, (nb, where) in enumerate(((3, "top right corner"), (2, "left side"))):
        reg = REGION_WORDS[where]
        sc, blocks, bowls = cap_scene(
            f"cap_ui2_{i + 1:02d}", np.random.default_rng(701 + i), nb, 1 + i,
            accept=lambda sc, bl, bw, reg=reg: (all(region_of(sc.xy(k)) != reg for k in bl + bw)
                                                and clear_stack(sc, bl)))
        C.ops(F, sc, T["UI_2"].format(corner_or_side=where), stack_ops(sc, blocks, reg),
              note="UI_2: the base block to the region, the others stacked on it")
    # UI_3: 10 cm to a side of a bowl
    rel = {"left": "left_of", "right": "right_of", "top": "behind", "bottom": "in_front_of"}
    for i, direction in enumerate(("left", "bottom", "top")):
        sc, blocks, bowls = cap_scene(f"cap_ui3_{i + 1:02d}", np.random.default_rng(711 + i),
                                      2 + i % 2, 2, bowl_xy=(0.38, 0.0))
        C.ops(F, sc, T["UI_3"].format(block=name(blocks[0]), magnitude="10 cm",
                                      direction=direction, bowl=name(bowls[0])),
              [grasp(sc[blocks[0]]), beside(sc[bowls[0]], rel[direction])],
              note="UI_3: a side relation (top = behind, far from the robot); its 10 cm is "
                   "the side's own distance (offsets are not scored)")
    # UI_4: the corner closest / farthest to a bowl
    for i, distance in enumerate(("closest", "farthest")):
        which = "min" if distance == "closest" else "max"

        def corner_ok(sc, bl, bw, which=which):
            d = sorted(float(np.hypot(*(region_centre(c) - sc.xy(bw[0])))) for c in CORNERS)
            d = d if which == "min" else d[::-1]
            return abs(d[0] - d[1]) >= 0.04
        sc, blocks, bowls = cap_scene(f"cap_ui4_{i + 1:02d}", np.random.default_rng(721 + i),
                                      2, 1 + i, accept=corner_ok)
        c = sorted(CORNERS, key=lambda c: float(np.hypot(*(region_centre(c) - sc.xy(bowls[0])))),
                   reverse=(which == "max"))[0]
        C.ops(F, sc, T["UI_4"].format(block=name(blocks[0]), distance=distance,
                                      bowl=name(bowls[0])),
              [grasp(sc[blocks[0]]), to_region(c)], note=f"UI_4: {c}")


# --------------------------------------------------------------------------- VIMA

VIMA_SET_1 = ["red", "green", "yellow"]
VIMA_SET_2 = ["blue", "purple", "cyan", "olive"]
VIMA_ALL = ["blue", "red", "green", "orange", "yellow", "purple", "pink", "cyan", "olive"]
VIMA_BLOCK = 0.049
VIMA_BASE_R = {"bowl": 0.06, "frame": 0.08, "square": 0.085, "container": 0.06, "pallet": 0.075,
               "pan": 0.06}


def external_vima(C: Cases) -> None:
    F = "external_vima"
    # visual_manipulation: "Put the {dragged_obj} into the {base_obj}." (L1, L2, L3)
    levels = [("L1", VIMA_SET_1, VIMA_SET_2, ["bowl", "frame", "container", "square"]),
              ("L2", VIMA_SET_2, VIMA_SET_1, ["bowl", "frame", "container", "square"]),
              ("L3", VIMA_ALL, VIMA_ALL, ["pallet", "pan", "pallet"])]
    said: set = set()
    for lv, dragged_tex, base_tex, bases in levels:
        for i, kind in enumerate(bases):
            rng = np.random.default_rng(801 + 10 * int(lv[1]) + i)
            while True:   # a new (block, base) pair for every variant
                tex = str(rng.choice(dragged_tex))
                btex = str(rng.choice([t for t in base_tex if t != tex]))
                if (tex, btex, kind) not in said:
                    said.add((tex, btex, kind))
                    break
            sc = Scene(f"vima_visual_manipulation_{lv.lower()}_{i + 1:02d}")
            # the distractor: any (kind, texture) but the base's and the dragged block's
            combos = [(k, t) for k in ["block"] + bases
                      for t in dict.fromkeys(dragged_tex + base_tex)
                      if (k, t) not in ((kind, btex), ("block", tex))]
            dk, dt = combos[int(rng.integers(len(combos)))]
            sizes = [VIMA_BASE_R[kind], _radius((VIMA_BLOCK,) * 2),
                     VIMA_BASE_R.get(dk, _radius((VIMA_BLOCK,) * 2))]
            xys = _scatter(rng, sizes, WORKSPACE, 0.025)
            base = _vima_base(sc, "base", kind, xys[0], btex)
            blk = _block(sc, "dragged", xys[1], tex, VIMA_BLOCK, rgb=TABLEAU[tex],
                         yaw=float(rng.uniform(0, math.pi / 2)))
            if dk == "block":
                _block(sc, "distractor", xys[2], dt, VIMA_BLOCK, rgb=TABLEAU[dt])
            else:
                _vima_base(sc, "distractor", dk, xys[2], dt)
            C.ops(F, sc, f"Put the {tex} block into the {btex} {kind}.",
                  [grasp(blk), rel_op(sc, base, "in")],
                  note=f"visual_manipulation {lv}; distractor {dt} {dk}")
    # manipulate_old_neighbor: a 3 x 2 array, one cell empty; north = -x (nearer the
    # robot), south = +x, west = -y, east = +y (VIMA's top view, docs/external_suites.md)
    rows_x, cols_y = (0.2725, 0.36, 0.4475), (-0.21, -0.035)
    step = {"north": (-1, 0), "south": (1, 0), "west": (0, -1), "east": (0, 1)}
    specs = [("L1", "bowl", VIMA_SET_1, VIMA_SET_2), ("L1", "frame", VIMA_SET_1, VIMA_SET_2),
             ("L2", "container", VIMA_SET_2, VIMA_SET_1), ("L2", "bowl", VIMA_SET_2, VIMA_SET_1),
             ("L3", "pallet", VIMA_ALL, VIMA_ALL)]
    for i, (lv, kind, dragged_tex, base_tex) in enumerate(specs):
        rng = np.random.default_rng(851 + i)
        cells = [(r, c) for r in range(3) for c in range(2)]
        while True:
            d_cell = cells[int(rng.integers(6))]
            direction = str(rng.choice(list(step)))
            n_cell = (d_cell[0] + step[direction][0], d_cell[1] + step[direction][1])
            if n_cell in cells:
                break
        rest = [c for c in cells if c not in (d_cell, n_cell)]
        empty = rest[int(rng.integers(len(rest)))]
        rest = [c for c in rest if c != empty]
        task = [str(t) for t in rng.choice(dragged_tex, 2, replace=False)]
        pool = [t for t in dragged_tex if t not in task]
        pool += [t for t in ["orange", "pink"] + VIMA_ALL if t not in pool and t not in task]
        btex = str(rng.choice([t for t in base_tex if t not in task]))
        pool = [t for t in pool if t != btex]
        sc = Scene(f"vima_manipulate_old_neighbor_{lv.lower()}_{i + 1:02d}")
        base = _vima_base(sc, "base", kind, (0.36, 0.155), btex, scale=0.9)
        ids = {}
        for cell, tex in [(d_cell, task[0]), (n_cell, task[1])] + list(zip(rest, pool)):
            ids[cell] = _block(sc, f"cell{cell[0]}{cell[1]}", (rows_x[cell[0]], cols_y[cell[1]]),
                               tex, VIMA_BLOCK, rgb=TABLEAU[tex])
        C.ops(F, sc, f"First put {task[0]} block into {btex} {kind} then put the object "
                     f"that was previously at its {direction} into the same {btex} {kind}.",
              put(sc, ids[d_cell], base) + put(sc, ids[n_cell], base),
              note=f"manipulate_old_neighbor {lv}: the neighbour to the {direction} in the "
                   "array; order kept (VIMA fails the neighbour first)")
    # same_texture (L4): the objects of the base's colour into it
    for i, kind in enumerate(("bowl", "pallet", "frame")):
        rng = np.random.default_rng(871 + i)
        tex = str(rng.choice(VIMA_ALL))
        other = str(rng.choice([t for t in VIMA_ALL if t != tex]))
        sc = Scene(f"vima_same_texture_l4_{i + 1:02d}")
        xys = _scatter(rng, [VIMA_BASE_R[kind] * 9 / 7] + [0.035] * (3 + i % 2), WORKSPACE,
                       0.025)
        base = _vima_base(sc, "base", kind, xys[0], tex, scale=0.9)
        same = [_block(sc, f"s{j}", xys[1 + j], tex, (VIMA_BLOCK, VIMA_BLOCK, 0.021),
                       rgb=TABLEAU[tex]) for j in range(2)]
        for j in range(1 + i % 2):
            _block(sc, f"o{j}", xys[3 + j], other, (VIMA_BLOCK, VIMA_BLOCK, 0.021),
                   rgb=TABLEAU[other])
        C.ops(F, sc, f"Put all objects with the same texture as {tex} {kind} into it.",
              each_to(sc, same, base), any_order=True,
              note="same_texture: 'texture' is the colour here (plain textures only)")


# --------------------------------------------------------------------------- CALVIN

CALVIN_BLOCKS = {"red": (0.05, 0.04, 0.04), "blue": (0.05, 0.04, 0.04), "pink": (0.04, 0.04, 0.04)}
CALVIN_REGION = ((0.23, 0.40), (0.09, 0.26))


def calvin_desk(name: str, seed: int, blocks=("red", "blue"), drawer: str = "closed",
                led: str = "off", tower=None, in_drawer=None) -> Scene:
    """CALVIN's desk on ours: the drawer's front at y = -0.10, the LED's push button at
    (0.22, 0.22) (its context says what it switches), the blocks left of the drawer."""
    rng = np.random.default_rng(seed)
    sc = Scene(name)
    _drawer(sc, "drawer", -0.10, drawer)
    _button(sc, "button", (0.22, 0.22), "white",
            context=f"push button that switches the green LED light on and off; the LED is {led}")
    loose = [c for c in blocks if not tower or c not in tower[1:]]
    xys = _scatter(rng, [CALVIN_BLOCKS[c][:2] for c in loose], CALVIN_REGION, 0.015,
                   taken=[((0.22, 0.22), 0.03)])
    for c, xy in zip(loose, xys):
        _block(sc, c, xy, c, CALVIN_BLOCKS[c], rgb=CALVIN_RGB[c],
               yaw=float(rng.uniform(0, math.pi)) if c != in_drawer else 0.0)
    for below, c in zip(tower or (), (tower or ())[1:]):
        b = sc.node(below)
        _block(sc, c, (b.position_m[0], -b.position_m[1] if sc.mirror else b.position_m[1]), c,
               CALVIN_BLOCKS[c], rgb=CALVIN_RGB[c], z=_on_top(sc, below, CALVIN_BLOCKS[c][2]))
    if in_drawer:
        _block(sc, in_drawer, (0.45, -0.10), in_drawer, CALVIN_BLOCKS[in_drawer],
               rgb=CALVIN_RGB[in_drawer], z=0.05)
    return sc


def external_calvin(C: Cases) -> None:
    F = "external_calvin"
    sc = calvin_desk("calvin_open_drawer_01", 901, ("red", "blue"))
    C.ops(F, sc, "open the drawer", open_drawer(sc["drawer"]))
    sc = calvin_desk("calvin_open_drawer_02", 902, ("pink",), led="on")
    C.ops(F, sc, "open the drawer", open_drawer(sc["drawer"]))
    sc = calvin_desk("calvin_close_drawer_01", 903, ("blue", "pink"), drawer="open")
    C.ops(F, sc, "close the drawer", close_drawer(sc["drawer"]))
    sc = calvin_desk("calvin_close_drawer_02", 904, ("red",), drawer="open", led="on")
    C.ops(F, sc, "close the drawer", close_drawer(sc["drawer"]))
    for i, (c, others) in enumerate((("red", ("red", "pink")), ("blue", ("red", "blue")),
                                     ("pink", ("blue", "pink")))):
        sc = calvin_desk(f"calvin_lift_{c}_block_table_01", 911 + i, others)
        C.ops(F, sc, f"pick up the {c} block", [grasp(sc[c])])
    sc = calvin_desk("calvin_lift_red_block_table_02", 915, ("red", "blue", "pink"), drawer="open")
    C.ops(F, sc, "lift the red block", [grasp(sc["red"])], note="CALVIN's lift task")
    for i, c in enumerate(("red", "blue", "pink")):
        sc = calvin_desk(f"calvin_place_in_drawer_{i + 1:02d}", 921 + i, (c,), drawer="open")
        C.ops(F, sc, "put the block in the drawer", put(sc, sc[c], sc["drawer"]),
              note="the only block on the desk")
    for i, pair in enumerate((("red", "blue"), ("blue", "pink"), ("pink", "red"))):
        sc = calvin_desk(f"calvin_stack_block_{i + 1:02d}", 931 + i, pair)
        C.ops(F, sc, "stack the blocks", stack_ops(sc, list(pair)),
              note="the wider block is the base (red and blue tie: the nearer one)")
    sc = calvin_desk("calvin_turn_on_led_01", 941, ("red",), led="off")
    C.ops(F, sc, "turn on the led light", press(sc["button"]),
          note="the LED is switched by the push button (its context)")
    sc = calvin_desk("calvin_turn_on_led_02", 942, ("blue", "pink"), drawer="open", led="off")
    C.ops(F, sc, "turn on the led light", press(sc["button"]))
    sc = calvin_desk("calvin_turn_off_led_01", 943, ("pink", "blue"), led="on")
    C.ops(F, sc, "turn off the led light", press(sc["button"]))
    sc = calvin_desk("calvin_push_button_01", 944, ("red", "pink"), led="on")
    C.ops(F, sc, "push the button", press(sc["button"]))
    for i, tower in enumerate((("red", "blue"), ("blue", "pink"))):
        sc = calvin_desk(f"calvin_unstack_block_{i + 1:02d}", 951 + i, tower, tower=tower)
        C.ops(F, sc, "unstack the blocks", unstack_ops(sc, list(tower)),
              note="the top block off, next to the bottom one")
    sc = calvin_desk("calvin_lift_red_block_drawer_01", 961, ("blue",), drawer="open",
                     in_drawer="red")
    C.ops(F, sc, "grasp the red block in the drawer", [grasp(sc["red"])])
    sc = calvin_desk("calvin_lift_pink_block_drawer_01", 962, ("red",), drawer="open",
                     in_drawer="pink")
    C.ops(F, sc, "grasp the pink block in the drawer", [grasp(sc["pink"])])
    # chains, as one command (CALVIN gives them one step at a time)
    sc = calvin_desk("calvin_chain_01", 971, ("red", "pink"))
    C.ops(F, sc, "open the drawer, then pick up the red block, then put the block in the "
                 "drawer, then turn on the led light",
          open_drawer(sc["drawer"]) + put(sc, sc["red"], sc["drawer"]) + press(sc["button"]),
          note="chain: 'the block' is the one held")
    sc = calvin_desk("calvin_chain_02", 972, ("blue",), led="on")
    C.ops(F, sc, "turn off the led light and then open the drawer",
          press(sc["button"]) + open_drawer(sc["drawer"]))
    sc = calvin_desk("calvin_chain_03", 973, ("blue", "pink"), drawer="open")
    C.ops(F, sc, "pick up the pink block, put the block in the drawer, then close the drawer",
          put(sc, sc["pink"], sc["drawer"]) + close_drawer(sc["drawer"]))
    # what our desk does not have: the sliding door, the light bulb, the slider
    sc = calvin_desk("calvin_no_slider_01", 981, ("red", "blue"))
    C.refuse(F, sc, "slide the door to the left", ["door"], note="no sliding door")
    sc = calvin_desk("calvin_no_slider_02", 982, ("pink",), drawer="open")
    C.refuse(F, sc, "slide the door to the right", ["door"], note="no sliding door")
    sc = calvin_desk("calvin_no_bulb_01", 983, ("blue", "pink"), led="on")
    C.refuse(F, sc, "turn on the light bulb", ["light bulb"], note="no bulb, no lever")
    sc = calvin_desk("calvin_no_slider_03", 984, ("red",))
    C.refuse(F, sc, "put the block in the sliding cabinet", ["sliding cabinet"])
    sc = calvin_desk("calvin_no_slider_04", 985, ("red", "blue"), drawer="open")
    C.refuse(F, sc, "pick up the pink block in the sliding cabinet", ["sliding cabinet"],
             note="the pink block is in CALVIN's slider: not on our desk")


# --------------------------------------------------------------------------- new layouts


def colour_blocks(mirror=False):
    """Four blocks and three 12 cm bowls, two of them the colour of a block."""
    sc = Scene("colour_blocks", mirror)
    _block(sc, "red", (0.29, 0.15), "red")
    _block(sc, "blue", (0.30, -0.02), "blue")
    _block(sc, "green", (0.27, -0.16), "green")
    _block(sc, "yellow", (0.40, 0.05), "yellow")
    _bowl(sc, "redbowl", (0.47, 0.18), "red", 0.12)
    _bowl(sc, "bluebowl", (0.47, -0.02), "blue", 0.12)
    _bowl(sc, "graybowl", (0.44, -0.20), "gray", 0.12)
    return sc


def gray_bowls(mirror=False):
    """Two green blocks, two gray bowls (CLIPort's "a gray bowl")."""
    sc = Scene("gray_bowls", mirror)
    _block(sc, "g1", (0.27, 0.12), "green")
    _block(sc, "g2", (0.32, -0.10), "green")
    _block(sc, "red", (0.26, -0.22), "red")
    _bowl(sc, "w1", (0.46, 0.16), "gray", 0.12)
    _bowl(sc, "w2", (0.47, -0.08), "gray", 0.12)
    _bowl(sc, "blue", (0.34, 0.28), "blue", 0.12)
    return sc


def block_sizes(mirror=False):
    sc = Scene("block_sizes", mirror)
    _block(sc, "big", (0.30, 0.12), "red", 0.05)
    _block(sc, "mid", (0.42, -0.05), "blue", 0.04)
    _block(sc, "small", (0.28, -0.14), "green", 0.03)
    _plate(sc, "plate", (0.45, 0.20), "white")
    return sc


def block_bar(mirror=False):
    """A 8 x 4 cm bar, two 5 cm cubes at the same reach, a 4 cm cube."""
    sc = Scene("block_bar", mirror)
    _block(sc, "bar", (0.46, 0.10), "yellow", (0.08, 0.04, 0.04))
    _block(sc, "red", (0.30, -0.10), "red", 0.05)
    _block(sc, "blue", (0.32, 0.12), "blue", 0.05)
    _block(sc, "pink", (0.42, -0.18), "pink", 0.04)
    _bowl(sc, "bowl", (0.52, -0.06), "white")
    return sc


def tower3(mirror=False):
    """A tower (5 cm red, 4 cm blue, 3 cm green on top), a loose block, a bowl."""
    sc = Scene("tower3", mirror)
    _block(sc, "red", (0.34, 0.10), "red", 0.05)
    _block(sc, "blue", (0.34, 0.10), "blue", 0.04, z=_on_top(sc, "red", 0.04))
    _block(sc, "green", (0.34, 0.10), "green", 0.03, z=_on_top(sc, "blue", 0.03))
    _block(sc, "yellow", (0.30, -0.15), "yellow")
    _bowl(sc, "bowl", (0.46, -0.12), "white")
    return sc


def tower2(mirror=False):
    sc = Scene("tower2", mirror)
    _block(sc, "red", (0.40, -0.10), "red", rgb=TABLEAU["red"])
    _block(sc, "cyan", (0.40, -0.10), "cyan", z=_on_top(sc, "red", 0.04), rgb=TABLEAU["cyan"])
    _block(sc, "orange", (0.28, 0.12), "orange", rgb=TABLEAU["orange"])
    _plate(sc, "plate", (0.46, 0.16), "white")
    return sc


def row4(mirror=False):
    """Four blocks in a row across the table (two red), a plate and a bowl behind."""
    sc = Scene("row4", mirror)
    for k, y, c in (("b1", 0.18, "red"), ("b2", 0.06, "blue"), ("b3", -0.06, "red"),
                    ("b4", -0.18, "green")):
        _block(sc, k, (0.34, y), c)
    _plate(sc, "plate", (0.50, 0.16), "white")
    _bowl(sc, "bowl", (0.50, -0.15), "yellow")
    return sc


def column3(mirror=False):
    """Three cubes in a line away from the robot."""
    sc = Scene("column3", mirror)
    _cube(sc, "near", (0.27, 0.05), "yellow")
    _cube(sc, "mid", (0.37, 0.05), "green")
    _cube(sc, "far", (0.47, 0.05), "blue")
    _bowl(sc, "bowl", (0.36, -0.18), "red")
    _plate(sc, "plate", (0.40, 0.24), "white")
    return sc


def fruit_mix(mirror=False):
    """Five fruit (two apples), a carrot, a cube, a basket and a bowl."""
    sc = Scene("fruit_mix", mirror)
    _fruit(sc, "apple1", "apple", (0.27, 0.17), "red", 0.06)
    _fruit(sc, "apple2", "apple", (0.31, -0.05), "red", 0.06)
    _fruit(sc, "orange", "orange", (0.40, 0.10), "orange")
    _long(sc, "banana", "banana", (0.47, -0.04), "yellow", 0.17, 0.035, material="organic")
    _fruit(sc, "strawberry", "strawberry", (0.26, 0.05), "red", 0.035)
    _long(sc, "carrot", "carrot", (0.22, -0.12), "orange", 0.14, 0.03, material="organic",
          yaw=math.pi / 2)
    _basket(sc, "basket", (0.40, -0.22))
    _bowl(sc, "bowl", (0.50, 0.20), "white")
    _cube(sc, "cube", (0.36, 0.27), "blue")
    return sc


def dishes(mirror=False):
    sc = Scene("dishes", mirror)
    _plate(sc, "plate", (0.30, 0.18), "white")
    _bowl(sc, "bowl", (0.46, 0.15), "blue")
    _cup(sc, "cup", (0.30, -0.12), "green")
    _fruit(sc, "apple", "apple", (0.40, -0.03), "red", 0.06)
    _fruit(sc, "orange", "orange", (0.47, -0.18), "orange")
    return sc


def single_bowl(mirror=False):
    sc = Scene("single_bowl", mirror)
    _bowl(sc, "bowl", (0.44, 0.12), "red")
    _fruit(sc, "orange", "orange", (0.30, -0.10), "orange")
    _cube(sc, "cube", (0.28, 0.14), "blue")
    _long(sc, "banana", "banana", (0.46, -0.14), "yellow", 0.17, 0.035, material="organic")
    return sc


def around_bowl(mirror=False):
    """A bowl with a cube on each of its four sides."""
    sc = Scene("around_bowl", mirror)
    _bowl(sc, "bowl", (0.38, 0.0), "white")
    _cube(sc, "L", (0.38, 0.14), "red")
    _cube(sc, "R", (0.38, -0.14), "blue")
    _cube(sc, "F", (0.25, 0.0), "green")
    _cube(sc, "B", (0.51, 0.02), "yellow")
    _plate(sc, "plate", (0.26, 0.22), "white")
    return sc


def between_plates(mirror=False):
    sc = Scene("between_plates", mirror)
    _plate(sc, "plateL", (0.40, 0.20), "blue")
    _plate(sc, "plateR", (0.40, -0.20), "blue")
    _fruit(sc, "apple_mid", "apple", (0.40, 0.0), "red", 0.06)
    _fruit(sc, "apple_front", "apple", (0.26, 0.12), "red", 0.06)
    _bowl(sc, "bowl", (0.27, -0.12), "white")
    return sc


def green_plate(mirror=False):
    sc = Scene("green_plate", mirror)
    _plate(sc, "green", (0.36, 0.20), "green")
    _plate(sc, "yellow", (0.36, -0.20), "yellow")
    _fruit(sc, "apple", "apple", (0.27, 0.0), "red", 0.06)
    _fruit(sc, "strawberry", "strawberry", (0.46, 0.02), "red", 0.035)
    _long(sc, "banana", "banana", (0.50, -0.10), "yellow", 0.17, 0.035, material="organic",
          yaw=math.pi / 2)
    return sc


def big_block(mirror=False):
    """A 7 cm block (wider than the gripper) beside ordinary ones."""
    sc = Scene("big_block", mirror)
    _block(sc, "big", (0.32, 0.12), "red", 0.07)
    _block(sc, "small", (0.30, -0.10), "blue", 0.04)
    _bowl(sc, "bowl", (0.47, -0.05), "white")
    return sc


def vima_bases(mirror=False):
    sc = Scene("vima_bases", mirror)
    _vima_base(sc, "frame", "frame", (0.44, 0.12), "cyan")
    _vima_base(sc, "pallet", "pallet", (0.44, -0.14), "olive")
    _block(sc, "block", (0.28, 0.0), "yellow", VIMA_BLOCK, rgb=TABLEAU["yellow"])
    return sc


def only(sc: Scene, keys: list[str], pred) -> str:
    """The one key of ``keys`` for which ``pred`` holds (the layout guarantees it)."""
    hits = [k for k in keys if pred(k)]
    if len(hits) != 1:
        raise SystemExit(f"{sc.name}: {len(hits)} candidates, expected one: {hits}")
    return hits[0]


def nearest(sc: Scene, keys: list[str], ref: str, which: str = "min") -> str:
    k = unique_extreme(sc, keys, lambda k: sc.dist(k, ref), which, 0.03)
    if k is None:
        raise SystemExit(f"{sc.name}: no clear {which} distance to {ref}")
    return k


def between(sc: Scene, k: str, a: str, b: str) -> bool:
    """k lies between a and b: its projection on the segment in its middle 60 %, at most
    5 cm off the line."""
    pa, pb, pk = sc.xy(a), sc.xy(b), sc.xy(k)
    ab = pb - pa
    t = float((pk - pa) @ ab / (ab @ ab))
    off = abs(float(ab[0] * (pk - pa)[1] - ab[1] * (pk - pa)[0])) / float(np.hypot(*ab))
    return 0.2 <= t <= 0.8 and off <= 0.05


def ids(sc: Scene, *keys: str) -> list[str]:
    return [sc[k] for k in keys]


def one_edit(a: str, b: str) -> bool:
    """Whether b is a one-letter substitution, insertion or deletion of a."""
    if a == b or abs(len(a) - len(b)) > 1:
        return False
    if len(a) == len(b):
        return sum(x != y for x, y in zip(a, b)) == 1
    s, t = (a, b) if len(a) < len(b) else (b, a)
    return any(t[:i] + t[i + 1:] == s for i in range(len(t)))


# --------------------------------------------------------------------------- paraphrases


WRAPPERS = [lambda c: f"please {c}", lambda c: f"{c[0].upper()}{c[1:]}, please.",
            lambda c: f"could you {c}?", lambda c: f"can you {c} please",
            lambda c: f"I'd like you to {c}.", lambda c: f"I want you to {c}",
            lambda c: f"we need you to {c}.", lambda c: f"make sure to {c}",
            lambda c: f"go ahead and {c}", lambda c: f"{c[0].upper()}{c[1:]}!",
            lambda c: c.upper(), lambda c: f"Could you please {c}?"]


def language_families(C: Cases) -> None:
    A, Am = fruit_table(), fruit_table(True)
    B, Bm = two_plates(), two_plates(True)
    Cb, Cbm = bowls_banana(), bowls_banana(True)
    D, Dm = cube_stack(), cube_stack(True)
    E, Em = two_red_cubes(), two_red_cubes(True)
    F, Fm = veg_basket(), veg_basket(True)
    G = on_and_in()
    T3, T3m = three_bowls(), three_bowls(True)
    FB = front_back()
    CB, CBm = colour_blocks(), colour_blocks(True)
    GB = gray_bowls()
    SA, SAm = block_sizes(), block_sizes(True)
    SB, SBm = block_bar(), block_bar(True)
    TW, TWm = tower3(), tower3(True)
    R4, R4m = row4(), row4(True)
    C3, C3m = column3(), column3(True)
    FM, FMm = fruit_mix(), fruit_mix(True)
    DI, DIm = dishes(), dishes(True)
    SG, SGm = single_bowl(), single_bowl(True)
    AB, ABm = around_bowl(), around_bowl(True)
    BP, BPm = between_plates(), between_plates(True)
    GP = green_plate()
    SC, SCm = sort_colours(), sort_colours(True)
    SF = sort_fruit_cubes()
    D1c, D1cm, D1o = one_drawer("closed"), one_drawer("closed", True), one_drawer("open")
    D1om = one_drawer("open", True)
    OB, OBm = one_button(), one_button(True)
    TB2 = two_buttons()
    K, Km = kitchen(), kitchen(True)
    BR, BRm = breakfast(), breakfast(True)

    def left(sc, keys, rank=1):
        return sc.side(keys, "left", rank)

    def right(sc, keys, rank=1):
        return sc.side(keys, "right", rank)

    # ---- pick: more objects and scenes
    K_ = "pick"
    C.ops(K_, CB, "pick up the yellow block", [grasp(CB["yellow"])])
    C.ops(K_, SAm, "lift the small block", [grasp(SAm["small"])])
    C.ops(K_, FMm, "grasp the strawberry", [grasp(FMm["strawberry"])])
    C.ops(K_, DI, "pick up the green cup", [grasp(DI["cup"])])

    # ---- wrapper: politeness and framing around a base command never change its ops
    W = "wrapper"
    bases = [(A, "put the orange in the bowl", place(A, A["orange"], A["bowl"], "in")),
             (Bm, "put the apple on the left plate",
              place(Bm, Bm["apple"], left(Bm, ["plateL", "plateR"]), "on")),
             (D, "stack the red cube on the blue cube", place(D, D["red"], D["blue"], "on")),
             (D1cm, "open the drawer", open_drawer(D1cm["drawer"])),
             (OBm, "press the button", press(OBm["button"])),
             (F, "put the tomato in the basket", place(F, F["tomato"], F["basket"], "in")),
             (T3m, "put the banana in the middle bowl", place(T3m, T3m["banana"], T3m["b2"], "in")),
             (AB, "pick up the cube behind the bowl", [grasp(AB["B"])]),
             (CB, "put the yellow block in the gray bowl",
              put(CB, CB["yellow"], CB["graybowl"]))]
    for i, (sc, base, ops) in enumerate(bases):
        for j in range(4):
            w = WRAPPERS[(3 * i + j) % len(WRAPPERS)]
            C.ops(W, sc, w(base), ops, note=f"wraps: {base}")

    # ---- synonym: other verbs (and block for cube) for the same ops
    S = "synonym"
    C.ops(S, A, "set the orange on the plate", place(A, A["orange"], A["plate"], "on"))
    C.ops(S, Am, "deposit the banana in the bowl", place(Am, Am["banana"], Am["bowl"], "in"))
    C.ops(S, A, "relocate the cube to the plate", place(A, A["cube"], A["plate"], "in"))
    C.ops(S, Am, "position the apple inside the white bowl",
          place(Am, Am["apple"], Am["bowl"], "in"))
    C.ops(S, A, "bring the banana to the bowl", place(A, A["banana"], A["bowl"], "in"))
    C.ops(S, D, "stick the yellow cube on top of the green cube",
          place(D, D["yellow"], D["green"], "on"))
    C.ops(S, Dm, "lay the red cube on the plate", place(Dm, Dm["red"], Dm["plate"], "on"))
    C.ops(S, F, "get the cucumber into the basket", place(F, F["cucumber"], F["basket"], "in"))
    C.ops(S, Fm, "carry the mango over to the plate", place(Fm, Fm["mango"], Fm["plate"], "in"))
    C.ops(S, A, "grab the orange", [grasp(A["orange"])])
    C.ops(S, Am, "take the banana", [grasp(Am["banana"])])
    C.ops(S, D, "hold the green cube", [grasp(D["green"])])
    C.ops(S, F, "raise the tomato", [grasp(F["tomato"])])
    C.ops(S, OB, "hit the button", press(OB["button"]))
    C.ops(S, OBm, "tap the red button", press(OBm["button"]))
    C.ops(S, TB2, "push down the green button", press(TB2["green"]))
    C.ops(S, D1c, "pull out the drawer", open_drawer(D1c["drawer"]))
    C.ops(S, D1om, "push the drawer shut", close_drawer(D1om["drawer"]))
    C.ops(S, D1o, "push the drawer closed", close_drawer(D1o["drawer"]))
    C.ops(S, cups(), "dump the blue cup into the bowl", pour(cups()["blue"], cups()["bowl"]))
    C.ops(S, D, "put the red block on the blue block", place(D, D["red"], D["blue"], "on"),
          note="block = cube")
    C.ops(S, CB, "put the green cube in the red bowl", put(CB, CB["green"], CB["redbowl"]),
          note="cube = block")

    # ---- word_order: the object, destination and verb in other orders
    WO = "word_order"
    C.ops(WO, A, "into the bowl, put the orange", place(A, A["orange"], A["bowl"], "in"))
    C.ops(WO, Am, "the apple goes on the plate", place(Am, Am["apple"], Am["plate"], "on"))
    C.ops(WO, B, "on the left plate, put the strawberry",
          place(B, B["strawberry"], left(B, ["plateL", "plateR"]), "on"))
    C.ops(WO, Bm, "the carrot, put it on the right plate",
          place(Bm, Bm["carrot"], right(Bm, ["plateL", "plateR"]), "on"))
    C.ops(WO, F, "put in the basket the eggplant", place(F, F["eggplant"], F["basket"], "in"))
    C.ops(WO, D1o, "in the drawer put the yellow cube",
          place(D1o, D1o["cube"], D1o["drawer"], "in"))
    C.ops(WO, D, "onto the blue cube, stack the green cube",
          place(D, D["green"], D["blue"], "on"))
    C.ops(WO, Dm, "the red cube should go on top of the yellow cube",
          place(Dm, Dm["red"], Dm["yellow"], "on"))
    C.ops(WO, Cb, "next to the banana, put the grape", place(Cb, Cb["grape"], Cb["banana"], "near"))
    C.ops(WO, E, "the blue cube: put it in the basket", place(E, E["blue"], E["basket"], "in"))
    C.ops(WO, T3, "in the rightmost bowl, put the strawberry",
          place(T3, T3["strawberry"], right(T3, ["b1", "b2", "b3"]), "in"))
    C.ops(WO, CBm, "into the blue bowl with the red block", put(CBm, CBm["red"], CBm["bluebowl"]))
    C.ops(WO, Fm, "the pepper needs to be on the plate", place(Fm, Fm["pepper"], Fm["plate"], "on"))

    # ---- negation: exclusions ("except", "but", "other than", "not")
    NG = "negation"
    C.ops(NG, FM, "put all the fruit except the banana in the basket",
          each_to(FM, ids(FM, "apple1", "apple2", "orange", "strawberry"), FM["basket"]), True)
    C.ops(NG, FMm, "put everything but the banana in the basket",
          each_to(FMm, ids(FMm, "apple1", "apple2", "orange", "strawberry", "carrot", "cube"),
                  FMm["basket"]), True,
          note="everything = every object the robot can pick up, but the destination")
    C.ops(NG, CB, "put the blocks other than the red one in the gray bowl",
          each_to(CB, ids(CB, "blue", "green", "yellow"), CB["graybowl"]), True)
    C.ops(NG, GP, "put the strawberry on the green plate, not the apple",
          place(GP, GP["strawberry"], GP["green"], "on"), note="an exclusion that changes nothing")
    C.ops(NG, CBm, "put all the blocks except the yellow one in the blue bowl",
          each_to(CBm, ids(CBm, "red", "blue", "green"), CBm["bluebowl"]), True)
    C.ops(NG, R4, "put every block but the green one on the plate",
          each_to(R4, ids(R4, "b1", "b2", "b3"), R4["plate"], "on"), True)
    C.ops(NG, A, "put the orange, not the apple, in the bowl",
          place(A, A["orange"], A["bowl"], "in"))
    C.ops(NG, Am, "put the apple in the bowl, not on the plate",
          place(Am, Am["apple"], Am["bowl"], "in"))
    C.ops(NG, F, "put all the vegetables except the tomato in the basket",
          each_to(F, ids(F, "eggplant", "pepper", "cucumber"), F["basket"]), True)
    C.ops(NG, Fm, "put all the fruit other than the mango on the plate",
          each_to(Fm, ids(Fm, "tomato", "cucumber"), Fm["plate"], "on"), True,
          note="the tomato and the cucumber are the other fruit (WordNet's definitions)")
    C.ops(NG, SB, "stack all the blocks except the pink one",
          stack_ops(SB, ["bar", "red", "blue"]))
    C.ops(NG, FMm, "put all the fruit except the apples in the bowl",
          each_to(FMm, ids(FMm, "orange", "banana", "strawberry"), FMm["bowl"]), True)
    C.ops(NG, T3, "put the banana in any bowl except the middle one",
          [grasp(T3["banana"]), any_of(rel_op(T3, T3["b1"]), ids(T3, "b1", "b3"))])
    C.ops(NG, CB, "put everything except the blue block in the red bowl",
          each_to(CB, ids(CB, "red", "green", "yellow"), CB["redbowl"]), True)
    C.refuse(NG, A, "don't put the apple in the bowl", note="asks for nothing to be done")
    C.refuse(NG, Am, "do not move anything", note="asks for nothing to be done")

    # ---- quantifier: all / every / each / plurals / both / the two, three
    Q = "quantifier"
    C.ops(Q, FM, "put all the apples in the bowl",
          each_to(FM, ids(FM, "apple1", "apple2"), FM["bowl"]), True)
    C.ops(Q, FMm, "put both apples in the basket",
          each_to(FMm, ids(FMm, "apple1", "apple2"), FMm["basket"]), True)
    C.ops(Q, CB, "put every block in the gray bowl",
          each_to(CB, ids(CB, "red", "blue", "green", "yellow"), CB["graybowl"]), True)
    C.ops(Q, CBm, "put each block into the red bowl",
          each_to(CBm, ids(CBm, "red", "blue", "green", "yellow"), CBm["redbowl"]), True)
    C.ops(Q, R4, "put the red blocks on the plate", each_to(R4, ids(R4, "b1", "b3"), R4["plate"],
                                                             "on"), True)
    C.ops(Q, R4m, "put both red blocks in the bowl", each_to(R4m, ids(R4m, "b1", "b3"),
                                                             R4m["bowl"]), True)
    C.ops(Q, E, "put the two red cubes in the basket",
          each_to(E, ids(E, "redL", "redR"), E["basket"]), True)
    C.ops(Q, Em, "put all the cubes in the green bowl",
          each_to(Em, ids(Em, "redL", "redR", "blue"), Em["bowl"]), True)
    C.ops(Q, SC, "put the blue cubes in the red bowl",
          each_to(SC, ids(SC, "b1", "b2"), SC["redbowl"]), True)
    C.ops(Q, D, "put all four cubes on the plate",
          each_to(D, ids(D, "red", "blue", "green", "yellow"), D["plate"], "on"), True)
    C.refuse(Q, Dm, "put the three cubes on the plate", note="there are four cubes")
    C.ops(Q, F, "put both green vegetables on the plate",
          each_to(F, ids(F, "pepper", "cucumber"), F["plate"], "on"), True)
    C.refuse(Q, FM, "put both red fruits in the bowl",
             note="three red fruit: two apples and a strawberry")
    C.ops(Q, CBm, "put all of the blocks in the blue bowl",
          each_to(CBm, ids(CBm, "red", "blue", "green", "yellow"), CBm["bluebowl"]), True)
    C.ops(Q, SA, "put every block on the plate",
          each_to(SA, ids(SA, "big", "mid", "small"), SA["plate"], "on"), True)
    C.refuse(Q, E, "put both cubes in the basket", note="there are three cubes")
    C.ops(Q, AB, "put all the cubes on the plate",
          each_to(AB, ids(AB, "L", "R", "F", "B"), AB["plate"], "on"), True)
    C.ops(Q, SF, "put each apple in the bowl", each_to(SF, ids(SF, "a1", "a2"), SF["bowl"]), True)
    C.refuse(Q, CB, "put the three blocks in the gray bowl", note="there are four blocks")
    C.ops(Q, B, "put the apple and the strawberry on the right plate",
          each_to(B, ids(B, "apple", "strawberry"), right(B, ["plateL", "plateR"]), "on"), True)

    # ---- indefinite: a / an / any / one of: any candidate is right
    IN = "indefinite"
    C.ops(IN, Cb, "put the orange in a bowl",
          [grasp(Cb["orange"]), any_of(rel_op(Cb, Cb["bowlA"]), ids(Cb, "bowlA", "bowlB"))])
    C.ops(IN, Cbm, "put the grape in one of the blue bowls",
          [grasp(Cbm["grape"]), any_of(rel_op(Cbm, Cbm["bowlA"]), ids(Cbm, "bowlA", "bowlB"))])
    C.ops(IN, T3, "put the red cube in a green bowl",
          [grasp(T3["cube"]), any_of(rel_op(T3, T3["b1"]), ids(T3, "b1", "b2", "b3"))])
    C.ops(IN, T3m, "put the strawberry in any bowl",
          [grasp(T3m["strawberry"]), any_of(rel_op(T3m, T3m["b1"]), ids(T3m, "b1", "b2", "b3"))])
    C.ops(IN, E, "put a red cube in the bowl",
          [any_of(grasp(E["redL"]), ids(E, "redL", "redR")), rel_op(E, E["bowl"])])
    C.ops(IN, Em, "pick up a red cube", [any_of(grasp(Em["redL"]), ids(Em, "redL", "redR"))])
    C.ops(IN, R4, "put a red block on the plate",
          [any_of(grasp(R4["b1"]), ids(R4, "b1", "b3")), rel_op(R4, R4["plate"], "on")])
    C.ops(IN, FM, "put an apple in the bowl",
          [any_of(grasp(FM["apple1"]), ids(FM, "apple1", "apple2")), rel_op(FM, FM["bowl"])])
    C.ops(IN, FMm, "put one of the apples in the basket",
          [any_of(grasp(FMm["apple1"]), ids(FMm, "apple1", "apple2")),
           rel_op(FMm, FMm["basket"])])
    C.ops(IN, SF, "put a cube in the basket",
          [any_of(grasp(SF["c1"]), ids(SF, "c1", "c2")), rel_op(SF, SF["basket"])])
    C.ops(IN, SCm, "put a blue cube in the blue bowl",
          [any_of(grasp(SCm["b1"]), ids(SCm, "b1", "b2")), rel_op(SCm, SCm["bluebowl"])])
    C.ops(IN, GB, "put the green blocks in a gray bowl",
          [o for k in ("g1", "g2") for o in
           (grasp(GB[k]), any_of(rel_op(GB, GB["w1"]), ids(GB, "w1", "w2"), same="bowl"))],
          True, note="one gray bowl for both blocks")
    C.ops(IN, GB, "put a green block in a gray bowl",
          [any_of(grasp(GB["g1"]), ids(GB, "g1", "g2")),
           any_of(rel_op(GB, GB["w1"]), ids(GB, "w1", "w2"))])
    C.ops(IN, B, "put the apple on a plate",
          [grasp(B["apple"]), any_of(rel_op(B, B["plateL"], "on"), ids(B, "plateL", "plateR"))])
    C.ops(IN, TB2, "press a button",
          [any_of(press(TB2["red"])[0], ids(TB2, "red", "green"))] + press(TB2["red"])[1:])
    C.ops(IN, two_drawers(), "open a drawer",
          [any_of(grasp(two_drawers()["dL"]), ids(two_drawers(), "dL", "dR"))]
          + open_drawer(two_drawers()["dL"])[1:])
    C.ops(IN, CB, "put a block in a bowl",
          [any_of(grasp(CB["red"]), ids(CB, "red", "blue", "green", "yellow")),
           any_of(rel_op(CB, CB["redbowl"]), ids(CB, "redbowl", "bluebowl", "graybowl"))])

    # ---- ordinal: counted from a side, nearest / farthest, sizes
    O = "ordinal"
    row = ["b1", "b2", "b3", "b4"]
    C.ops(O, R4, "put the second block from the left in the bowl",
          put(R4, left(R4, row, 2), R4["bowl"]))
    C.ops(O, R4m, "put the third block from the left on the plate",
          put(R4m, left(R4m, row, 3), R4m["plate"], "on"))
    C.ops(O, R4, "pick up the first block from the right", [grasp(right(R4, row, 1))])
    C.ops(O, R4m, "put the last block on the right in the bowl",
          put(R4m, right(R4m, row, 1), R4m["bowl"]), note="the last on the right = rightmost")
    col = ["near", "mid", "far"]
    by_x = sorted(col, key=lambda k: -C3.x(k))
    C.ops(O, C3, "put the first cube from the top in the bowl", put(C3, C3[by_x[0]], C3["bowl"]),
          note="top = far from the robot")
    C.ops(O, C3m, "move the second cube from the front to the plate",
          put(C3m, C3m[sorted(col, key=lambda k: C3m.x(k))[1]], C3m["plate"], "to"))
    C.ops(O, C3, "pick up the cube nearest to you",
          [grasp(C3[min(col, key=C3.reach)])], note="you = the robot")
    C.ops(O, C3m, "put the farthest cube on the plate",
          put(C3m, C3m[max(col, key=C3m.reach)], C3m["plate"], "on"))
    C.ops(O, SA, "put the biggest block on the plate", put(SA, SA["big"], SA["plate"], "on"))
    C.ops(O, SAm, "put the smallest block on the plate", put(SAm, SAm["small"], SAm["plate"], "on"))
    C.ops(O, SA, "stack the small block on the big one", place(SA, SA["small"], SA["big"], "on"))
    C.ops(O, SB, "pick up the longest block", [grasp(SB["bar"])])
    C.ops(O, T3, "put the banana in the third bowl from the left",
          place(T3, T3["banana"], left(T3, ["b1", "b2", "b3"], 3), "in"))
    C.ops(O, T3m, "put the cube in the first bowl from the right",
          place(T3m, T3m["cube"], right(T3m, ["b1", "b2", "b3"], 1), "in"))
    C.ops(O, B, "put the carrot on the second plate from the left",
          place(B, B["carrot"], left(B, ["plateL", "plateR"], 2), "on"))
    C.ops(O, R4, "put the second red block from the left on the plate",
          put(R4, left(R4, ["b1", "b3"], 2), R4["plate"], "on"))

    # ---- spatial_ref: objects picked out by where they are
    SR = "spatial_ref"
    cubes = ["L", "R", "F", "B"]

    def side_of(sc, d):
        return only(sc, cubes, lambda k: in_direction(sc, k, "bowl", d))
    C.ops(SR, AB, "put the cube to the left of the bowl on the plate",
          place(AB, AB[side_of(AB, "left")], AB["plate"], "on"))
    C.ops(SR, ABm, "pick up the cube on the left of the bowl", [grasp(ABm[side_of(ABm, "left")])])
    C.ops(SR, AB, "put the cube behind the bowl into the bowl",
          put(AB, AB[side_of(AB, "behind")], AB["bowl"]))
    C.ops(SR, ABm, "put the cube in front of the bowl on the plate",
          place(ABm, ABm[side_of(ABm, "front")], ABm["plate"], "on"))
    C.ops(SR, AB, "move the cube right of the bowl next to the plate",
          place(AB, AB[side_of(AB, "right")], AB["plate"], "near"))
    for sc in (BP, BPm):
        mid = only(sc, ["apple_mid", "apple_front"], lambda k: between(sc, k, "plateL", "plateR"))
        cmd = ("put the apple between the plates in the bowl" if not sc.mirror
               else "put the apple between the two plates on the left plate")
        dest = sc["bowl"] if not sc.mirror else left(sc, ["plateL", "plateR"])
        C.ops(SR, sc, cmd, put(sc, sc[mid], dest, "in" if not sc.mirror else "on"))
    C.ops(SR, Cb, "put the grape in the bowl closest to the banana",
          put(Cb, Cb["grape"], Cb[nearest(Cb, ["bowlA", "bowlB"], "banana")]))
    C.ops(SR, D, "put the cube closest to the plate on the red cube",
          place(D, D[nearest(D, ["blue", "green", "yellow"], "plate")], D["red"], "on"))
    C.ops(SR, Dm, "put the cube farthest from the plate on the plate",
          place(Dm, Dm[nearest(Dm, ["red", "blue", "green", "yellow"], "plate", "max")],
                Dm["plate"], "on"))
    C.ops(SR, G, "put the fruit in the bowl on the plate", place(G, G["orange"], G["plate"], "on"),
          note="the fruit in the bowl: the orange")
    C.ops(SR, TW, "pick up the block on top of the blue block", [grasp(TW["green"])])
    C.ops(SR, TW, "put the top block next to the yellow block",
          place(TW, TW["green"], TW["yellow"], "near"))
    C.ops(SR, TWm, "put the yellow block on the top block",
          place(TWm, TWm["yellow"], TWm["green"], "on"))
    C.ops(SR, CB, "put the block nearest to the gray bowl in the red bowl",
          put(CB, CB[nearest(CB, ["red", "blue", "green", "yellow"], "graybowl")], CB["redbowl"]))
    C.ops(SR, CBm, "put the block farthest from the red bowl in the blue bowl",
          put(CBm, CBm[nearest(CBm, ["red", "blue", "green", "yellow"], "redbowl", "max")],
              CBm["bluebowl"]))
    C.ops(SR, FB, "put the apple on the plate nearest to the robot",
          place(FB, FB["apple"], FB["front"], "on"))
    C.ops(SR, FB, "move the cube onto the far plate", place(FB, FB["cube"], FB["back"], "on"),
          note="far = farther from the robot")
    C.ops(SR, B, "put the cube on the plate on your right",
          place(B, B["cube"], right(B, ["plateL", "plateR"]), "on"), note="your = the robot's")
    C.ops(SR, Bm, "put the strawberry on the plate to your left",
          place(Bm, Bm["strawberry"], left(Bm, ["plateL", "plateR"]), "on"))

    # ---- spatial_dest: a side of an object, or a region of the table, as the destination
    SD = "spatial_dest"
    C.ops(SD, A, "put the orange to the left of the bowl",
          [grasp(A["orange"]), beside(A["bowl"], "left_of")])
    C.ops(SD, Am, "put the apple to the right of the banana",
          [grasp(Am["apple"]), beside(Am["banana"], "right_of")])
    C.ops(SD, A, "place the cube in front of the plate",
          [grasp(A["cube"]), beside(A["plate"], "in_front_of")], note="in front = nearer the robot")
    C.ops(SD, Am, "put the banana behind the bowl",
          [grasp(Am["banana"]), beside(Am["bowl"], "behind")])
    C.ops(SD, D, "put the red cube to the left of the green cube",
          [grasp(D["red"]), beside(D["green"], "left_of")])
    C.ops(SD, Dm, "move the yellow cube in front of the blue cube",
          [grasp(Dm["yellow"]), beside(Dm["blue"], "in_front_of")])
    C.ops(SD, F, "put the tomato behind the basket",
          [grasp(F["tomato"]), beside(F["basket"], "behind")])
    C.ops(SD, Cb, "put the grape on the right of the orange",
          [grasp(Cb["grape"]), beside(Cb["orange"], "right_of")])
    C.ops(SD, E, "place the blue cube left of the basket",
          [grasp(E["blue"]), beside(E["basket"], "left_of")])
    C.ops(SD, OB, "put the apple in front of the button",
          [grasp(OB["apple"]), beside(OB["button"], "in_front_of")])
    C.ops(SD, FB, "put the apple behind the back plate",
          [grasp(FB["apple"]), beside(FB["back"], "behind")])
    C.ops(SD, BR, "put the bread to the right of the plate",
          [grasp(BR["bread"]), beside(BR["plate"], "right_of")])
    for sc, cmd, x, reg in (
            (A, "put the cube in the top right corner", "cube", "top_right"),
            (Am, "put the apple in the bottom left corner", "apple", "bottom_left"),
            (D, "move the green cube to the middle of the table", "green", "center"),
            (Dm, "put the blue cube on the left side of the table", "blue", "middle_left"),
            (F, "put the mango on the right side", "mango", "middle_right"),
            (B, "put the strawberry in the top left corner", "strawberry", "top_left"),
            (Cb, "place the orange at the bottom right corner", "orange", "bottom_right"),
            (E, "put the blue cube in the centre of the table", "blue", "center"),
            (CB, "put the red block in the far left corner", "red", "top_left"),
            (CBm, "put the green block in the near right corner", "green", "bottom_right"),
            (SA, "move the small block to the top side of the table", "small", "top_center"),
            (R4, "put the green block on the bottom side", "b4", "bottom_center")):
        C.ops(SD, sc, cmd, [grasp(sc[x]), to_region(reg)], note=f"region {reg}")

    # ---- coreference: it, them, one, there, the same, the other, back
    CO = "coreference"
    C.ops(CO, A, "take the cube and drop it in the bowl", place(A, A["cube"], A["bowl"], "in"))
    C.ops(CO, R4, "grab the red blocks and put them in the bowl",
          each_to(R4, ids(R4, "b1", "b3"), R4["bowl"]), True)
    C.ops(CO, T3, "put the cube in the left bowl, then put the strawberry in the same bowl",
          place(T3, T3["cube"], left(T3, ["b1", "b2", "b3"]), "in")
          + place(T3, T3["strawberry"], left(T3, ["b1", "b2", "b3"]), "in"))
    C.ops(CO, T3m, "put the banana in the right bowl and then put the cube there too",
          place(T3m, T3m["banana"], right(T3m, ["b1", "b2", "b3"]), "in")
          + place(T3m, T3m["cube"], right(T3m, ["b1", "b2", "b3"]), "in"))
    C.ops(CO, D1c, "open the drawer, put the apple in it, then close it",
          open_drawer(D1c["drawer"]) + place(D1c, D1c["apple"], D1c["drawer"], "in")
          + close_drawer(D1c["drawer"]))
    C.ops(CO, D1cm, "open the drawer and put the cube inside it",
          open_drawer(D1cm["drawer"]) + place(D1cm, D1cm["cube"], D1cm["drawer"], "in"))
    C.ops(CO, G, "move the orange to the plate, then put it back",
          put(G, G["orange"], G["plate"], "to") + put(G, G["orange"], G["bowl"]),
          note="back = into the bowl it was in (put-back only where the origin is a node)")
    C.ops(CO, E, "put the left red cube in the bowl and the right one in the basket",
          place(E, left(E, ["redL", "redR"]), E["bowl"], "in")
          + place(E, right(E, ["redL", "redR"]), E["basket"], "in"))
    C.ops(CO, D, "stack the red cube on the blue one", place(D, D["red"], D["blue"], "on"))
    C.ops(CO, Dm, "pick up the yellow cube and put it on the green one",
          place(Dm, Dm["yellow"], Dm["green"], "on"))
    C.ops(CO, cups(), "lift the red cup and pour it into the bowl",
          pour(cups()["red"], cups()["bowl"]))
    C.ops(CO, SF, "pick up the cubes one by one and put them in the basket",
          each_to(SF, ids(SF, "c1", "c2"), SF["basket"]), True)
    C.ops(CO, Cb, "put the orange in the bowl next to the banana, then put the grape in it too",
          put(Cb, Cb["orange"], Cb["bowlA"]) + put(Cb, Cb["grape"], Cb["bowlA"]),
          note="it = the bowl (the orange holds nothing)")
    C.ops(CO, CB, "find the yellow block and put it in the blue bowl",
          put(CB, CB["yellow"], CB["bluebowl"]))
    C.ops(CO, B, "put the cube on the left plate and the apple on the other one",
          place(B, B["cube"], left(B, ["plateL", "plateR"]), "on")
          + place(B, B["apple"], right(B, ["plateL", "plateR"]), "on"))
    C.ops(CO, TB2, "press the red button, then press it again",
          press(TB2["red"]) + press(TB2["red"]))
    C.ops(CO, Bm, "pick up the strawberry and set it down on the plate closest to it",
          place(Bm, Bm["strawberry"], Bm[nearest(Bm, ["plateL", "plateR"], "strawberry")], "on"),
          note="it = the strawberry, also as the reference")

    # ---- sequence: more connectives, verbs left out, before / after
    SQ = "sequence"
    C.ops(SQ, A, "first put the apple on the plate, then put the banana in the bowl",
          place(A, A["apple"], A["plate"], "on") + place(A, A["banana"], A["bowl"], "in"))
    C.ops(SQ, Am, "put the cube in the bowl, after that put the orange on the plate",
          place(Am, Am["cube"], Am["bowl"], "in") + place(Am, Am["orange"], Am["plate"], "on"))
    C.ops(SQ, D, "put the red cube on the plate, and finally put the blue cube on the red cube",
          place(D, D["red"], D["plate"], "on") + place(D, D["blue"], D["red"], "on"))
    C.ops(SQ, F, "put the tomato in the basket; then the mango in the basket; finally the "
                 "eggplant on the plate",
          place(F, F["tomato"], F["basket"], "in") + place(F, F["mango"], F["basket"], "in")
          + place(F, F["eggplant"], F["plate"], "on"), note="verbs left out")
    C.ops(SQ, OB, "after putting the apple in the bowl, press the button",
          place(OB, OB["apple"], OB["bowl"], "in") + press(OB["button"]))
    C.ops(SQ, K, "before you press the button, put the orange in the basket",
          place(K, K["orange"], K["basket"], "in") + press(K["button"]),
          note="'before' puts the second clause first")
    C.ops(SQ, TB2, "press the green button first and the red button second",
          press(TB2["green"]) + press(TB2["red"]))
    C.ops(SQ, Cb, "1. put the grape in the left bowl 2. put the orange in the right bowl",
          place(Cb, Cb["grape"], left(Cb, ["bowlA", "bowlB"]), "in")
          + place(Cb, Cb["orange"], right(Cb, ["bowlA", "bowlB"]), "in"))
    C.ops(SQ, E, "put the blue cube in the bowl. Next, put the left red cube in the basket.",
          place(E, E["blue"], E["bowl"], "in")
          + place(E, left(E, ["redL", "redR"]), E["basket"], "in"))
    C.ops(SQ, Km, "open the drawer, put the cube in the drawer and then close the drawer",
          open_drawer(Km["drawer"]) + place(Km, Km["cube"], Km["drawer"], "in")
          + close_drawer(Km["drawer"]))
    C.ops(SQ, BR, "put the apple in the bowl, then the banana, then the orange",
          place(BR, BR["apple"], BR["bowl"], "in") + place(BR, BR["banana"], BR["bowl"], "in")
          + place(BR, BR["orange"], BR["bowl"], "in"), note="the destination left out")
    C.ops(SQ, D1o, "close the drawer after you put the cube in it",
          place(D1o, D1o["cube"], D1o["drawer"], "in") + close_drawer(D1o["drawer"]),
          note="'after' puts the second clause first; it = the drawer")

    # ---- typo: one letter substituted, dropped or added; the ops of the intended words
    TY = "typo"
    typos = [(A, "put the orange in the bowl", "orange", "orangr",
              place(A, A["orange"], A["bowl"], "in")),
             (Am, "put the apple in the bowl", "bowl", "bwl",
              place(Am, Am["apple"], Am["bowl"], "in")),
             (A, "put the banana on the plate", "put", "pyt",
              place(A, A["banana"], A["plate"], "on")),
             (Am, "put the banana in the bowl", "banana", "banaana",
              place(Am, Am["banana"], Am["bowl"], "in")),
             (A, "place the cube on the plate", "plate", "plste",
              place(A, A["cube"], A["plate"], "on")),
             (D, "stack the red cube on the blue cube", "blue", "blye",
              place(D, D["red"], D["blue"], "on")),
             (B, "put the strawberry on the left plate", "strawberry", "strawbery",
              place(B, B["strawberry"], left(B, ["plateL", "plateR"]), "on")),
             (D1c, "open the drawer", "drawer", "drawr", open_drawer(D1c["drawer"])),
             (OBm, "press the button", "button", "buttin", press(OBm["button"])),
             (F, "put the eggplant in the basket", "basket", "baskett",
              place(F, F["eggplant"], F["basket"], "in")),
             (Fm, "pick up the cucumber", "cucumber", "cucumbr", [grasp(Fm["cucumber"])]),
             (Cb, "put the grape in the bowl next to the banana", "next", "nect",
              place(Cb, Cb["grape"], Cb["bowlA"], "in")),
             (Fm, "put the tomato in the basket", "basket", "basker",
              place(Fm, Fm["tomato"], Fm["basket"], "in")),
             (cups(), "pour the red cup into the bowl", "bowl", "bowk",
              pour(cups()["red"], cups()["bowl"])),
             (T3, "put the red cube in the middle bowl", "middle", "midle",
              place(T3, T3["cube"], T3["b2"], "in")),
             (D, "grab the green cube", "cube", "cuve", [grasp(D["green"])]),
             (CB, "put the yellow block in the blue bowl", "yellow", "yelow",
              put(CB, CB["yellow"], CB["bluebowl"]))]
    for sc, cmd, word, typo, ops in typos:
        assert one_edit(word, typo) and word in cmd.split(), (word, typo)
        words = cmd.split()
        words[words.index(word)] = typo
        C.ops(TY, sc, " ".join(words), ops, note=f"{typo} = {word}")

    # ---- correspondence: each block into the bowl of its colour
    CR = "correspondence"
    C.ops(CR, CB, "put the blocks in the bowls with matching colours",
          matching_ops(CB, ["red", "blue", "green", "yellow"], ["redbowl", "bluebowl", "graybowl"]),
          True, note="only the red and blue blocks have a bowl of their colour")
    C.ops(CR, CBm, "put each block in the bowl of the same colour",
          matching_ops(CBm, ["red", "blue", "green", "yellow"],
                       ["redbowl", "bluebowl", "graybowl"]), True)
    C.ops(CR, SC, "put every cube into the bowl that matches its colour",
          matching_ops(SC, ["r1", "r2", "b1", "b2"], ["redbowl", "bluebowl"]), True)
    C.ops(CR, SCm, "match the cubes to the bowls by colour",
          matching_ops(SCm, ["r1", "r2", "b1", "b2"], ["redbowl", "bluebowl"]), True)
    phrasings = ["place each block in the same-coloured bowl",
                 "put the blocks into the bowls of their own colour",
                 "put each block in the bowl that has the same color",
                 "sort the blocks into the bowls with the same colours",
                 "put every block in a bowl of its colour",
                 "drop each block into the bowl matching its color",
                 "put the blocks in the bowls that match their colors"]
    for i, cmd in enumerate(phrasings):
        rng = np.random.default_rng(1001 + i)
        palette = CLIPORT_COLORS if i % 2 else CAP_COLOURS
        while True:
            nb, nw = int(rng.integers(2, 5)), int(rng.integers(2, 5))
            bcols = [str(c) for c in rng.choice(palette, nb, replace=False)]
            wcols = [str(c) for c in rng.choice(palette, nw, replace=i == 6)]
            if len(set(bcols) & set(wcols)) >= 2 and (i != 6 or len(set(wcols)) < nw):
                break
        sc = Scene(f"matching_{i + 1:02d}")
        wxy = _scatter(rng, [0.06] * nw, WORKSPACE, 0.02)
        bxy = _scatter(rng, [(0.04, 0.04)] * nb, WORKSPACE, 0.02,
                       taken=[(xy, 0.06) for xy in wxy])
        bowls = [f"w{j}" for j in range(nw)]
        blocks = [f"b{j}" for j in range(nb)]
        for k, c, xy in zip(bowls, wcols, wxy):
            _bowl(sc, k, xy, c, 0.12, 0.04, rgb=TABLEAU[c])
        for k, c, xy in zip(blocks, bcols, bxy):
            _block(sc, k, xy, c, rgb=TABLEAU[c])
        C.ops(CR, sc, cmd, matching_ops(sc, blocks, bowls), True,
              note=f"{len(set(bcols) & set(wcols))} of {nb} blocks have a bowl of their colour")

    # ---- stack: the widest block is the base, then by width; unstack: top first
    ST = "stack"
    C.ops(ST, SA, "stack all the blocks", stack_ops(SA, ["big", "mid", "small"]))
    C.ops(ST, SAm, "stack the blocks", stack_ops(SAm, ["big", "mid", "small"]))
    C.ops(ST, SB, "stack all the blocks", stack_ops(SB, ["bar", "red", "blue", "pink"]),
          note="the bar is widest; the red and blue cubes tie: the nearer first")
    C.ops(ST, SBm, "build a tower out of all the blocks",
          stack_ops(SBm, ["bar", "red", "blue", "pink"]))
    C.ops(ST, D, "stack all the cubes", stack_ops(D, ["red", "blue", "green", "yellow"]),
          note="equal cubes; red and blue are as near: the one with larger y first")
    C.ops(ST, Dm, "stack the cubes", stack_ops(Dm, ["red", "blue", "green", "yellow"]),
          note="mirrored: the blue cube is the base now")
    C.ops(ST, CB, "put the blocks on top of each other",
          stack_ops(CB, ["red", "blue", "green", "yellow"]))
    C.ops(ST, R4, "make a tower with the blocks", stack_ops(R4, row))
    C.ops(ST, SA, "stack the small block on the medium block",
          place(SA, SA["small"], SA["mid"], "on"))
    C.ops(ST, SB, "stack the red, blue and pink blocks", stack_ops(SB, ["red", "blue", "pink"]))
    C.ops(ST, SAm, "stack the three blocks", stack_ops(SAm, ["big", "mid", "small"]))
    C.ops(ST, TW, "unstack the blocks", unstack_ops(TW, ["red", "blue", "green"]))
    C.ops(ST, TWm, "take the tower apart", unstack_ops(TWm, ["red", "blue", "green"]))
    C.ops(ST, tower2(), "unstack the blocks", unstack_ops(tower2(), ["red", "cyan"]))
    C.ops(ST, tower2(True), "unstack the tower", unstack_ops(tower2(True), ["red", "cyan"]))
    C.ops(ST, C3, "stack the cubes on top of each other", stack_ops(C3, col))

    # ---- category: fruit, vegetable, block, container, dish above the categories
    CA = "category"
    C.ops(CA, FM, "put all the fruit in the basket",
          each_to(FM, ids(FM, "apple1", "apple2", "orange", "banana", "strawberry"),
                  FM["basket"]), True, note="the carrot is a vegetable")
    C.ops(CA, F, "put all the vegetables in the basket",
          each_to(F, ids(F, "tomato", "eggplant", "pepper", "cucumber"), F["basket"]), True,
          note="a tomato is a fruit and a vegetable")
    C.ops(CA, Fm, "put all the fruit on the plate",
          each_to(Fm, ids(Fm, "tomato", "mango", "cucumber"), Fm["plate"], "on"), True,
          note="WordNet defines the tomato and the cucumber as fruit eaten as vegetables")
    C.refuse(CA, A, "put the fruit in the bowl", note="three fruit: ambiguous")
    C.ops(CA, SG, "put the yellow fruit in the bowl", put(SG, SG["banana"], SG["bowl"]))
    C.refuse(CA, DI, "put the apple in the dish", note="a plate and a bowl are dishes")
    C.ops(CA, SG, "put the orange in the dish", put(SG, SG["orange"], SG["bowl"]))
    C.ops(CA, SGm, "put the cube in the container", put(SGm, SGm["cube"], SGm["bowl"]))
    C.refuse(CA, DIm, "put the orange in the container", note="a plate and a bowl")
    C.ops(CA, BR, "put every fruit in the bowl",
          each_to(BR, ids(BR, "apple", "banana", "orange"), BR["bowl"]), True,
          note="the bread is not fruit")
    C.ops(CA, F, "put the red fruit on the plate", put(F, F["tomato"], F["plate"], "on"))
    C.refuse(CA, FM, "put the red fruit in the bowl", note="two apples and a strawberry")
    C.ops(CA, B, "put the vegetable on the left plate",
          place(B, B["carrot"], left(B, ["plateL", "plateR"]), "on"))
    C.ops(CA, Bm, "put all the fruit on the right plate",
          each_to(Bm, ids(Bm, "apple", "strawberry"), right(Bm, ["plateL", "plateR"]), "on"), True)
    C.ops(CA, BRm, "put the yellow fruit on the plate", put(BRm, BRm["banana"], BRm["plate"], "on"))
    C.ops(CA, D, "put the yellow cube in the dish", put(D, D["yellow"], D["plate"]))
    C.ops(CA, G, "put the fruit on the plate in the bowl", put(G, G["apple_on"], G["bowl"]))

    # ---- refusals: words the robot cannot perceive or act on, named
    U = "refuse_unknown_word"
    for sc, cmd, word in ((CB, "put the striped block in the red bowl", "striped"),
                          (A, "put the heavy cube in the bowl", "heavy"),
                          (D, "put the block behind the moon on the plate", "moon"),
                          (Am, "put the shiny apple on the plate", "shiny"),
                          (F, "put the soft tomato in the basket", "soft"),
                          (Cb, "put the orange in the dirty bowl", "dirty"),
                          (one_cup(), "pour the hot cup into the bowl", "hot"),
                          (E, "put the polka-dot cube in the basket", "polka dot"),
                          (B, "put the old strawberry on the left plate", "old"),
                          (T3, "put the cube in the lucky bowl", "lucky"),
                          (TB2, "press the broken button", "broken"),
                          (SA, "put the expensive block on the plate", "expensive")):
        if word == "moon":   # a noun: an object that is not there
            C.refuse(U, sc, cmd, [word], note="'moon' is not on the table")
        else:
            C.refuse(U, sc, cmd, names=[word], note=f"'{word}' is not perceivable: never dropped")
    for sc, cmd in ((FM, "juggle the apples"), (A, "paint the cube red"), (Am, "peel the banana"),
                    (B, "wash the left plate"), (FMm, "throw the orange into the basket"),
                    (A, "squeeze the orange into the bowl")):
        C.refuse(U, sc, cmd, note="a verb no tool does")

    M = "refuse_missing"
    C.refuse(M, CB, "put the purple block in the red bowl", ["purple block"])
    C.refuse(M, CBm, "put the red block in the white bowl", ["white bowl"])
    C.refuse(M, FM, "put the lemon in the basket", ["lemon"])
    C.refuse(M, DI, "put the apple next to the fork", ["fork"])
    C.refuse(M, SA, "put the small block in the box", ["box"])
    C.refuse(M, AB, "put the red cube in the drawer", ["drawer"])
    C.refuse(M, R4, "put the pink block on the plate", ["pink block"])
    C.refuse(M, OBm, "press the yellow button", ["yellow button"])

    AM = "refuse_ambiguous"
    C.refuse(AM, R4, "put the red block in the bowl")
    C.refuse(AM, CB, "put the block in the blue bowl")
    C.refuse(AM, FM, "put the apple in the bowl")
    C.refuse(AM, T3m, "put the cube in the bowl")
    C.refuse(AM, calvin_desk("calvin_two_blocks_01", 991, ("red", "blue"), drawer="open"),
             "put the block in the drawer", note="two blocks on the desk")
    C.refuse(AM, AB, "pick up the cube")
    C.refuse(AM, A, "put it in the bowl", note="'it' has nothing to refer to")
    C.refuse(AM, R4m, "put them on the plate", note="'them' has nothing to refer to")
    C.refuse(AM, GB, "put the green block in the gray bowl", note="two of each")

    TB = "refuse_too_big"
    pk = Scene("packing_box_only")
    _brown_box(pk, "box", (0.36, 0.0), 0.20, 0.15, rgb=TABLEAU["brown"])
    _block(pk, "red", (0.30, 0.18), "red", 0.045, rgb=TABLEAU["red"])
    C.refuse(TB, pk, "pick up the brown box")
    C.refuse(TB, CB, "put the gray bowl in the red bowl")
    VB = vima_bases()
    C.refuse(TB, VB, "lift the cyan frame")
    C.refuse(TB, VB, "move the pallet next to the block")
    C.refuse(TB, big_block(), "put the big red block in the bowl", note="7 cm across")
    C.refuse(TB, big_block(True), "pick up the red block", note="7 cm across")
    C.refuse(TB, FM, "put the basket on the bowl")
    C.refuse(TB, Cb, "stack the bowls")

    NS = "refuse_nonsense"
    C.refuse(NS, A, "hello")
    C.refuse(NS, Am, "thank you!")
    C.refuse(NS, D, "???")
    C.refuse(NS, FM, "put the strawberry", note="no destination")
    C.refuse(NS, CB, "put in the bowl", note="no object")
    C.refuse(NS, SG, "put the bowl in the bowl", note="into itself")
    C.refuse(NS, Dm, "stack the red cube on the red cube", note="on itself")
    C.refuse(NS, E, "and then")


def write(cases: "Cases", out: Path) -> None:
    """One JSON line per case into ``out``, and the count per family on stdout."""
    with out.open("w", encoding="utf-8") as f:
        for row in cases.rows:
            f.write(json.dumps(row, separators=(",", ":")) + "\n")
    by_family = Counter(r["family"] for r in cases.rows)
    print(f"wrote {len(cases.rows)} cases to {out}")
    for fam, n in sorted(by_family.items()):
        print(f"  {fam:20s} {n}")


def main() -> int:
    write(build(), OUT)
    return 0


if __name__ == "__main__":
    sys.exit(main())
