"""Run one agent episode in the simulator, judge it from physics, write its folder.

The simulator side builds the world, the Embodiment and the perception backend (the
``oracle`` backend needs the simulated body), hands them to the agent -- which sees
only the Embodiment -- and afterwards judges success from the physics state
(:func:`unimanip.sim.judge.judge`), never from the agent's own verdict.

The episode folder (``out_dir``) holds ``trace.json`` (command, plan, trace H_t,
reflections, judge, timings), ``episode.gif`` (third-person and wrist views),
``sosg.png`` (the final scene graph), ``alg.png`` + ``alg.mmd`` (the Agent Logic Graph),
``plan.png`` (the plan as an operational graph), ``occupancy.png`` / ``esdf.png`` (of
the frame the last motion planned with) and ``checkpoints.sqlite`` (langgraph's
checkpoints of every node, for inspection and resume).
"""

from __future__ import annotations

import json
import logging
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Optional, Sequence

from unimanip.agent.config import AgentConfig
from unimanip.agent.graph import Agent
from unimanip.sim.config import SimConfig
from unimanip.sim.embodiment import SimEmbodiment
from unimanip.sim.judge import JudgeResult, judge, judge_step
from unimanip.sim.scene import Scene, TaskFamily
from unimanip.sim.world import SimWorld

from unimanip.serialise import json_default

log = logging.getLogger(__name__)

JUDGE_SETTLE_S = 1.0
"""Simulated time the scene is left to come to rest after the agent stops and before the
physics judge looks, seconds (the oracle episodes' scenes are at rest by construction)."""


@dataclass
class AgentEpisode:
    scene: str
    seed: int
    robot: str
    command: str
    brain: str
    perception: str
    variant: str
    faults: list[str]
    success: bool
    """The judge's verdict from physics."""
    judge: JudgeResult
    status: str
    """What the agent believes: succeeded / failed / refused / interrupted."""
    message: str
    plan: list[dict[str, Any]]
    nodes_visited: list[str]
    reflections: list[dict[str, Any]]
    wall_time_s: float
    sim_time_s: float
    timings_ms: dict[str, float] = field(default_factory=dict)
    overhead_ms_per_node: float = 0.0
    """The agent's own time per node visit (:meth:`Agent.overhead_ms_per_node`)."""
    fault_log: list[dict[str, Any]] = field(default_factory=list)
    """What the simulator injected (simulator side; the agent never saw it)."""
    perturbation_log: dict[str, Any] = field(default_factory=dict)
    """The drawn calibration error and friction factors (simulator side; never seen by
    the agent): ``SimWorld.perturbation_log``."""
    ground_truth_perception: bool = False
    out_dir: Optional[str] = None
    trace: list[dict[str, Any]] = field(default_factory=list)

    @property
    def moved(self) -> bool:
        return any(e.get("node") == "act" and e.get("result", {}).get("moved")
                   for e in self.trace)

    def to_dict(self, with_trace: bool = False) -> dict[str, Any]:
        d = {"scene": self.scene, "seed": self.seed, "robot": self.robot,
             "command": self.command, "brain": self.brain, "perception": self.perception,
             "ground_truth_perception": self.ground_truth_perception,
             "variant": self.variant, "faults": self.faults, "success": self.success,
             "judge": self.judge.to_dict(), "status": self.status, "message": self.message,
             "plan": [_op_text(o) for o in self.plan], "nodes_visited": self.nodes_visited,
             "reflections": self.reflections, "wall_time_s": round(self.wall_time_s, 3),
             "sim_time_s": round(self.sim_time_s, 3),
             "timings_ms": {k: round(v, 2) for k, v in self.timings_ms.items()},
             "overhead_ms_per_node": round(self.overhead_ms_per_node, 3),
             "fault_log": self.fault_log, "perturbation_log": self.perturbation_log,
             "out_dir": self.out_dir}
        if with_trace:
            d["trace"] = self.trace
        return d


