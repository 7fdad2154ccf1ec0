"""The object library: the table is complete and valid, and every object behaves.

Physics tests run pybullet headless (DIRECT) on a plane at z = 0 with gravity -9.81 and
the 240 Hz step the simulator uses. The table's lateral friction is 0.8 (a wooden
table top); pybullet combines it with each object's own values.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pybullet as p
import pytest
import yaml

from unimanip.errors import SceneError
from unimanip.sim.textures import visual_rgba
from unimanip.sim.objects import (
    DEFAULT_LIBRARY_PATH,
    MAX_GRASP_WIDTH_M,
    ObjectSpec,
    get_object,
    load_object_library,
    object_top_z,
    parse_object_library,
    spawn_object,
)

HZ = 240
TABLE_FRICTION = 0.8

LIB = load_object_library()
GRASPABLE = sorted(n for n, s in LIB.items() if s.is_graspable)
CONTAINERS = sorted(n for n, s in LIB.items() if s.shape in ("plate", "bowl", "basket"))
ROUND = sorted(n for n, s in LIB.items() if s.shape in ("sphere", "ellipsoid"))

# Every object the paper's tables name (Tables I-III: VLA, clutter, unseen objects).
PAPER_CATEGORIES = {
    "carrot", "eggplant", "mango", "apple", "strawberry", "grape", "orange", "tomato",
    "pepper", "banana", "cucumber", "carambola", "cube", "plate", "bowl", "basket",
}
PAPER_NAMES = {
    "blue_cube", "green_cube", "red_cube", "yellow_cube",
    "yellow_plate", "green_plate", "blue_plate", "beige_plate", "azure_plate", "pink_plate",
    "blue_bowl", "pink_bowl", "basket",
}


# --------------------------------------------------------------------------- fixtures


@pytest.fixture
def world(client):
    """A fresh world: plane at z = 0, gravity, 240 Hz. Returns the client id."""
    p.resetSimulation(physicsClientId=client)
    p.setGravity(0, 0, -9.81, physicsClientId=client)
    p.setTimeStep(1.0 / HZ, physicsClientId=client)
    plane = p.createMultiBody(0, p.createCollisionShape(p.GEOM_PLANE, physicsClientId=client),
                              physicsClientId=client)
    p.changeDynamics(plane, -1, lateralFriction=TABLE_FRICTION, physicsClientId=client)
    return client


def step(client: int, seconds: float) -> None:
    for _ in range(int(round(seconds * HZ))):
        p.stepSimulation(physicsClientId=client)


def origin(client: int, body: int) -> np.ndarray:
    return np.array(p.getBasePositionAndOrientation(body, physicsClientId=client)[0])


def speed(client: int, body: int) -> float:
    return float(np.linalg.norm(p.getBaseVelocity(body, physicsClientId=client)[0]))


def deepest_penetration(client: int, body: int) -> float:
    """Largest penetration (m, positive) of any contact of ``body``."""
    d = [c[8] for c in p.getContactPoints(body, physicsClientId=client)]
    return max([0.0] + [-x for x in d])


def local_xy(client: int, container: int, point) -> tuple[float, float]:
    """A world point in the container's local frame (x, y)."""
    pos, quat = p.getBasePositionAndOrientation(container, physicsClientId=client)
    inv_pos, inv_quat = p.invertTransform(pos, quat)
    local, _ = p.multiplyTransforms(inv_pos, inv_quat, point, (0, 0, 0, 1))
    return local[0], local[1]


def write_library(tmp_path: Path, mutate) -> Path:
    """The packaged YAML with ``mutate(data)`` applied, written to a temporary file."""
    data = yaml.safe_load(DEFAULT_LIBRARY_PATH.read_text())
    mutate(data)
    path = tmp_path / "objects.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


# --------------------------------------------------------------------------- the table


def test_every_paper_object_is_in_the_library():
    categories = {s.category for s in LIB.values()}
    assert PAPER_CATEGORIES <= categories, PAPER_CATEGORIES - categories
    assert PAPER_NAMES <= set(LIB), PAPER_NAMES - set(LIB)
    for name in PAPER_CATEGORIES - {"cube", "plate", "bowl"}:
        assert name in LIB


def test_graspables_fit_the_60mm_gripper():
    for name in GRASPABLE:
        spec = LIB[name]
        assert spec.grasp_width_m is not None, name
        assert spec.grasp_width_m <= MAX_GRASP_WIDTH_M, name
        assert spec.grasp_width_m <= min(spec.extents_m[:2]) + 1e-9, name
    for name in CONTAINERS:
        assert LIB[name].grasp_width_m is None


