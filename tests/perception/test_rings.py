"""perception/rings.py: a ring told by its hole, a peg board by its pole."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from unimanip.memory.sosg import SOSG, Physical, Role
from unimanip.perception.rings import (PEG_BOARD, POLE, RING, fold_rings_and_poles, free_spot,
                                       pole_on_plate, pole_part, ring_hole, threads)
from layouts import pose_xyz_yaw

STEP = 0.0015
"""Grid step of the synthetic clouds: a 320 x 240 frame's pixel at 0.45 m, metres."""


def _grid(x0, x1, y0, y1):
    xs, ys = np.meshgrid(np.arange(x0, x1, STEP), np.arange(y0, y1, STEP))
    return np.column_stack([xs.ravel(), ys.ravel()])


def _ring_cloud(centre=(0.3, 0.1), outer=0.026, inner=0.0185, height=0.022, z0=0.0,
                middle_z=None):
    """A ring lying flat as a top-down view sees it: its top face, and its middle filled
    with the table (``middle_z`` None) or with something at ``middle_z``."""
    c = np.asarray(centre)
    xy = _grid(c[0] - outer, c[0] + outer, c[1] - outer, c[1] + outer)
    r = np.linalg.norm(xy - c, axis=1)
    band = xy[(r >= inner) & (r <= outer)]
    hole = xy[r < inner]
    top = np.column_stack([band, np.full(len(band), z0 + height)])
    mid = np.column_stack([hole, np.full(len(hole), z0 if middle_z is None else middle_z)])
    return np.vstack([top, mid])


def test_a_ring_shows_its_hole_and_where_its_centre_is():
    hole = ring_hole(_ring_cloud(), 0.0, 0.022)
    assert hole is not None
    np.testing.assert_allclose(hole.centre_xy, [0.3, 0.1], atol=0.001)
    assert hole.inner_radius_m == pytest.approx(0.0185, abs=0.002)
    assert hole.outer_radius_m == pytest.approx(0.026, abs=0.002)


def _around_a_middle(middle_z, middle_r, rest_z, centre=(0.3, 0.1), hole=0.0185):
    """What a view sees in a hole: something at ``middle_z`` out to ``middle_r`` from the
    centre (a pole's top, a button's cap), ``rest_z`` around it."""
    xy = _grid(centre[0] - hole, centre[0] + hole, centre[1] - hole, centre[1] + hole)
    r = np.linalg.norm(xy - centre, axis=1)
    xy, r = xy[r < hole], r[r < hole]
    return np.column_stack([xy, np.where(r <= middle_r, middle_z, rest_z)])


def test_a_ring_on_a_board_around_a_pole_shows_its_hole_with_nothing_in_it():
    ring = _ring_cloud(z0=0.015)
    r = np.linalg.norm(ring[:, :2] - [0.3, 0.1], axis=1)
    band = ring[r >= 0.0185]                    # the pole and the board: other clusters
    stray = np.array([[0.301, 0.1, 0.076], [0.299, 0.101, 0.07]])   # flying pixels
    # the view sees the board through the gap around the 20 mm pole
    seen = _around_a_middle(0.08, 0.01, 0.015)
    assert ring_hole(np.vstack([band, stray]), 0.015, 0.037, seen) is not None


def test_a_button_housing_around_its_cap_is_no_ring():
    housing = _ring_cloud(outer=0.04, inner=0.02, height=0.031)
    r = np.linalg.norm(housing[:, :2] - [0.3, 0.1], axis=1)
    band = housing[r >= 0.02]                   # the cap is a cluster of its own
    seen = _around_a_middle(0.043, 0.02, 0.043, hole=0.02)   # the cap fills the opening
    assert ring_hole(band, 0.0, 0.031) is not None        # the band alone looks like one
    assert ring_hole(band, 0.0, 0.031, seen) is None       # but nothing is seen through it


@pytest.mark.parametrize("what, cloud, support, top", [
    ("a solid disc (a button cap)", _ring_cloud(inner=0.0), 0.0, 0.022),
    ("a small bowl: its middle is its raised floor", _ring_cloud(middle_z=0.012), 0.0, 0.022),
    ("a small hole in a wide band (under 0.4 of it across)", _ring_cloud(inner=0.008), 0.0, 0.022),
])
def test_solid_or_filled_things_show_no_hole(what, cloud, support, top):
    assert ring_hole(cloud, support, top) is None, what