def run_agent_episode(scene: Scene, command: Optional[str] = None, seed: int = 0,
                      robot: Optional[str] = None, brain: str = "rule",
                      brain_kwargs: Optional[dict] = None, perception: str = "classic",
                      variant: str = "V3", faults: Sequence[str] | str = (),
                      sim_config: Optional[SimConfig] = None,
                      agent_config: Optional[AgentConfig] = None,
                      out_dir: Optional[Path] = None, record_video: bool = True,
                      memory_dir: Optional[Path] = None, use_memory: bool = True,
                      on_event: Optional[Callable[[str, dict], None]] = None,
                      on_agent: Optional[Callable[[Agent], None]] = None) -> AgentEpisode:
    """One episode of ``command`` (the scene's own by default) with the agent; judged.

    Raises the project's errors (unknown brain, bad fault, bad variant) before the
    world is built; KeyboardInterrupt stops the episode cleanly, keeps the trace and
    re-raises after the folder is written.
    """
    from unimanip.agent.brains.registry import get_brain
    from unimanip.perception.pipeline import Perception

    start = time.perf_counter()
    from unimanip.sim.faults import parse_faults

    cfg = sim_config or SimConfig()
    if faults:
        cfg = cfg.model_copy(update={"faults": parse_faults(faults)})
    acfg = agent_config or AgentConfig.for_variant(variant, seed=seed)
    the_brain = get_brain(brain, **(brain_kwargs or {}))
    memory = None
    if use_memory and acfg.memory:
        from unimanip.memory.experience import ExperienceStore

        memory = ExperienceStore(memory_dir)
    # A chain scene run with its own command is the chain, one instruction at a time.
    run_chain = command is None and scene.task.family is TaskFamily.CHAIN
    command = command or scene.command
    out = Path(out_dir) if out_dir is not None else None
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    interrupted = False
    with SimWorld(scene, seed=seed, config=cfg, robot=robot) as world:
        body = SimEmbodiment(world)
        kwargs = {"body": body} if perception == "oracle" else {}
        pipeline = Perception(perception, **kwargs)
        recorder = None
        if out is not None and record_video:
            from unimanip.sim.render import VideoRecorder

            recorder = VideoRecorder(world, world.camera_link)
        agent = Agent(body, the_brain, pipeline, acfg, memory=memory,
                      checkpoint_path=(out / "checkpoints.sqlite") if out is not None else None,
                      on_event=on_event)
        # The table box the command's named regions split: a task parameter of the scene
        # (its workspace, else its placement region), not the ground truth of any object.
        from unimanip.tools.regions import Workspace

        agent.ctx.workspace = Workspace.from_box(scene.workspace_region)
        if on_agent is not None:
            on_agent(agent)
        t0 = world.sim_time_s
        try:
            if run_chain:
                state = _run_chain(world, agent, scene)
            else:
                state = agent.run(command)
        except KeyboardInterrupt:
            interrupted = True
            state = dict(agent.last_state() or {})
            state.update(status="interrupted", message="stopped by the user (Ctrl-C); the "
                         f"trace up to the last finished node is kept (run {agent.thread_id})")
        # Judge the scene at rest, not mid-fall: a released object may still be dropping
        # into its container when an open-loop agent stops. Robot time, not the agent's.
        sim_end = world.sim_time_s
        world.settle(JUDGE_SETTLE_S)
        verdict = judge(world)
        episode = AgentEpisode(
            scene=scene.name, seed=seed, robot=world.spec.name, command=command,
            brain=brain, perception=perception, variant=acfg.variant,
            faults=[f.kind for f in cfg.faults], success=verdict.success, judge=verdict,
            status=state.get("status", "failed"), message=state.get("message", ""),
            plan=state.get("plan", []), nodes_visited=state.get("nodes_visited", []),
            reflections=state.get("reflections", []),
            wall_time_s=time.perf_counter() - start, sim_time_s=sim_end - t0,
            timings_ms=dict(agent.timings_ms),
            overhead_ms_per_node=agent.overhead_ms_per_node(),
            fault_log=list(getattr(world, "fault_log", [])),
            perturbation_log=dict(getattr(world, "perturbation_log", {})),
            ground_truth_perception=pipeline.ground_truth,
            out_dir=str(out) if out is not None else None, trace=state.get("trace", []))
        if out is not None:
            _write_folder(out, episode, agent, state, recorder)
        agent.close()
    if interrupted:
        raise KeyboardInterrupt
    return episode


def _run_chain(world: SimWorld, agent: Agent, scene: Scene) -> dict:
    """A chain's steps one instruction at a time (CALVIN's protocol): each is judged
    from physics when the agent stops (after the settle), and the chain ends at the
    first step that fails. Returns one state: the steps' plans, traces and reflections
    in order, the last step's status."""
    merged: dict[str, Any] = {"plan": [], "trace": [], "reflections": [], "nodes_visited": []}
    state: dict[str, Any] = {}
    for k, step in enumerate(scene.task.chain):
        world.begin_step()
        state = dict(agent.run(step.command))
        for key in merged:
            merged[key] += list(state.get(key) or [])
        world.settle(JUDGE_SETTLE_S)
        verdict = judge_step(world, k)
        log.info("chain step %d/%d %r: %s", k + 1, len(scene.task.chain), step.command,
                 verdict.reason)
        if not verdict.success:
            break
    return {**state, **merged}


def _write_folder(out: Path, episode: AgentEpisode, agent: Agent, state: dict,
                  recorder) -> None:
    from unimanip.agent.render import alg_mermaid, render_alg, render_plan
    from unimanip.memory.sosg_render import render_sosg

    data = episode.to_dict(with_trace=True)
    data["thread_id"] = getattr(agent, "thread_id", None)
    data["sosg"] = state.get("sosg", {})
    (out / "trace.json").write_text(json.dumps(data, indent=1, default=json_default))
    pictures = {}
    try:
        pictures["sosg"] = str(render_sosg(agent.sosg, out / "sosg.png",
                                           title=f"SOSG after: {episode.command}"))
        pictures["alg"] = str(render_alg(agent.graph, out / "alg.png"))
        (out / "alg.mmd").write_text(alg_mermaid(agent.graph))
        if episode.plan:
            pictures["plan"] = str(render_plan(episode.plan, out / "plan.png", episode.trace))
        pictures.update(_motion_pictures(out, agent))
        if recorder is not None:
            pictures["video"] = str(recorder.save(out / "episode.gif"))
    except Exception as exc:  # pictures are for people; a failure must not lose the trace
        log.warning("could not draw every picture: %s", exc)
    (out / "pictures.json").write_text(json.dumps(pictures, indent=1))


def _motion_pictures(out: Path, agent: Agent) -> dict[str, str]:
    if not agent.ctx.frames or not agent.motion.collision_free:
        return {}
    from unimanip.motion.esdf import compute_esdf
    from unimanip.motion.viz import plot_esdf_slice, plot_occupancy

    occ = agent.motion.occupancy(agent.ctx.frames[-1])
    phi = compute_esdf(occ)
    return {"occupancy": str(plot_occupancy(occ, out / "occupancy.png")),
            "esdf": str(plot_esdf_slice(phi, occ.grid, out / "esdf.png", z_m=0.1))}


def _op_text(raw: dict) -> dict:
    return {"tool": raw.get("tool"), "args": raw.get("args", {}),
            "expect": [e.get("kind") + (f" {e.get('subject')}" if e.get("subject") else "")
                       + (f" {e.get('reference')}" if e.get("reference") else "")
                       for e in raw.get("expect", [])]}