def test_masses_frictions_and_attributes_are_plausible():
    for name, s in LIB.items():
        assert s.shape in ("sphere", "ellipsoid", "elongated", "box", "plate", "bowl", "basket")
        assert s.material in ("organic", "plastic", "ceramic", "wicker", "wood"), name
        assert s.role in ("manipulatable", "container", "both"), name
        assert len(s.rgba) == 4 and all(0 <= c <= 1 for c in s.rgba), name
        assert s.colour and s.category
        if s.is_graspable:
            assert 0.010 <= s.mass_kg <= 0.150, name
            assert 0.8 <= s.lateral_friction <= 1.2, name
            assert 0 < s.rolling_friction <= 0.005 and 0 < s.spinning_friction <= 0.005, name
        else:
            assert 0.2 <= s.mass_kg <= 0.6, name
    assert {s.role for s in LIB.values() if s.category == "cube"} == {"both"}
    assert "dish" in LIB["yellow_plate"].aliases
    assert LIB["yellow_plate"].matches("dish") and LIB["carambola"].matches("star fruit")


def test_container_sizes_follow_the_brief():
    for name in CONTAINERS:
        s = LIB[name]
        if s.shape == "plate":
            assert 0.17 <= s.extents_m[0] <= 0.20 and s.height_m == pytest.approx(0.02)
        elif s.shape == "bowl":
            assert 0.14 <= s.extents_m[0] <= 0.16 and s.height_m == pytest.approx(0.06)
        assert s.floor_top_m is not None and 0 < s.floor_top_m < s.height_m
        assert s.interior_half_extents_m is not None
    assert LIB["basket"].extents_m == pytest.approx((0.24, 0.18, 0.09))
    assert LIB["blue_cube"].extents_m == pytest.approx((0.04, 0.04, 0.04))


def test_geometry_matches_extents_and_frame_conventions():
    """Collision and visual geometry fill the declared extents (2 mm) about the origin
    the convention says: bounding-box centre for graspables, base for containers."""
    for name, s in LIB.items():
        g = s.body_geometry()
        for lo, hi in (g.collision_aabb(), g.visual_aabb()):
            size = hi - lo
            tol = 0.002 if name != "banana" else 0.005  # the tube tapers inside the capsules
            assert np.all(size <= np.asarray(s.extents_m) + 1e-6), name
            assert np.all(size >= np.asarray(s.extents_m) - tol), (name, size)
        lo, hi = g.collision_aabb()
        assert lo[2] == pytest.approx(-s.origin_height_m, abs=1e-6), name
        # visual triangles wind counter-clockwise seen from outside (positive volume)
        v, i = g.visual.vertices, g.visual.indices
        a, b, c = v[i[:, 0]], v[i[:, 1]], v[i[:, 2]]
        assert np.einsum("ij,ij->i", a, np.cross(b, c)).sum() > 0, name
        assert np.abs((lo[:2] + hi[:2]) / 2).max() < 0.002, name
        assert s.footprint_radius_m >= max(s.extents_m[:2]) / 2 - 0.002, name
        assert s.footprint_radius_m <= math.hypot(*s.extents_m[:2]) / 2 + 1e-6, name


def test_frame_helpers_and_contains_xy():
    plate, basket, orange, cube = (LIB[n] for n in ("yellow_plate", "basket", "orange", "red_cube"))
    assert plate.origin_height_m == 0.0
    assert orange.origin_height_m == pytest.approx(0.025)
    assert orange.base_z(0.125) == pytest.approx(0.1)
    assert orange.top_z(0.125) == pytest.approx(0.15)
    assert plate.floor_z(0.7) == pytest.approx(0.7 + plate.floor_top_m)
    assert cube.floor_z(0.02) == pytest.approx(0.04)  # top face of a cube on the table
    r = plate.interior_radius_m
    assert r is not None and 0.08 < r < 0.09
    assert plate.contains_xy((0.0, 0.0)) and plate.contains_xy((r * 0.7, r * 0.7))
    assert not plate.contains_xy((r * 0.72, r * 0.72))
    assert not plate.contains_xy((0.0, r - 0.001), margin_m=0.002)
    hx, hy = basket.interior_half_extents_m
    assert basket.interior_radius_m is None
    assert basket.contains_xy((hx - 0.001, -(hy - 0.001)))
    assert not basket.contains_xy((hx + 0.001, 0.0)) and not basket.contains_xy((0.0, hy + 0.001))
    assert cube.contains_xy((0.019, -0.019)) and not cube.contains_xy((0.021, 0.0))
    for spec in LIB.values():  # upright: the exact top is the frame helper's top
        T = np.eye(4)
        T[:3, 3] = (0.1, 0.2, 0.5)
        assert object_top_z(spec, T) == pytest.approx(spec.top_z(0.5), abs=1e-6), spec.name
    assert not orange.contains_xy((0.0, 0.0))


