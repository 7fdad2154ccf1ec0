"""perception/parts.py: drawer handles and button caps from the layout of SOSG nodes."""

from __future__ import annotations

import numpy as np
import pytest

from unimanip.geometry import top_down
from unimanip.memory.sosg import SOSG, Physical, Role
from unimanip.perception.parts import (BUTTON_CAP, DRAWER_HANDLE, attach_parts, bar_like,
                                       drawer_state, opening_direction)
from unimanip.perception.types import ObjectGeometry
from layouts import pose_xyz_yaw


_pose = pose_xyz_yaw


def _add(g: SOSG, cat, xyz, ext, colour, role, shape="box", yaw=0.0):
    node, _ = g.upsert(cat, _pose(*xyz, yaw), ext, 1.0, "classic", role=role,
                       physical=Physical(colour=colour, shape=shape))
    return node


def _cabinet_scene(gap_m: float, yaw: float = 0.0):
    """A 26 cm wide cabinet whose front faces -x (turned by ``yaw`` about its centre),
    its drawer out by ``gap_m``, the 10 x 7 cm handle in front of the drawer front."""
    g = SOSG()
    R = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
    centre = np.array([0.55, 0.0])
    cab = _add(g, "cabinet", (*centre, 0.065), (0.20, 0.26, 0.13), "beige", Role.ARTICULATED,
               yaw=yaw)
    front = centre + R @ [-0.10, 0.0]
    handle_xy = front + R @ [-gap_m - 0.035, 0.0]
    handle = _add(g, "cube", (*handle_xy, 0.037), (0.07, 0.10, 0.074), "grey",
                  Role.MANIPULATABLE, yaw=yaw)
    return g, cab, handle, R


@pytest.mark.parametrize("gap, state", [(0.0, "closed"), (0.04, "ajar"), (0.12, "open")])
@pytest.mark.parametrize("yaw", [0.0, 0.5, -0.8])
def test_the_handle_in_front_becomes_the_cabinets_part_with_its_state(gap, state, yaw):
    g, cab, handle, R = _cabinet_scene(gap, yaw)
    owner = attach_parts(g, 2.0)
    assert owner == {handle.id: cab.id} and handle.id not in g
    part = g.get(cab.id).part(DRAWER_HANDLE)
    assert part.state == state and part.travel_m == pytest.approx(gap, abs=1e-6)
    out = opening_direction(part)
    np.testing.assert_allclose(out[:2], R @ [-1.0, 0.0], atol=1e-9)   # away from the cabinet
    # the grasp frame: on top of the bar, 1 cm in from the handle's outer edge, z down
    outer = handle.position_m[:2] + out[:2] * 0.035
    np.testing.assert_allclose(part.pose[:2, 3], outer - out[:2] * 0.01, atol=1e-9)
    assert part.pose[2, 3] == pytest.approx(0.074) and part.pose[2, 2] == pytest.approx(-1.0)
    assert np.allclose(np.cross(part.pose[:3, 2], part.pose[:3, 0]), part.pose[:3, 1])
    assert g.get(cab.id).part_states() == {DRAWER_HANDLE: state}


def test_only_bar_like_clusters_are_handles():
    g, cab, handle, _ = _cabinet_scene(0.0)
    assert attach_parts(g, 2.0, handle_candidates=set()) == {}
    assert handle.id in g and not g.get(cab.id).parts
    solid = ObjectGeometry(np.zeros(3), np.array([0.05, 0.05, 0.05]), np.eye(3), np.eye(4),
                           0.05, 0.05, 100, footprint_solidity=0.97)
    bar = ObjectGeometry(np.zeros(3), np.array([0.10, 0.07, 0.07]), np.eye(3), np.eye(4),
                         0.07, 0.07, 100, footprint_solidity=0.48)
    assert bar_like(bar) and not bar_like(solid)


def test_clusters_too_far_out_too_low_or_off_to_the_side_are_not_its_handle():
    g = SOSG()
    _add(g, "cabinet", (0.55, 0.0, 0.065), (0.20, 0.26, 0.13), "beige", Role.ARTICULATED)
    _add(g, "cube", (0.14, 0.0, 0.037), (0.07, 0.10, 0.074), "grey", Role.MANIPULATABLE)   # 27.5 cm out
    _add(g, "cube", (0.40, 0.0, 0.01), (0.05, 0.05, 0.02), "grey", Role.MANIPULATABLE)    # low
    _add(g, "cube", (0.40, 0.25, 0.037), (0.07, 0.10, 0.074), "grey", Role.MANIPULATABLE)  # off the face
    assert attach_parts(g, 1.0) == {} and len(g.nodes()) == 4


def test_a_tall_box_with_a_handle_is_a_cabinet_and_its_pulled_out_drawer_folds_in():
    g = SOSG()
    box = _add(g, "basket", (0.55, 0.0, 0.065), (0.20, 0.26, 0.13), "beige", Role.CONTAINER,
               shape="open_top_concave")
    drawer = _add(g, "basket", (0.39, 0.0, 0.04), (0.12, 0.24, 0.08), "beige", Role.CONTAINER,
                  shape="open_top_concave")
    handle = _add(g, "cube", (0.295, 0.0, 0.037), (0.07, 0.10, 0.074), "grey", Role.MANIPULATABLE)
    owner = attach_parts(g, 1.0, handle_candidates={handle.id})   # the bar-like one
    (cab,) = g.nodes(role=Role.ARTICULATED)
    assert cab.category == "cabinet" and box.id not in g and drawer.id not in g
    assert owner == {box.id: cab.id, drawer.id: cab.id, handle.id: cab.id}
    assert cab.part(DRAWER_HANDLE).state == "open"
    # a low basket (a real one) with something in front is left alone
    g2 = SOSG()
    _add(g2, "basket", (0.55, 0.0, 0.045), (0.24, 0.18, 0.09), "brown", Role.CONTAINER,
         shape="open_top_concave")
    bar = _add(g2, "cube", (0.39, 0.0, 0.037), (0.07, 0.10, 0.074), "grey", Role.MANIPULATABLE)
    assert attach_parts(g2, 1.0, handle_candidates={bar.id}) == {}
    assert not g2.nodes(role=Role.ARTICULATED)


def test_button_cap_state_from_how_far_it_stands_out_of_its_housing():
    for top, state in ((0.042, "released"), (0.033, "pressed")):
        g = SOSG()
        _add(g, "cube", (0.35, 0.05, 0.015), (0.08, 0.08, 0.03), "grey", Role.MANIPULATABLE)
        btn = _add(g, "button", (0.35, 0.05, top - 0.006), (0.04, 0.04, 0.012), "green",
                   Role.FIXTURE, shape="flat_disc")
        attach_parts(g, 1.0)
        cap = g.get(btn.id).part(BUTTON_CAP)
        assert cap.state == state
        np.testing.assert_allclose(cap.pose[:3, 3], [0.35, 0.05, top], atol=1e-9)
    g = SOSG()
    lone = _add(g, "button", (0.35, 0.05, 0.02), (0.04, 0.04, 0.04), "green", Role.FIXTURE)
    attach_parts(g, 1.0)
    assert g.get(lone.id).part(BUTTON_CAP).state is None   # no housing seen: unknown


def test_drawer_state_thresholds():
    assert [drawer_state(x) for x in (0.0, 0.015, 0.03, 0.069, 0.07, 0.2)] == \
        ["closed", "closed", "ajar", "ajar", "open", "open"]
    assert top_down([0, 0, 0])[2, 2] == -1.0