def test_an_arc_is_no_ring():
    cloud = _ring_cloud()
    ang = np.arctan2(cloud[:, 1] - 0.1, cloud[:, 0] - 0.3)
    raised = cloud[:, 2] > 0.01
    assert ring_hole(cloud[~raised | (ang < 1.5)], 0.0, 0.022) is None


def _board_cloud(pole_xy=(0.38, 0.1), plate_top=0.015, pole_top=0.08, pole_r=0.01):
    """A 26 x 12 cm plate along y centred at (0.38, 0.02) with a pole standing on it."""
    xy = _grid(0.32, 0.44, -0.11, 0.15)
    p = np.asarray(pole_xy)
    on_pole = np.linalg.norm(xy - p, axis=1) <= pole_r
    z = np.where(on_pole, pole_top, plate_top)
    side = np.column_stack([np.full(30, p[0] - pole_r), np.full(30, p[1]),
                            np.linspace(plate_top, pole_top, 30)])   # the side facing the camera
    return np.vstack([np.column_stack([xy, z]), side])


def test_a_pole_on_a_plate_in_one_cluster_is_found_at_its_axis():
    pole = pole_on_plate(_board_cloud(), 0.0)
    assert pole is not None
    np.testing.assert_allclose(pole.top_m, [0.38, 0.1, 0.08], atol=0.0015)
    assert pole.plate_top_z_m == pytest.approx(0.015, abs=0.001)
    assert pole.width_m <= 0.025


@pytest.mark.parametrize("what, cloud", [
    ("a bare plate", _board_cloud(pole_top=0.015)),
    ("a stub", _board_cloud(pole_top=0.035)),
    ("something wide standing on it", _board_cloud(pole_r=0.03)),
    ("a thick slab", _board_cloud(plate_top=0.06, pole_top=0.12)),
])
def test_no_pole_without_a_thin_tall_column_on_a_flat_plate(what, cloud):
    assert pole_on_plate(cloud, 0.0) is None, what


_pose = pose_xyz_yaw


def _board_and_pole(pole_category="button", board_category="plate"):
    g = SOSG()
    board, _ = g.upsert(board_category, _pose(0.38, 0.02, 0.0075, np.pi / 2),
                        (0.26, 0.12, 0.015), 1.0, "classic", role=Role.CONTAINER,
                        physical=Physical(colour="grey", shape="flat_disc"))
    pole, _ = g.upsert(pole_category, _pose(0.38, 0.10, 0.048), (0.02, 0.02, 0.066), 1.0,
                       "classic", role=Role.FIXTURE, physical=Physical(colour="grey", shape="box"))
    return g, board, pole


def _run(g: SOSG):
    """The pass over a graph alone (no proposals in this update)."""
    result = SimpleNamespace(sosg=g, detections=[], rejected=[])
    fold_rings_and_poles(SimpleNamespace(), [SimpleNamespace(stamp_s=2.0)], result)


def test_a_pole_seen_apart_makes_the_plate_it_stands_on_a_peg_board():
    g, board, pole = _board_and_pole()
    _run(g)
    assert board.id not in g and pole.id not in g
    (peg,) = g.nodes()
    assert peg.category == PEG_BOARD and peg.role is Role.SUPPORT
    part = pole_part(peg)
    assert part is not None and part.name == POLE
    np.testing.assert_allclose(part.pose[:3, 3], [0.38, 0.10, 0.081], atol=1e-9)
    assert part.pose[2, 2] == pytest.approx(-1.0)       # a top-down frame
    np.testing.assert_allclose(peg.kinematic.extents_m, [0.26, 0.12, 0.015])
    _run(g)                                            # nothing more to do: stable
    assert [n.id for n in g.nodes()] == [peg.id] and pole_part(g.get(peg.id)) is not None


