"""A small scene graph with one object of every kind the skills handle (a fruit, a cube,
a bottle and a peg to carry; a plate, a bowl and a slotted box to put into; a button on the table and one
on a shelf; a
cabinet whose handle perception measured, one whose handle it did not, one with no
handle part). Positions in the base frame F_b, metres, within both arms' reach."""

from __future__ import annotations

import math

import numpy as np

from unimanip.geometry import top_down
from unimanip.memory.sosg import SOSG, Part, Physical, Role


def _at(x: float, y: float, z: float, yaw_rad: float = 0.0) -> np.ndarray:
    T = np.eye(4)
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    T[:2, :2] = [[c, -s], [s, c]]
    T[:3, 3] = [x, y, z]
    return T


def skill_scene() -> SOSG:
    g = SOSG()
    g.add_node("orange", _at(0.38, 0.05, 0.025), [0.05, 0.05, 0.05], aperture_m=0.05,
               grasp_T=top_down([0.38, 0.05, 0.025]),
               physical=Physical(colour="orange", shape="sphere"))
    g.add_node("plate", _at(0.34, -0.15, 0.01), [0.16, 0.16, 0.02], role=Role.CONTAINER,
               physical=Physical(colour="yellow", shape="flat_disc"))
    g.add_node("cube", _at(0.42, -0.05, 0.02, 0.3), [0.04, 0.04, 0.04], aperture_m=0.04)
    g.add_node("cube", _at(0.30, 0.10, 0.02), [0.04, 0.04, 0.04], aperture_m=0.04)
    g.add_node("cube", _at(0.28, -0.02, 0.02), [0.04, 0.04, 0.04], aperture_m=0.04)
    g.add_node("bottle", _at(0.30, -0.15, 0.065), [0.046, 0.046, 0.13], aperture_m=0.046,
               physical=Physical(colour="azure", shape="elongated"))
    g.add_node("bowl", _at(0.40, 0.12, 0.03), [0.16, 0.16, 0.06], role=Role.CONTAINER,
               physical=Physical(colour="blue", shape="open_top_concave"))
    g.add_node("box", _at(0.45, -0.20, 0.04), [0.10, 0.10, 0.08], role=Role.CONTAINER,
               parts=[Part("slot")])
    g.add_node("peg", _at(0.30, 0.20, 0.03), [0.03, 0.03, 0.06], aperture_m=0.03)
    g.add_node("big box", _at(0.25, -0.30, 0.05), [0.20, 0.20, 0.10], aperture_m=0.20)
    g.add_node("button", _at(0.35, 0.25, 0.015), [0.04, 0.04, 0.03], role=Role.FIXTURE,
               aperture_m=0.0)
    # On a shelf: the fingers start from 10 cm over its top, not from the transit height.
    g.add_node("button", _at(0.30, -0.25, 0.15), [0.04, 0.04, 0.03], role=Role.FIXTURE,
               aperture_m=0.0)
    # The handle's grasp frame: its y axis is the drawer's opening direction (here -x,
    # towards the robot, turned a little), as perception.parts writes it.
    H = top_down([0.30, 0.30, 0.06], 0.0)
    H[:3, 1] = [-math.cos(0.2), -math.sin(0.2), 0.0]
    H[:3, 0] = np.cross(H[:3, 1], H[:3, 2])
    g.add_node("cabinet", _at(0.42, 0.30, 0.065), [0.20, 0.26, 0.13], role=Role.ARTICULATED,
               aperture_m=0.02, articulated=True,
               parts=[Part("drawer handle", state="open", pose=H, travel_m=0.09)])
    g.add_node("cabinet", _at(0.42, -0.30, 0.065), [0.20, 0.26, 0.13], role=Role.ARTICULATED,
               aperture_m=0.02, articulated=True, parts=[Part("drawer handle", state="closed")])
    g.add_node("cabinet", _at(0.50, 0.0, 0.065), [0.20, 0.26, 0.13], role=Role.ARTICULATED,
               aperture_m=0.02, articulated=True)
    return g
