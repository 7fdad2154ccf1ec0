"""The pipeline end to end on rendered scans: grounding, poses against ground truth, absence.

Ground truth (the simulator's object poses) is read by the test, never by the pipeline.
"""

import numpy as np
import pytest

from unimanip.sim.config import SimConfig
from unimanip.sim.perception_run import perceive_scene
from unimanip.sim.scene import pick_and_place_scenes

SIZE = SimConfig(wrist_width=320, wrist_height=240)
SCENES = pick_and_place_scenes()


def _phrase(scene, instance_id):
    from unimanip.sim.objects import load_object_library

    obj = next(o.object for o in scene.objects if o.instance_id == instance_id)
    return "the " + load_object_library()[obj].name.replace("_", " ")


def _check_grounding(run):
    from unimanip.perception.grounding import ground

    scene, truth = run.scene, run.truth
    for iid in (scene.task.target, scene.task.container):
        g = ground(_phrase(scene, iid), run.result.sosg)
        assert g.found, f"{scene.name}: {_phrase(scene, iid)!r} -> {g.text()}"
        d = np.linalg.norm(g.node.position_m[:2] - truth[iid].centre_m[:2])
        # Within 3 cm, or a quarter of a big container's width (a basket cut off by the
        # image border is placed into, not grasped: 4.5 cm off its centre is still in it).
        limit = max(0.03, 0.25 * float(min(truth[iid].extents_m[:2])))
        assert d < limit, f"{scene.name}: {iid} grounded {d * 100:.1f} cm from the truth"


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SCENES))
def test_classic_grounds_every_named_scenes_target_and_container(name):
    _check_grounding(perceive_scene(SCENES[name], seed=0, backend="classic", config=SIZE))


def test_classic_and_oracle_poses_agree():
    scene = SCENES["clutter05_put_pepper_in_blue_plate"]
    classic = perceive_scene(scene, seed=1, backend="classic", config=SIZE)
    oracle = perceive_scene(scene, seed=1, backend="oracle", config=SIZE)
    assert oracle.result.ground_truth and not classic.result.ground_truth
    assert all(n.ground_truth for n in oracle.result.sosg.nodes())
    for node in oracle.result.sosg.nodes():
        twin = classic.result.sosg.match(node.category, node.position_m, radius_m=0.05)
        assert twin is not None, f"classic missed the {node.category} at {node.position_m}"
        assert np.linalg.norm(twin.position_m - node.position_m) < 0.025


def test_a_query_for_an_absent_object_is_answered_not_found():
    from unimanip.perception.grounding import ground

    run = perceive_scene(SCENES["vla12_put_orange_in_yellow_plate"], seed=0, backend="classic",
                         config=SIZE)
    g = ground("the banana", run.result.sosg)
    assert not g.found and g.kind == "not_found"
    assert "orange" in g.text()  # says what was seen


def test_two_equally_good_matches_are_an_ambiguity():
    from unimanip.perception.grounding import ground

    run = perceive_scene(SCENES["clutter05_put_pepper_in_blue_plate"], seed=0, backend="classic",
                         config=SIZE)
    g = ground("the plate", run.result.sosg)  # four plates: blue, azure, green (+ bowl)
    assert not g.found and g.kind == "ambiguous"
    assert "plate" in g.text()


def test_a_frame_the_backend_cannot_use_adds_nothing_and_says_why():
    import numpy as np

    from unimanip.embodiment import CameraIntrinsics, Observation
    from unimanip.memory.sosg import SOSG
    from unimanip.perception.pipeline import Perception

    intr = CameraIntrinsics(64, 48, 60.0, 60.0, 31.5, 23.5)
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])  # looking straight down
    T[2, 3] = 0.45
    blank = Observation(rgb=np.zeros((48, 64, 3), np.uint8), depth=np.zeros((48, 64), np.float32),
                        intrinsics=intr, base_T_camera=T, joint_positions=np.zeros(6),
                        gripper_opening_m=0.06, base_T_tcp=np.eye(4))
    graph = SOSG()
    res = Perception("classic").perceive(blank, sosg=graph)
    assert len(graph) == 0 and not res.detections
    assert res.frame_errors and "frame 0" in res.frame_errors[0]


def _box_points(centre, extents, n=400, seed=0):
    rng = np.random.default_rng(seed)
    return np.asarray(centre) + (rng.random((n, 3)) - 0.5) * np.asarray(extents)


def test_a_whole_view_far_lower_than_a_cut_view_is_a_fragment_of_it():
    from unimanip.perception.geometry import object_geometry
    from unimanip.perception.pipeline import _fragment_of

    from unimanip.memory.sosg import SOSG

    g = SOSG()
    tall = g.add_node("bottle", np.eye(4), (0.045, 0.045, 0.13))
    rim = object_geometry(_box_points((0.0, 0.0, 0.118), (0.026, 0.012, 0.014)), table_z_m=0.11)
    body = object_geometry(_box_points((0.0, 0.0, 0.065), (0.045, 0.045, 0.13)))
    assert _fragment_of(rim, tall)          # the rim of a clear bottle seen from right above
    assert not _fragment_of(body, tall)     # the whole bottle
    low = g.add_node("cube", np.eye(4), (0.04, 0.04, 0.04))
    assert not _fragment_of(object_geometry(_box_points((0, 0, 0.005), (0.04, 0.04, 0.01))), low)