def test_default_library_is_cached_and_callers_cannot_corrupt_it():
    a = load_object_library()
    a.pop("orange")
    b = load_object_library(DEFAULT_LIBRARY_PATH)
    assert "orange" in b and b["orange"] is LIB["orange"]
    assert get_object("orange") is LIB["orange"]
    with pytest.raises(SceneError, match="unknown object 'kiwi'"):
        get_object("kiwi")


# --------------------------------------------------------------------------- bad data


def _expect_error(tmp_path: Path, mutate, *fragments: str) -> str:
    path = write_library(tmp_path, mutate)
    with pytest.raises(SceneError) as err:
        load_object_library(path)
    msg = str(err.value)
    for frag in fragments:
        assert frag in msg, msg
    return msg


def test_missing_field_names_entry_and_field(tmp_path):
    _expect_error(tmp_path, lambda d: d["objects"]["orange"].pop("extents_m"),
                  "'orange'", "'extents_m'", "required")


def test_negative_mass_names_entry_and_field(tmp_path):
    _expect_error(tmp_path, lambda d: d["objects"]["mango"].update(mass_kg=-0.1),
                  "'mango'", "'mass_kg'", "greater than 0")


def test_unknown_shape_names_entry_and_field(tmp_path):
    _expect_error(tmp_path, lambda d: d["objects"]["apple"].update(shape="torus"),
                  "'apple'", "'shape'", "torus", "sphere")


def test_other_malformed_entries(tmp_path):
    _expect_error(tmp_path, lambda d: d["objects"]["tomato"].update(material="steel"),
                  "'tomato'", "'material'", "steel")
    _expect_error(tmp_path, lambda d: d["objects"]["orange"].update(extents_m=[0.08] * 3),
                  "'orange'", "'extents_m'", "0.055")
    _expect_error(tmp_path, lambda d: d["objects"]["orange"].update(colr="orange"),
                  "'orange'", "'colr'")
    _expect_error(tmp_path, lambda d: d["objects"]["orange"].update(geometry={"bend_m": 0.01}),
                  "'orange'", "'geometry'", "bend_m")
    _expect_error(tmp_path, lambda d: d["objects"]["blue_cube"].update(template="brick"),
                  "'blue_cube'", "'template'", "brick")
    _expect_error(tmp_path, lambda d: d["objects"]["basket"].update(grasp_width_m=0.05),
                  "'basket'", "'grasp_width_m'")
    _expect_error(tmp_path, lambda d: d["objects"]["blue_bowl"].update(
        geometry={"floor_radius_m": 0.2}), "'blue_bowl'", "'geometry'", "floor_radius_m")
    # several problems are all reported, one per line
    msg = _expect_error(tmp_path, lambda d: (d["objects"]["grape"].update(mass_kg=0),
                                             d["objects"]["carrot"].pop("rgba")),
                        "'grape'", "'carrot'")
    assert len(msg.splitlines()) == 2