def test_a_cube_on_a_board_is_no_pole():
    g, board, pole = _board_and_pole()
    g.remove_node(pole.id)
    cube, _ = g.upsert("cube", _pose(0.38, -0.03, 0.035), (0.04, 0.04, 0.04), 1.0, "classic",
                       physical=Physical(colour="blue", shape="box"))
    _run(g)
    assert {n.id for n in g.nodes()} == {board.id, cube.id}
    assert g.get(board.id).category == "plate"


def test_a_ring_goes_over_the_pole_and_anything_else_onto_the_free_part():
    g, _, _ = _board_and_pole()
    _run(g)
    (peg,) = g.nodes()
    ring, _ = g.upsert(RING, _pose(0.2, 0.2, 0.011), (0.05, 0.05, 0.022), 1.0, "classic")
    cube, _ = g.upsert("cube", _pose(0.2, -0.2, 0.02), (0.04, 0.04, 0.04), 1.0, "classic")
    assert threads(ring) and not threads(cube)
    spot = free_spot(peg)
    # the board runs along y from -0.11 to 0.15, its pole at y = 0.10: the free part
    # from -0.11 to the pole's near side (0.08), its middle at x = 0.38
    np.testing.assert_allclose(spot, [0.38, (-0.11 + 0.08) / 2], atol=1e-6)


# --------------------------------------------------------------------------- rendered scans

def _size():
    from unimanip.sim.config import SimConfig

    return SimConfig(wrist_width=320, wrist_height=240)


def test_the_insert_bricks_scene_is_a_ring_a_cube_and_a_peg_board_with_its_pole():
    from unimanip.sim.perception_run import perceive_scene
    from unimanip.sim.scene import load_scene

    run = perceive_scene(load_scene("lh10_insert_bricks"), seed=0, config=_size())
    nodes = {n.category: n for n in run.result.sosg.nodes()}
    assert sorted(nodes) == ["cube", PEG_BOARD, RING], [n.id for n in run.result.sosg.nodes()]
    truth = run.truth
    ring, board = nodes[RING], nodes[PEG_BOARD]
    assert ring.physical.colour == "green"
    assert np.linalg.norm(ring.position_m[:2] - truth["green_ring"].centre_m[:2]) < 0.003
    # the board: its plate (15 mm), not the pole; the pole 8 cm along it from its centre
    assert board.kinematic.extents_m[2] == pytest.approx(0.015, abs=0.004)
    assert np.linalg.norm(board.position_m[:2] - truth["peg_board"].centre_m[:2]) < 0.005
    pole = pole_part(board)
    assert pole is not None
    off = pole.pose[:2, 3] - board.position_m[:2]
    axis = board.pose[:2, 0]
    assert abs(float(off @ axis)) == pytest.approx(0.08, abs=0.004)
    assert abs(float(off @ [-axis[1], axis[0]])) < 0.004
    assert pole.pose[2, 3] == pytest.approx(0.08, abs=0.004)


@pytest.mark.slow
def test_a_ring_threaded_on_the_pole_is_still_a_ring_and_on_the_board():
    import pybullet as p

    from unimanip.memory.sosg import Relation
    from unimanip.motion.kinematics import RobotKinematics
    from unimanip.motion.trajectory import smoothstep_move
    from unimanip.motion.views import look_at
    from unimanip.perception.pipeline import Perception
    from unimanip.perception.scan import scan
    from unimanip.sim.embodiment import SimEmbodiment
    from unimanip.sim.scene import load_scene
    from unimanip.sim.world import SimWorld

    with SimWorld(load_scene("lh10_insert_bricks"), seed=1, config=_size()) as w:
        # the test sets the state up in the simulator: the ring down over the pole
        T = w.object_pose("peg_board")
        pole_axis = (T @ np.array([0.08, 0.0, 0.0, 1.0]))[:3]
        ring_at = w.world_T_base() @ np.array([pole_axis[0] + 0.004, pole_axis[1], 0.028, 1.0])
        p.resetBasePositionAndOrientation(w.objects["green_ring"].body_id, ring_at[:3].tolist(),
                                          [0, 0, 0, 1], physicsClientId=w.client)
        w.settle(1.0)
        body = SimEmbodiment(w)
        perception = Perception("classic")
        g = scan(body, perception).result.sosg
        # and a look straight down at the board, as the verifier takes after a release
        view = look_at(RobotKinematics(body.spec), T[:3, 3] * [1, 1, 0],
                       body.state().joint_positions, tilt_rad=0.0, yaw_rad=0.0)
        body.follow_joint_trajectory(smoothstep_move(body.state().joint_positions, view.q,
                                                     body.spec.velocity_limits, 0.5))
        perception.perceive(body.observe(), sosg=g)
        nodes = {n.category: n for n in g.nodes()}
        assert sorted(nodes) == ["cube", PEG_BOARD, RING], [n.id for n in g.nodes()]
        ring, board = nodes[RING], nodes[PEG_BOARD]
        assert ring.last_seen_s == board.last_seen_s          # both seen in the last look
        assert Relation.ON in g.relation_between(ring.id, board.id)
        pole = pole_part(board)
        assert np.linalg.norm(pole.pose[:2, 3] - pole_axis[:2]) < 0.003


