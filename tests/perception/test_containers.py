"""Containers of every size and shape on rendered scans: bowls of 10-25 cm are bowls and
never rings, rings stay rings, frames, pallets, trays, pans and boxes get their
category or at least the right role.

The scenes are ``container_layouts.py``'s (world objects built in the scene); the test
reads the simulator's ground truth to judge, the pipeline never does.
"""

from __future__ import annotations

import numpy as np
import pytest

import container_layouts as layouts
from unimanip.perception.lexicon import default_lexicon
from unimanip.sim.config import SimConfig
from unimanip.sim.perception_run import perceive_scene

SIZE = SimConfig(wrist_width=320, wrist_height=240)


def _labels(name: str, seed: int = 0) -> dict[str, object]:
    """Instance id -> the node nearest its true centre (within 5 cm, or a quarter of a
    big object's narrow side), or None; and the whole graph under key ``None``."""
    run = perceive_scene(layouts.load(name), seed=seed, config=SIZE)
    out: dict = {None: run.result.sosg}
    for iid in layouts.true_kinds(name):
        truth = run.truth[iid]
        limit = max(0.05, 0.25 * float(min(truth.extents_m[:2])))
        near = [(float(np.linalg.norm(n.position_m[:2] - truth.centre_m[:2])), n)
                for n in run.result.sosg.nodes()]
        near = [(d, n) for d, n in near if d < limit]
        out[iid] = min(near, key=lambda x: x[0])[1] if near else None
    return out


@pytest.mark.parametrize("name", ["bowls_10_12", "bowls_10_12_b", "bowls_16_20", "bowl_25"])
def test_bowls_of_10_to_25_cm_in_any_colour_are_bowls_never_rings(name):
    seen = _labels(name)
    assert not seen[None].nodes(category="ring"), [n.id for n in seen[None].nodes()]
    for iid, kind in layouts.true_kinds(name).items():
        node = seen[iid]
        assert node is not None, f"{iid} not found"
        assert node.category == "bowl", f"{iid} seen as a {node.category}"


@pytest.mark.xfail(strict=True, reason=(
    "the lexicon's bottle prior (standing: an open top; width up to 10 cm; grey and "
    "white typical) takes a white 12 x 3 cm bowl, which a standing bottle's height "
    "(at least its width) would rule out; see the report"))
def test_a_white_bowl_is_a_bowl():
    node = _labels("bowl_12_white")["bowl_12_white"]
    assert node is not None and node.category == "bowl", node and node.category


def test_a_ring_beside_a_bowl_of_its_look_is_a_ring_and_the_bowl_a_bowl():
    seen = _labels("ring_beside_bowl")
    assert seen["green_ring"] is not None and seen["green_ring"].category == "ring"
    assert seen["bowl_12_pink"] is not None and seen["bowl_12_pink"].category == "bowl"
    assert seen["red_cube"] is not None and seen["red_cube"].category == "cube"


@pytest.mark.parametrize("name, iid, category", [
    ("frame", "frame_16_purple", "frame"),
    ("vima_frame", "vima_blue_frame", "frame"),
    ("vima_frame", "vima_red_square", "frame"),
    ("pallet", "pallet_red", "pallet"),
    ("vima_pallet", "vima_olive_pallet", "pallet"),
])
def test_frames_and_pallets_get_their_category(name, iid, category):
    node = _labels(name)[iid]
    assert node is not None and node.category == category, node and node.category


@pytest.mark.parametrize("name, iid", [
    ("box", "box_brown"),               # an open brown box 21 x 15 x 5 cm
    ("vima_pallet", "vima_cyan_container"),
    ("tray", "tray_white"),
    ("vima_pan", "vima_purple_pan"),
])
def test_boxes_trays_and_pans_get_a_container_label(name, iid):
    """What a single top-down view cannot settle (a pan without its handle is a deep
    plate; a box and a basket of one colour and size differ in their weave) still gets
    a category things are put into."""
    node = _labels(name)[iid]
    assert node is not None, f"{iid} not found"
    assert "container" in default_lexicon().get(node.category).roles, node.category
