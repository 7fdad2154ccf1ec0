"""Every registered tool: a valid schema a brain can read, typed errors for bad arguments,
and no robot motion on invalid input; the operate increment against hand computation."""

import math

import numpy as np
import pytest
from pydantic import BaseModel

from unimanip.tools.base import Tool, ToolArgumentError, ToolContext
from unimanip.tools.motion_support import MotionService
from unimanip.tools.operate import increment
from unimanip.tools.registry import TOOLS, get_tool, toolset

BAD_ARGUMENTS = [None, [], "move", {"no_such_field": 1}, {"node": 3.5, "t": "up"}]


def _ctx(body, sosg):
    return ToolContext(body=body, kinematics=body.kin, planner=MotionService(body.kin), sosg=sosg)


@pytest.mark.parametrize("name", TOOLS.names())
def test_tool_has_a_schema_a_brain_can_read(name):
    tool = get_tool(name)
    assert isinstance(tool, Tool) and tool.name == name
    spec = tool.spec()
    assert spec.description and len(spec.description) > 20
    assert spec.parameters["type"] == "object" and spec.parameters["properties"]
    assert issubclass(tool.Args, BaseModel)


@pytest.mark.parametrize("name", TOOLS.names())
@pytest.mark.parametrize("args", BAD_ARGUMENTS)
def test_bad_arguments_are_typed_errors_and_nothing_moves(name, args, body, scene_graph):
    tool = get_tool(name)
    with pytest.raises(ToolArgumentError) as info:
        tool.prepare(args, _ctx(body, scene_graph))
    assert name in str(info.value)
    assert not body.moved


def test_move_to_refuses_unknown_nodes_and_objects_too_wide(body, scene_graph):
    tool = get_tool("move_to")
    ctx = _ctx(body, scene_graph)
    with pytest.raises(ToolArgumentError, match="no node 'banana_1'.*orange_1"):
        tool.prepare({"node": "banana_1", "grasp": True}, ctx)
    with pytest.raises(ToolArgumentError, match="gripper opens"):
        tool.prepare({"node": "plate_1", "grasp": True}, ctx)
    assert not body.moved


def test_release_without_holding_fails_without_motion(body, scene_graph):
    tool = get_tool("move_to")
    ctx = _ctx(body, scene_graph)
    result = tool.run(tool.prepare({"node": "plate_1", "release": True}, ctx), ctx)
    assert not result.ok and result.failure == "not_holding" and not body.moved


def test_fixed_arm_gets_the_two_fixed_tools(body):
    tools = set(toolset(body))
    assert {"move_to", "operate"} <= tools and "navigate" not in tools


class _MobileBody:
    """A recording body on a planar base that integrates its drive commands."""

    def __init__(self, body):
        from unimanip.embodiment import Odometry

        self.inner, self.odo = body, Odometry()
        self.spec = body.spec

    is_mobile = True

    def __getattr__(self, name):
        return getattr(self.inner, name)

    def drive(self, v_mps, omega_radps, duration_s):
        from unimanip.embodiment import Odometry

        o = self.odo
        yaw = o.yaw_rad + omega_radps * duration_s
        self.odo = Odometry(o.x_m + v_mps * duration_s * math.cos(o.yaw_rad),
                            o.y_m + v_mps * duration_s * math.sin(o.yaw_rad), yaw)
        return self.odo

    def odometry(self):
        return self.odo


def test_a_mobile_base_gets_navigate_and_docks(body, scene_graph):
    mobile = _MobileBody(body)
    tools = toolset(mobile)
    assert {"move_to", "operate", "navigate"} <= set(tools)
    ctx = _ctx(mobile, scene_graph)
    plate = scene_graph.get("plate_1").position_m
    result = tools["navigate"].run(tools["navigate"].prepare(
        {"node": "plate_1", "d_goal_m": 0.2}, ctx), ctx)
    assert result.ok, result.message
    now = scene_graph.get("plate_1").position_m
    assert np.hypot(*now[:2]) == pytest.approx(0.2, abs=0.01)
    assert abs(now[1]) < 0.01  # faces it
    assert np.hypot(*plate[:2]) == pytest.approx(result.data["d_obj_m"])


def test_increment_in_base_and_ee_frames():
    T = np.eye(4)
    T[:3, :3] = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]])  # tcp turned 90 deg about z
    T[:3, 3] = [0.3, 0.1, 0.2]
    base = increment(T, "base", (0.1, 0, 0), (0, 0, 0))
    ee = increment(T, "ee", (0.1, 0, 0), (0, 0, 0))
    assert np.allclose(base[:3, 3], [0.4, 0.1, 0.2])  # along base x
    assert np.allclose(ee[:3, 3], [0.3, 0.2, 0.2])    # along the tcp's x = base y
    yawed = increment(T, "base", (0, 0, 0), (0, 0, math.pi / 2))
    assert np.allclose(yawed[:3, 3], T[:3, 3])         # turns about the tcp, not the origin
    assert np.allclose(yawed[:3, 0], [-1, 0, 0], atol=1e-9)


def test_operate_moves_the_tcp_by_the_increment(body, scene_graph):
    tool = get_tool("operate")
    ctx = _ctx(body, scene_graph)
    before = body.observe().base_T_tcp
    result = tool.run(tool.prepare({"frame": "base", "t": [0.0, 0.0, 0.03]}, ctx), ctx)
    assert result.ok
    after = body.observe().base_T_tcp
    assert np.allclose(after[:3, 3] - before[:3, 3], [0, 0, 0.03], atol=0.01)