def _table_around(centre=(0.3, 0.1), inner=0.0, outer=0.08, z=0.0):
    """What a view sees just outside an object: the surface at ``z`` between ``inner``
    and ``outer`` from the centre."""
    c = np.asarray(centre)
    xy = _grid(c[0] - outer, c[0] + outer, c[1] - outer, c[1] + outer)
    r = np.linalg.norm(xy - c, axis=1)
    xy = xy[(r > inner) & (r <= outer)]
    return np.column_stack([xy, np.full(len(xy), z)])


@pytest.mark.parametrize("floor_m", [0.003, 0.004, 0.008])
def test_a_shallow_bowl_whose_floor_stands_above_the_table_is_no_ring(floor_m):
    """A 12 cm bowl 3 cm deep: its thin floor lies as low as the bowl's lowest visible
    point, as the table seen through a ring would; but it stands its floor thickness
    above the table seen around the bowl, whatever its colour."""
    band = _ring_cloud(outer=0.06, inner=0.045, height=0.03)
    r = np.linalg.norm(band[:, :2] - [0.3, 0.1], axis=1)
    band = band[r >= 0.045]
    floor = _around_a_middle(floor_m, 0.045, floor_m, hole=0.045)
    bowl = np.vstack([band, floor])
    # the bowl's support, as the cluster gives it, is its floor (its lowest point)
    around = _table_around(inner=0.061, z=0.0)
    assert ring_hole(bowl, floor_m, 0.03, floor) is not None     # without the surroundings
    assert ring_hole(bowl, floor_m, 0.03, floor, around) is None


def test_a_ring_whose_hole_shows_the_table_it_lies_on_is_a_ring():
    ring = _ring_cloud()                         # its middle: the table at z 0
    around = _table_around(inner=0.027, z=0.0)
    hole = ring_hole(ring, 0.0, 0.022, ring, around)
    assert hole is not None
    # on a board 15 mm up, the hole shows the board, and so does what is around
    on_board = _ring_cloud(z0=0.015)
    board = _table_around(inner=0.027, outer=0.045, z=0.015)
    table = _table_around(inner=0.027, outer=0.045, z=0.0)
    table = table[table[:, 0] > 0.335]     # near the board's edge: the table beyond it
    assert ring_hole(on_board, 0.015, 0.037, on_board, np.vstack([board, table])) is not None


def test_a_frame_is_a_closed_band_around_the_table():
    """A 16 cm square outline of 2 cm bars, 1 cm high: its open middle is the table."""
    xy = _grid(0.22, 0.38, 0.02, 0.18)
    local = np.abs(xy - [0.3, 0.1])
    bars = np.max(local, axis=1) >= 0.06
    z = np.where(bars, 0.01, 0.0)
    frame = np.column_stack([xy, z])
    around = _table_around(inner=0.115, outer=0.14, z=0.0)
    assert ring_hole(frame, 0.0, 0.01, frame, around) is not None
    tray = frame.copy()
    tray[~bars, 2] = 0.004                       # a floor inside: a tray, not a frame
    assert ring_hole(tray, 0.0, 0.01, tray, around) is None