def test_broken_files(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("objects: [unclosed\n")
    with pytest.raises(SceneError, match="not valid YAML"):
        load_object_library(bad)
    with pytest.raises(SceneError, match="cannot read"):
        load_object_library(tmp_path / "missing.yaml")
    with pytest.raises(SceneError, match="'objects'"):
        parse_object_library({"materials": {}})
    with pytest.raises(SceneError, match="expected a mapping"):
        parse_object_library(["orange"])


# --------------------------------------------------------------------------- physics


@pytest.mark.parametrize("name", sorted(LIB))
def test_spawns_resting_and_settles(world, name):
    spec: ObjectSpec = LIB[name]
    body = spawn_object(world, spec, (0.3, -0.1), yaw=0.6)
    start = origin(world, body)
    assert start[2] == pytest.approx(spec.origin_height_m)
    _, quat = p.getBasePositionAndOrientation(body, physicsClientId=world)
    assert p.getEulerFromQuaternion(quat)[2] == pytest.approx(0.6)
    assert p.getDynamicsInfo(body, -1, physicsClientId=world)[0] == pytest.approx(spec.mass_kg)
    step(world, 1.0)
    end = origin(world, body)
    assert speed(world, body) < 0.005
    assert deepest_penetration(world, body) < 0.003
    assert abs(end[2] - start[2]) < 0.001, "spawned off its resting height"
    assert np.linalg.norm(end[:2] - start[:2]) < 0.003, "moved while settling"
    rgba = p.getVisualShapeData(body, physicsClientId=world)[0][7]
    assert rgba == pytest.approx(visual_rgba(spec))   # white when the colour is a texture


@pytest.mark.parametrize("name", ROUND)
def test_round_fruit_do_not_roll_away(world, name):
    body = spawn_object(world, LIB[name], (0.0, 0.0))
    step(world, 2.0)
    assert np.linalg.norm(origin(world, body)[:2]) < 0.01
    # A nudge (10 cm/s, rolling) dies out within centimetres: not glued, not a marble.
    r = LIB[name].height_m / 2
    p.resetBaseVelocity(body, [0.0, 0.1, 0.0], [-0.1 / r, 0.0, 0.0], physicsClientId=world)
    step(world, 2.0)
    assert speed(world, body) < 0.005
    assert np.linalg.norm(origin(world, body)[:2]) < 0.05


def test_spawn_on_a_raised_surface(world):
    """z_base puts the lowest point on a surface above the floor (a table top)."""
    table = p.createMultiBody(0, p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.3, 0.3, 0.05],
                                                        physicsClientId=world),
                              basePosition=[0, 0, 0.05], physicsClientId=world)
    assert table >= 0
    bodies = {n: spawn_object(world, LIB[n], xy, z_base=0.1)
              for n, xy in (("banana", (0.1, 0.1)), ("blue_bowl", (-0.1, -0.1)))}
    step(world, 1.0)
    for n, b in bodies.items():
        assert LIB[n].base_z(origin(world, b)[2]) == pytest.approx(0.1, abs=0.001)


def _drop_sphere(client: int, xy, z_bottom: float, radius: float = 0.02) -> int:
    col = p.createCollisionShape(p.GEOM_SPHERE, radius=radius, physicsClientId=client)
    return p.createMultiBody(0.05, col, basePosition=[xy[0], xy[1], z_bottom + radius],
                             physicsClientId=client)


@pytest.mark.parametrize("name", CONTAINERS)
@pytest.mark.parametrize("thing", ["sphere", "cube"])
def test_containers_hold_what_is_dropped_in(world, name, thing):
    spec = LIB[name]
    xy = (0.1, 0.2)
    box = spawn_object(world, spec, xy, yaw=0.4)
    drop_z = spec.height_m + 0.05  # lowest point 5 cm above the rim, over the centre
    if thing == "sphere":
        item, half_h = _drop_sphere(world, xy, drop_z), 0.02
    else:
        item = spawn_object(world, LIB["red_cube"], xy, yaw=0.3, z_base=drop_z)
        half_h = 0.02
    step(world, 1.5)
    pos = origin(world, item)
    assert spec.contains_xy(local_xy(world, box, pos)), pos
    floor = spec.floor_z(origin(world, box)[2])
    assert pos[2] - half_h > floor - 0.002, "fell through the floor"
    assert pos[2] - half_h < floor + 0.02, "not resting in the container"
    assert deepest_penetration(world, item) < 0.003
    # and the container stayed put
    assert np.linalg.norm(origin(world, box)[:2] - xy) < 0.005


@pytest.mark.parametrize("name", GRASPABLE)
def test_every_graspable_stays_in_a_plate(world, name):
    """What the paper puts in plates stays in: dropped from 2 cm over the centre."""
    plate = LIB["green_plate"]
    spawn_object(world, plate, (0.0, 0.0))
    body = spawn_object(world, LIB[name], (0.0, 0.0), yaw=0.3, z_base=plate.height_m + 0.02)
    step(world, 1.5)
    pos = origin(world, body)
    assert plate.contains_xy(pos[:2]), pos
    assert LIB[name].base_z(pos[2]) > plate.floor_top_m - 0.003
    assert speed(world, body) < 0.005


