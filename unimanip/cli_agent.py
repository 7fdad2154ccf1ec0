"""The agent's commands: ``run``, ``tools list``, ``brains list``, ``memory list|clear``,
``graph``. Registered on the main Typer app by :mod:`unimanip.cli`."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Optional

import typer
from rich.table import Table

from unimanip.cli import (
    EXIT_BAD_INPUT,
    EXIT_OK,
    EXIT_TASK_FAILED,
    brain_model_option,
    brain_option,
    brain_url_option,
    _config,
    _detector_names,
    _variation_levels,
    _robot_names,
    _seed_option,
    _size_option,
    app,
    at_least,
    not_blank,
    one_of,
    out,
    output_file,
    output_folder,
    project_check,
    says_something,
    user_errors,
)
from unimanip.errors import UniManipError

DEFAULT_SCENE = "vla12_put_orange_in_yellow_plate"

tools_app = typer.Typer(help="Registered tools (the unimanip.tools entry points).",
                        no_args_is_help=True)
brains_app = typer.Typer(help="Registered brains (the unimanip.brains entry points).",
                         no_args_is_help=True)
memory_app = typer.Typer(help="The long-term experience memory (chromadb).", no_args_is_help=True)
app.add_typer(tools_app, name="tools")
app.add_typer(brains_app, name="brains")
app.add_typer(memory_app, name="memory")


def _norm(text: str) -> str:
    return " ".join(re.sub(r"[^a-z0-9 ]", " ", text.lower()).split())


EMPTY_COMMAND = ("the command is empty: say what to do, e.g. 'put the orange in the "
                 "yellow plate' (or leave COMMAND out and give --scene NAME to run that "
                 "scene's own task)")
NO_COMMAND = ("say what to do, e.g. unimanip run 'put the orange in the yellow plate', or "
              "give --scene NAME (without a command) to run that scene's own task")


def _command_text(value: Optional[str]) -> Optional[str]:
    """The COMMAND callback: absent is allowed (the scene's own task, with --scene), but
    an empty, blank or punctuation-only command is never a task."""
    if value is not None and not says_something(value):
        raise typer.BadParameter(f"got {value!r}; {EMPTY_COMMAND}")
    return value


def _variant(value: str) -> None:
    from unimanip.agent.config import AgentConfig

    AgentConfig.for_variant(value)


def _faults(value: str) -> None:
    from unimanip.sim.faults import parse_faults

    if not says_something(value):
        raise UniManipError(f"got {value!r}; name the faults (e.g. grasp_slip, comma-"
                            "separated) or leave the option out")
    parse_faults(value)


def scene_for(command: Optional[str], scene: Optional[str]):
    """The scene to run in: the given one, else the named scene whose task is this
    command, else the default scene. No command means the given scene's own task; an
    empty one is never a task (the episode would take it for the scene's)."""
    if command is not None and not says_something(command):
        raise UniManipError(EMPTY_COMMAND)
    if command is None and scene is None:
        raise UniManipError(NO_COMMAND)
    from unimanip.sim.scene import load_scene, named_scenes

    if scene is not None:
        return load_scene(scene)
    for name, sc in sorted(named_scenes().items()):
        if _norm(sc.command) == _norm(command):
            return sc
    return load_scene(DEFAULT_SCENE)


class _Progress:
    """Live lines for each node visit (rich)."""

    def __init__(self, quiet: bool) -> None:
        self.quiet = quiet

    def __call__(self, node: str, e: dict) -> None:
        if self.quiet:
            return
        t = f"[dim]{e.get('t_wall_s', 0):6.1f}s[/]"
        if node == "perceive":
            gt = " [yellow](oracle: simulator ground truth)[/]" if e.get("ground_truth") else ""
            out.print(f"{t} [bold cyan]perceive[/] {e['objects']} objects from {e['frames']} "
                      f"wrist views ({e['backend']}){gt}", highlight=False)
        elif node == "plan":
            if e.get("ok"):
                out.print(f"{t} [bold cyan]plan[/] {len(e['ops'])} operations "
                          "(operational graph: move_to = transit edge e_ij, operate = self-loop e_ii)",
                          highlight=False)
                for i, op in enumerate(e["ops"]):
                    out.print(f"         {i + 1}. {op}", highlight=False)
            else:
                out.print(f"{t} [bold cyan]plan[/] [red]{e.get('refusal') or e.get('error')}[/]",
                          highlight=False)
        elif node == "act":
            r = e["result"]
            mark = "[green]done[/]" if r["ok"] else f"[red]{r['failure'] or 'failed'}[/]"
            out.print(f"{t} [bold cyan]act[/] {e['op']}: {mark} {'' if r['ok'] else r['message']}",
                      highlight=False)
        elif node == "verify":
            v = e["verdict"]
            checks = ", ".join(f"{k} {'ok' if ok else 'NO'}" for k, ok in v["checks"].items())
            colour = "green" if v["success"] else "red"
            out.print(f"{t} [bold cyan]verify[/] [{colour}]E_t={int(v['success'])}[/] ({checks})",
                      highlight=False)
        elif node == "reflect":
            out.print(f"{t} [bold magenta]reflect[/] {e.get('diagnosis', '')} -> "
                      f"[bold]{e.get('action')}[/] {'; '.join(e.get('repair') or [])}  "
                      f"[dim]{e.get('explanation', '')}[/]", highlight=False)


@app.command("run")
@user_errors
def run(command: Optional[str] = typer.Argument(
            None, help="What to do, e.g. 'put the orange in the yellow plate'. Leave it out "
            "(with --scene) to run that scene's own task.", metavar="COMMAND",
            callback=_command_text),
        scene: Optional[str] = typer.Option(None, help="Named scene or .yaml file (default: the "
                                            "scene whose task is COMMAND, else "
                                            f"{DEFAULT_SCENE}).",
                                            callback=not_blank("give a named scene (unimanip "
                                                               "scenes list) or a .yaml file")),
        robot: Optional[str] = typer.Option(None, help="Robot (a1, rm65, or a plugin).",
                                            callback=one_of(_robot_names, "robot")),
        seed: int = typer.Option(0, help="Randomisation seed (>= 0).", callback=_seed_option()),
        brain: str = brain_option(),
        brain_url: Optional[str] = brain_url_option(),
        brain_model: Optional[str] = brain_model_option(),
        perception: str = typer.Option("classic", help="Detector backend (oracle = simulator "
                                       "ground truth, evaluation only).",
                                       callback=one_of(_detector_names, "detector")),
        variant: str = typer.Option("V3", help="V1 (RIK), V2 (RIK+CFP), V3 (RIK+CFP+FDR).",
                                    callback=project_check(_variant)),
        fault: Optional[str] = typer.Option(None, help="Inject faults: grasp_slip, "
                                            "target_displaced, depth_noise_burst, "
                                            "perception_miss, tight_clearance "
                                            "(comma-separated).",
                                            callback=project_check(_faults)),
        variation: str = typer.Option("none", help="Seeded variation of the world: none "
                                      "(default), standard or wide (object sizes and colours, "
                                      "light, table, camera exposure and white balance; see "
                                      "docs/variation.md).",
                                      callback=one_of(_variation_levels, "variation level")),
        as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
        out_dir: Optional[Path] = typer.Option(None, "--out", help="Episode folder (default "
                                               "out/run).", callback=output_folder()),
        size: str = typer.Option("640x480", help="Wrist camera resolution WxH.",
                                 callback=_size_option()),
        video: bool = typer.Option(True, help="Record the episode GIF."),
        memory_dir: Optional[Path] = typer.Option(None, help="Experience memory folder.",
                                                  callback=output_folder()),
        memory: bool = typer.Option(True, help="Use the long-term experience memory.")) -> None:
    """One episode: perceive, plan, act, verify, reflect, in the simulator; judged by physics.

    Without COMMAND, --scene names the task: the scene's own (a chain scene's whole chain).
    """
    from unimanip.agent.config import AgentConfig
    from unimanip.sim.agent_episode import run_agent_episode

    if command is not None and brain == "rule":
        # What the text alone refuses is refused before a world is built or scanned.
        from unimanip.agent.brains.rule import RuleBrain

        refusal = RuleBrain().read_text(command)
        if refusal:
            if as_json:   # the episode's keys, for scripts that read every run the same way
                print(json.dumps({"command": command, "status": "refused", "success": False,
                                  "judged": False, "judge": None, "message": refusal,
                                  "plan": [], "nodes_visited": [], "reflections": [],
                                  "moved": False, "wall_time_s": 0.0}))
                raise typer.Exit(EXIT_BAD_INPUT)
            raise UniManipError(f"refused: {refusal}")
    sc = scene_for(command, scene)
    acfg = AgentConfig.for_variant(variant, seed=seed, memory=memory)
    brain_kwargs = {}
    if brain == "openai":
        brain_kwargs = {k: v for k, v in (("base_url", brain_url), ("model", brain_model)) if v}
    elif brain == "hf" and brain_model:
        brain_kwargs = {"model_path": brain_model}
    sim_cfg = _config(size).model_copy(update={"variation": variation})
    if fault:
        from unimanip.sim.faults import parse_faults

        sim_cfg = sim_cfg.model_copy(update={"faults": parse_faults(fault)})
    folder = out_dir or Path("out/run")
    # No command: the scene's own task (None tells the episode so: a chain runs as a chain).
    judged = command is None or _norm(command) == _norm(sc.command)
    if not as_json:
        out.print(f"[bold]{command or sc.command}[/] in scene [bold]{sc.name}[/] (seed {seed}, "
                  f"variant {acfg.variant}, brain {brain}, perception {perception}"
                  + (f", fault {fault}" if fault else "")
                  + (f", variation {variation}" if variation != "none" else "") + ")",
                  highlight=False)
    ep = run_agent_episode(sc, command=command, seed=seed, robot=robot, brain=brain,
                           brain_kwargs=brain_kwargs, perception=perception, variant=variant,
                           sim_config=sim_cfg, agent_config=acfg, out_dir=folder,
                           record_video=video, memory_dir=memory_dir, use_memory=memory,
                           on_event=_Progress(as_json))
    success = ep.success if judged else ep.status == "succeeded"
    if as_json:
        d = ep.to_dict()
        d["judged"] = judged
        if not judged:
            d["judge"] = None
        d["success"] = success
        print(json.dumps(d, default=str))
    else:
        if judged:
            j = ep.judge
            colour = "green" if j.success else "red"
            out.print(f"[bold]judge[/] (physics): [{colour}]{'success' if j.success else 'failure'}"
                      f"[/] ({j.reason})", highlight=False)
        else:
            out.print(f"[yellow]not judged[/]: the scene's task is '{sc.command}'; the agent "
                      f"reports {ep.status}", highlight=False)
        out.print(f"agent: {ep.status}: {ep.message}  [dim]({ep.wall_time_s:.1f} s wall, "
                  f"{ep.sim_time_s:.1f} s robot time)[/]", highlight=False)
        files = sorted(f.name for f in folder.iterdir() if f.is_file()) if folder.exists() else []
        out.print(f"episode folder: [bold]{folder}[/] ({', '.join(files)})", highlight=False)
    if ep.status in ("refused",) or (ep.status == "failed" and not ep.moved):
        raise typer.Exit(EXIT_BAD_INPUT)
    raise typer.Exit(EXIT_OK if success else EXIT_TASK_FAILED)


@app.command("graph")
@user_errors
def graph(out_png: Path = typer.Option(Path("out/alg.png"), "--out", help="PNG to write.",
                                       callback=output_file(".png")),
          mermaid: bool = typer.Option(False, help="Print the mermaid text instead.")) -> None:
    """The Agent Logic Graph's topology: five nodes and their (conditional) edges."""
    from unimanip.agent.render import alg_mermaid, render_alg

    from unimanip.agent.graph import topology

    compiled = topology()
    if mermaid:
        print(alg_mermaid(compiled))
        return
    render_alg(compiled, out_png)
    out.print(f"wrote {out_png}")


@tools_app.command("list")
@user_errors
def tools_list(as_json: bool = typer.Option(False, "--json", help="Print JSON (with schemas)."),
               robot: str = typer.Option("a1", help="Which robot's toolset to mark.",
                                         callback=one_of(_robot_names, "robot"))) -> None:
    """Tools from the ``unimanip.tools`` entry points, with their argument schemas."""
    from unimanip.errors import PluginError
    from unimanip.tools.registry import TOOLS, get_tool

    rows = []
    for name in TOOLS.names():
        try:
            tool = get_tool(name)
            spec = tool.spec()
            rows.append({"name": name, "description": spec.description,
                         "parameters": spec.parameters, "origin": TOOLS.origin(name),
                         "error": None})
        except PluginError as exc:
            rows.append({"name": name, "description": "", "parameters": {},
                         "origin": TOOLS.origin(name), "error": str(exc)})
    if as_json:
        print(json.dumps(rows, indent=2))
        return
    table = Table(title="tools")
    for col in ("name", "arguments", "origin", "description"):
        table.add_column(col, overflow="fold")
    for r in rows:
        args = ", ".join(r["parameters"].get("properties", {})) if not r["error"] else "-"
        table.add_row(r["name"], args, r["origin"], r["error"] or r["description"])
    out.print(table)


@brains_app.command("list")
@user_errors
def brains_list() -> None:
    """Brains from the ``unimanip.brains`` entry points."""
    from unimanip.agent.brains.registry import BRAINS

    table = Table(title="brains")
    table.add_column("name")
    table.add_column("origin")
    for name in BRAINS.names():
        table.add_row(name, BRAINS.origin(name))
    out.print(table)


@memory_app.command("list")
@user_errors
def memory_list(limit: int = typer.Option(20, help="How many, newest first (>= 0).",
                                          callback=at_least(0, "the number of entries")),
                memory_dir: Optional[Path] = typer.Option(None, help="Memory folder (must "
                                                          "exist).", exists=True,
                                                          file_okay=False),
                as_json: bool = typer.Option(False, "--json", help="Print JSON.")) -> None:
    """The stored reflections: task, op, diagnosis, repair, outcome."""
    from unimanip.memory.experience import ExperienceStore

    store = ExperienceStore(memory_dir)
    items = store.list(limit=limit)
    if as_json:
        print(json.dumps([e.model_dump() for e in items], indent=1))
        return
    table = Table(title=f"experience memory ({store.count()} entries, {store.path})")
    for col in ("outcome", "diagnosis", "op", "repair", "task"):
        table.add_column(col, overflow="fold")
    for e in items:
        table.add_row(e.outcome, e.diagnosis, e.op, e.repair, e.task)
    out.print(table)


@memory_app.command("clear")
@user_errors
def memory_clear(memory_dir: Optional[Path] = typer.Option(None, help="Memory folder (must "
                                                           "exist).", exists=True,
                                                           file_okay=False),
                 yes: bool = typer.Option(False, "--yes", help="Do not ask.")) -> None:
    """Delete every stored reflection."""
    from unimanip.memory.experience import ExperienceStore

    store = ExperienceStore(memory_dir)
    if not yes and not typer.confirm(f"delete {store.count()} entries in {store.path}?"):
        raise typer.Exit(EXIT_TASK_FAILED)
    n = store.clear()
    out.print(f"removed {n} entries from {store.path}")

