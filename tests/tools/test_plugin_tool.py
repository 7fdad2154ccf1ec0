"""A third-party tool registered by an entry point: listed by the CLI, in the brain's tool
schema, and run by the agent."""

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

PLUGIN = textwrap.dedent('''
    from pydantic import BaseModel, Field
    from unimanip.tools.base import Tool, ToolResult

    class WaveArgs(BaseModel):
        times: int = Field(2, ge=1, le=5, description="How often to open and close.")

    class Wave(Tool):
        name = "wave"
        description = "Open and close the gripper a few times to greet someone."
        Args = WaveArgs

        def run(self, args, ctx):
            for _ in range(args.times):
                ctx.body.set_gripper(0.0)
                ctx.body.set_gripper(ctx.body.spec.gripper_max_width_m)
            return ToolResult(True, f"waved {args.times} times", moved=True)
''')


@pytest.fixture
def plugin_dir(tmp_path, monkeypatch):
    pkg = tmp_path / "unimanip_wave_plugin"
    pkg.mkdir()
    (pkg / "__init__.py").write_text(PLUGIN)
    dist = tmp_path / "unimanip_wave_plugin-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: unimanip-wave-plugin\n"
                                   "Version: 0.1\n")
    (dist / "entry_points.txt").write_text("[unimanip.tools]\nwave = unimanip_wave_plugin:Wave\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    return tmp_path


def test_plugin_is_listed_by_the_cli(plugin_dir):
    env = {**os.environ, "PYTHONPATH": str(plugin_dir)}
    exe = Path(sys.executable).parent / "unimanip"  # the installed console script
    proc = subprocess.run([str(exe), "tools", "list", "--json"],
                          capture_output=True, text=True, env=env, timeout=120)
    assert proc.returncode == 0, proc.stderr
    rows = {r["name"]: r for r in json.loads(proc.stdout)}
    assert {"move_to", "operate", "wave"} <= set(rows)
    assert rows["wave"]["parameters"]["properties"]["times"]["maximum"] == 5
    assert "unimanip_wave_plugin" in rows["wave"]["origin"]


def test_plugin_reaches_the_brain_and_runs(plugin_dir, body, scene_graph, no_perception,
                                           monkeypatch):
    from unimanip.agent.config import AgentConfig
    from unimanip.agent.graph import Agent
    from unimanip.agent.ops import Plan, Reflection
    from unimanip.registry import Registry
    from unimanip.tools import registry

    monkeypatch.setattr(registry, "TOOLS", Registry("unimanip.tools", kind="tool"))
    seen = {}

    class Brain:
        name = "scripted"

        def plan(self, request):
            seen["tools"] = [t.name for t in request.tools]
            return Plan(ops=[{"tool": "wave", "args": {"times": 3}}])

        def verify(self, request):
            return request.evidence

        def reflect(self, request):
            return Reflection(diagnosis="unknown", action="give_up")

    agent = Agent(body, Brain(), no_perception, AgentConfig(memory=False))
    agent.sosg.__dict__.update(scene_graph.__dict__)
    monkeypatch.setattr(agent, "_scan", lambda: 0)
    state = agent.run("wave hello")
    assert "wave" in seen["tools"]
    assert state["status"] == "succeeded", state["message"]
    assert body.gripper_commands == 6