def test_cube_stays_on_a_cube(world):
    green = spawn_object(world, LIB["green_cube"], (0.2, 0.0))
    blue = spawn_object(world, LIB["blue_cube"], (0.2, 0.0), yaw=0.5,
                        z_base=LIB["green_cube"].height_m)
    step(world, 1.5)
    bottom, top = origin(world, green), origin(world, blue)
    assert np.linalg.norm(top[:2] - bottom[:2]) < 0.003
    assert top[2] == pytest.approx(0.06, abs=0.001)
    assert LIB["green_cube"].contains_xy(local_xy(world, green, top))


def test_world_aabb_is_tight_at_any_orientation(world):
    """spec.world_aabb(pose) gives the true lowest point: it agrees with pybullet's
    closest-point query against the table (which getAABB does not, for rotated bodies)."""
    rng = np.random.default_rng(7)
    plane = 0  # the fixture's first body
    p.setGravity(0, 0, 0, physicsClientId=world)
    for name, spec in LIB.items():
        quat = p.getQuaternionFromEuler(rng.uniform(-math.pi, math.pi, 3).tolist())
        body = spawn_object(world, spec, (0.0, 0.0), z_base=0.3)
        p.resetBasePositionAndOrientation(body, [0.0, 0.0, 0.3], quat, physicsClientId=world)
        pos, q = p.getBasePositionAndOrientation(body, physicsClientId=world)
        T = np.eye(4)
        T[:3, :3] = np.reshape(p.getMatrixFromQuaternion(q), (3, 3))
        T[:3, 3] = pos
        lo, hi = spec.world_aabb(T)
        parts = spec.body_geometry().collision
        if len(parts) <= 8:
            gap = min(c[8] for c in p.getClosestPoints(body, plane, 1.0, physicsClientId=world))
        else:  # pybullet reports at most 16 child pairs: compare with the visual surface
            v = spec.body_geometry().visual.vertices @ T[:3, :3].T + T[:3, 3]
            gap = float(v[:, 2].min())
        assert lo[2] == pytest.approx(gap, abs=0.0015), name
        assert np.all(hi - lo <= np.linalg.norm(spec.extents_m) + 1e-6)
        p.removeBody(body, physicsClientId=world)


@pytest.mark.parametrize("name", ["yellow_plate", "blue_bowl", "basket"])
def test_container_walls_have_no_holes(world, name):
    """Horizontal rays from the centre hit the wall at every azimuth and height, at the
    interior radius the spec reports (pybullet silently drops compound children beyond
    16, which once left a quarter of the rim missing)."""
    spec = LIB[name]
    body = spawn_object(world, spec, (0.0, 0.0))
    hx, hy = spec.interior_half_extents_m
    for z in np.linspace(spec.floor_top_m + 0.002, spec.height_m - 0.002, 3):
        az = np.radians(np.arange(0, 360, 2))
        ends = np.stack([0.3 * np.cos(az), 0.3 * np.sin(az), np.full_like(az, z)], axis=1)
        starts = np.zeros_like(ends)
        starts[:, 2] = z
        hits = p.rayTestBatch(starts.tolist(), ends.tolist(), physicsClientId=world)
        assert all(h[0] == body for h in hits), f"{name}: hole at z={z:.3f}"
        r = np.array([math.hypot(*h[3][:2]) for h in hits])
        assert r.max() <= spec.footprint_radius_m + 1e-3
        # the interior (at the rim) is never wider than the spec says
        assert spec.contains_xy((r.min() - 0.001, 0.0))
    if spec.interior_round:
        assert r.max() <= spec.interior_radius_m / math.cos(math.pi / spec.geometry.segments) + 1e-3


@pytest.mark.parametrize("name", ["banana", "eggplant", "cucumber", "carrot"])
@pytest.mark.parametrize("yaw", [0.0, 0.8, 1.6])
def test_long_objects_stay_in_a_bowl(world, name, yaw):
    """Longer than the bowl is wide: they end up leaning on the wall, still inside."""
    bowl = LIB["blue_bowl"]
    spawn_object(world, bowl, (0.0, 0.0))
    body = spawn_object(world, LIB[name], (0.0, 0.0), yaw=yaw, z_base=bowl.height_m + 0.05)
    step(world, 1.5)
    pos, quat = p.getBasePositionAndOrientation(body, physicsClientId=world)
    T = np.eye(4)
    T[:3, :3] = np.reshape(p.getMatrixFromQuaternion(quat), (3, 3))
    T[:3, 3] = pos
    lo, _ = LIB[name].world_aabb(T)
    assert bowl.contains_xy(pos[:2])
    assert lo[2] > bowl.floor_top_m - 0.002, "part of it went through the wall or floor"
    assert speed(world, body) < 0.005
