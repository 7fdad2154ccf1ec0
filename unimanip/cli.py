"""The ``unimanip`` command line (Typer; rich output lives here and only here).

Exit codes: 0 success, 1 the task failed, 2 bad input (unknown scene, malformed file,
invalid option). A user's mistake gets a one-line reason, never a traceback.
"""

from __future__ import annotations

import functools
import json
import logging
import os
import sys
from pathlib import Path
from typing import Optional

import typer
from rich.markup import escape
from rich.console import Console
from rich.table import Table

from unimanip.errors import UniManipError

EXIT_OK, EXIT_TASK_FAILED, EXIT_BAD_INPUT = 0, 1, 2

app = typer.Typer(help="UniManip: zero-shot manipulation through an Agentic Operational Graph.",
                  no_args_is_help=True, add_completion=False, pretty_exceptions_enable=False)
scenes_app = typer.Typer(help="List and look at the named scenes.", no_args_is_help=True)
sim_app = typer.Typer(help="Run the simulator directly (scripted oracle).", no_args_is_help=True)
robots_app = typer.Typer(help="Registered robots.", no_args_is_help=True)
app.add_typer(scenes_app, name="scenes")
app.add_typer(sim_app, name="sim")
app.add_typer(robots_app, name="robots")

out = Console()
err = Console(stderr=True)


def user_errors(fn):
    """Turn the project's own errors into a one-line message and exit code 2."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except UniManipError as exc:
            # The message is text, not markup: "-e '.[ray]'" must print as written.
            err.print(f"[bold red]error:[/] {escape(str(exc))}", highlight=False, soft_wrap=True)
            raise typer.Exit(EXIT_BAD_INPUT) from None
        except KeyboardInterrupt:
            err.print("[yellow]interrupted[/]")
            raise typer.Exit(130) from None

    return wrapper


# -- option checks -----------------------------------------------------------------------
# Typer option callbacks: a bad value stops the command while its options are parsed,
# before any world is built, with exit code 2 and "Invalid value for '--opt': got X; what
# is allowed". Checks that need two options together raise UniManipError in the command
# (user_errors turns it into exit code 2).


def option_check(test):
    """An option callback from ``test(value) -> None or the reason it is wrong`` (a list
    option's values are checked one by one; an absent option is not checked)."""

    def callback(ctx: typer.Context, value):
        if value is None or ctx.resilient_parsing:
            return value
        for v in (value if isinstance(value, (list, tuple)) else [value]):
            reason = test(v)
            if reason:
                raise typer.BadParameter(reason)
        return value

    return callback


def at_least(lo, what: str):
    """A number that must be ``>= lo``."""
    return option_check(lambda v: None if v >= lo else f"got {v}; {what} must be at least {lo}")


def between(lo, hi, what: str):
    """A number in ``[lo, hi]``."""
    return option_check(lambda v: None if lo <= v <= hi else
                        f"got {v}; {what} must be between {lo} and {hi}")


def says_something(text: str) -> bool:
    """Whether ``text`` has a letter or digit in it (not empty, blank or punctuation)."""
    return any(ch.isalnum() for ch in text)


def not_blank(what: str):
    """Text that must say something; ``what`` says what to give instead."""
    return option_check(lambda v: None if says_something(v) else f"got {v!r}; {what}")


def one_of(names, kind: str):
    """A name from ``names()`` (a registry's, looked up only when the option is used)."""

    def test(v):
        known = list(names())
        return None if v in known else f"unknown {kind} {v!r}; known {kind}s: {', '.join(known)}"

    return option_check(test)


def project_check(validate):
    """A value the project's own ``validate(value)`` accepts (its UniManipError is the reason)."""

    def test(v):
        try:
            validate(v)
        except UniManipError as exc:
            return str(exc)
        return None

    return option_check(test)


def _path_problem(p: Path, folder: bool) -> Optional[str]:
    """Why ``p`` cannot be written as a folder (or a file), or None."""
    try:
        if p.exists():
            if folder and not p.is_dir():
                return f"{p} is a file; give a folder"
            if not folder and p.is_dir():
                return f"{p} is a folder; give a file name"
            return None if os.access(p, os.W_OK) else f"{p} is not writable"
        parent = next(a for a in p.parents if a.exists())
    except OSError as exc:
        return f"cannot use {p}: {exc.strerror or exc}"
    if not parent.is_dir():
        return f"{parent} is a file, so {p} cannot be created; give another path"
    if not os.access(parent, os.W_OK | os.X_OK):
        return f"{parent} is not writable, so {p} cannot be created; give another path"
    return None


def output_folder():
    """A folder to write into (created if missing)."""
    return option_check(lambda p: _path_problem(p, folder=True))


def output_file(suffix: str):
    """A file to write, named ``*<suffix>`` (its folders are created if missing)."""

    def test(p: Path):
        if p.suffix.lower() != suffix:
            return f"got {str(p)!r}; give a {suffix} file name"
        return _path_problem(p, folder=False)

    return option_check(test)


def _seed_option():
    return at_least(0, "a seed")


def _robot_names():
    from unimanip.robots import ROBOTS

    return ROBOTS.names()


def _detector_names():
    from unimanip.perception.registry import DETECTORS

    return DETECTORS.names()


def _variation_levels() -> tuple[str, ...]:
    from unimanip.sim.evaluation import VARIATION_LEVELS

    return VARIATION_LEVELS


def _brain_names():
    from unimanip.agent.brains.registry import BRAINS

    return BRAINS.names()


def brain_option():
    """``--brain``, shared by run, eval and eval-prompts."""
    return typer.Option("rule", help="Brain: rule (offline default), openai, hf, or a plugin.",
                        callback=one_of(_brain_names, "brain"))


def brain_url_option():
    return typer.Option(None, help="openai brain: server base URL.",
                        callback=not_blank("give the server's base URL, e.g. "
                                           "http://localhost:8000/v1"))


def brain_model_option():
    return typer.Option(None, help="openai: model name; hf: model path.",
                        callback=not_blank("give a model name or path"))


@app.callback()
def _root(verbose: bool = typer.Option(False, "--verbose", "-v", help="Log progress to stderr.")) -> None:
    logging.basicConfig(level=logging.INFO if verbose else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")


MAX_IMAGE_SIDE = 4096


def _image_size(size: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in size.lower().split("x"))
        if w < 32 or h < 24 or max(w, h) > MAX_IMAGE_SIDE:
            raise ValueError
        return w, h
    except ValueError:
        raise UniManipError(f"got {size!r}; --size is WxH like 640x480, at least 32x24 and "
                            f"at most {MAX_IMAGE_SIDE} a side") from None


def _size_option():
    """The --size callback: WxH, at least 32x24."""
    return project_check(_image_size)


def _config(size: str = "640x480", noise: bool = True):
    from unimanip.sim.config import SimConfig

    w, h = _image_size(size)
    return SimConfig(wrist_width=w, wrist_height=h, depth_noise=noise)


# -- scenes ----------------------------------------------------------------------------


@scenes_app.command("list")
@user_errors
def scenes_list(as_json: bool = typer.Option(False, "--json", help="Print JSON."),
                suite: Optional[str] = typer.Option(None, help="Only this suite (vla, clutter, "
                                                    "long-horizon, cliport, cap, vima, calvin), "
                                                    "all (the paper's) or external.")) -> None:
    """Every named scene with its suite and command."""
    from unimanip.sim.evaluation import SUITE_GROUPS
    from unimanip.sim.scene import named_scenes

    wanted = None if suite is None else set(SUITE_GROUPS.get(suite, (suite,)))
    scenes = [s for s in named_scenes().values() if wanted is None or s.suite in wanted]
    if suite is not None and not scenes:
        known = sorted({s.suite for s in named_scenes().values()}) + sorted(SUITE_GROUPS)
        raise UniManipError(f"no scenes in suite {suite!r}; suites: {', '.join(known)}")
    if as_json:
        print(json.dumps([{
            "name": s.name, "suite": s.suite, "title": s.title, "task_format": s.task_format,
            "command": s.command, "family": s.task.family.value, "target": s.task.target,
            "container": s.task.container, "objects": s.task.objects,
            "distractors": s.distractors, "robot": s.robot,
        } for s in scenes], indent=2))
        return
    table = Table(title=f"{len(scenes)} named scenes")
    # The scene name is what a user copies into the next command: never cut it.
    table.add_column("scene", no_wrap=True, overflow="ignore")
    for col in ("suite", "format", "command", "distractors"):
        table.add_column(col)
    for s in scenes:
        table.add_row(s.name, s.suite, s.task_format, s.command, ", ".join(s.distractors) or "-")
    out.print(table)


@scenes_app.command("show")
@user_errors
def scenes_show(scene: str = typer.Argument(..., help="A named scene or a scene .yaml file."),
                out_path: Path = typer.Option(..., "--out", help="PNG file to write.",
                                              callback=output_file(".png")),
                seed: int = typer.Option(0, help="Randomisation seed (>= 0).",
                                         callback=_seed_option()),
                robot: Optional[str] = typer.Option(None, help="Override the scene's robot "
                                                    "(a1, rm65).",
                                                    callback=one_of(_robot_names, "robot")),
                size: str = typer.Option("640x480", help="Wrist image size WxH.",
                                         callback=_size_option())) -> None:
    """Write a picture of a scene: third-person view, wrist RGB and wrist depth."""
    from unimanip.motion.trajectory import smoothstep_move
    from unimanip.sim.embodiment import SimEmbodiment
    from unimanip.sim.render import save_scene_picture, third_person_camera
    from unimanip.sim.scene import load_scene
    from unimanip.sim.world import SimWorld

    if out_path.suffix.lower() != ".png":
        raise UniManipError(f"--out must be a .png file, got {out_path}")
    sc = load_scene(scene)
    with SimWorld(sc, seed=seed, config=_config(size), robot=robot) as world:
        body = SimEmbodiment(world)
        body.follow_joint_trajectory(smoothstep_move(world.arm_q(), world.spec.observe_q,
                                                     world.spec.velocity_limits))
        obs = body.observe()
        cam, cam_T = third_person_camera(world, 640, 480)
        save_scene_picture(out_path, cam.render_rgb(cam_T), obs.rgb, obs.depth,
                           f"{sc.name} (seed {seed}): \"{sc.command}\"")
    out.print(f"wrote [bold]{out_path}[/]")


# -- sim ---------------------------------------------------------------------------------


@sim_app.command("oracle")
@user_errors
def sim_oracle(scene: str = typer.Argument(..., help="A named scene or a scene .yaml file."),
               seed: int = typer.Option(0, help="Randomisation seed (>= 0).",
                                        callback=_seed_option()),
               robot: Optional[str] = typer.Option(None, help="Override the scene's robot "
                                                   "(a1, rm65).",
                                                   callback=one_of(_robot_names, "robot")),
               as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
               video: Optional[Path] = typer.Option(None, help="Write a GIF of the episode.",
                                                    callback=output_file(".gif")),
               size: str = typer.Option("320x240", help="Wrist image size WxH.",
                                        callback=_size_option())) -> None:
    """Solve a scene with the scripted oracle (reads ground truth) and print the judge's verdict."""
    from unimanip.sim.episode import run_oracle_episode
    from unimanip.sim.scene import load_scene

    if video is not None and video.suffix.lower() != ".gif":
        raise UniManipError(f"--video must be a .gif file, got {video}")
    sc = load_scene(scene)
    result = run_oracle_episode(sc, seed=seed, robot=robot, config=_config(size), video_path=video)
    if as_json:
        print(json.dumps(result.to_dict()))
    else:
        _print_verdict(result)
    raise typer.Exit(EXIT_OK if result.success else EXIT_TASK_FAILED)


def _print_verdict(result) -> None:
    j = result.judge
    colour = "green" if result.success else "red"
    out.print(f"[bold]{result.scene}[/] seed {result.seed} ({result.robot}, {result.agent}): "
              f"[bold {colour}]{'SUCCESS' if result.success else 'FAILED'}[/] — {j.reason}")
    table = Table(show_header=False, box=None)
    for name, ok in j.checks.items():
        table.add_row("[green]✓[/]" if ok else "[red]✗[/]", name.replace("_", " "))
    out.print(table)
    if result.failure:
        out.print(f"oracle: {result.failure}")
    out.print(f"target grasped: {j.target_grasped}; distractors grasped: "
              f"{', '.join(j.distractors_grasped) or 'none'}; "
              f"sim {result.sim_time_s:.1f} s, wall {result.wall_time_s:.1f} s")
    if result.video:
        out.print(f"video: {result.video}")


# -- robots ------------------------------------------------------------------------------


@app.command("perceive")
@user_errors
def perceive(scene: str = typer.Argument(..., help="A named scene or a scene .yaml file."),
             seed: int = typer.Option(0, help="Randomisation seed (>= 0).",
                                      callback=_seed_option()),
             query: Optional[str] = typer.Option(None, help="A referring expression to ground, "
                                                 "e.g. 'the left plate'.",
                                                 callback=not_blank(
                                                     "say what to ground, e.g. 'the left plate', "
                                                     "or leave --query out")),
             backend: str = typer.Option("classic", help="Detector backend (see DETECTORS).",
                                         callback=one_of(_detector_names, "detector")),
             as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
             out_png: Optional[Path] = typer.Option(None, "--out",
                                                    help="PNG with masks and labels.",
                                                    callback=output_file(".png")),
             graph_png: Optional[Path] = typer.Option(None, "--graph",
                                                      help="PNG of the SOSG (top-down map).",
                                                      callback=output_file(".png")),
             size: str = typer.Option("640x480", help="Wrist camera resolution WxH.",
                                      callback=_size_option())) -> None:
    """Scan the scene with the wrist camera and print the Semantic-Operational State Graph."""
    from unimanip.sim.perception_run import perceive_scene
    from unimanip.sim.scene import load_scene

    sc = load_scene(scene)
    run = perceive_scene(sc, seed=seed, backend=backend, config=_config(size))
    res = run.result
    grounding = res_g = None
    if query:
        from unimanip.perception.grounding import ground

        res_g = ground(query, res.sosg)
        grounding = res_g.to_dict()
    if out_png is not None:
        from unimanip.perception.viz import draw_detections

        draw_detections(run.frames, res, out_png, title=f"{sc.name} (seed {seed}): {backend}")
    if graph_png is not None:
        from unimanip.memory.sosg_render import render_sosg

        render_sosg(res.sosg, graph_png, title=f"{sc.name} seed {seed} ({backend})")
    if as_json:
        print(json.dumps({"scene": sc.name, "seed": seed, "backend": res.backend,
                          "ground_truth": res.ground_truth, "views": len(run.frames),
                          "sosg": json.loads(res.sosg.to_json()),
                          "query": query, "grounding": grounding,
                          "ms_per_frame": res.timings_ms.get("total", 0.0) / max(1, len(run.frames))},
                         default=float))
    else:
        if res.ground_truth:
            out.print("[bold yellow]oracle backend: simulator ground truth, for evaluation only[/]")
        out.print(f"[bold]{sc.name}[/] seed {seed}: {len(res.sosg)} objects from "
                  f"{len(run.frames)} wrist views ({res.backend})")
        out.print(res.sosg.summary_text(), highlight=False)
        if res_g is not None:
            out.print(f"[bold]{query!r}[/] -> {res_g.text()}", highlight=False)
        for f in (out_png, graph_png):
            if f is not None:
                out.print(f"wrote {f}")
    if res_g is not None and not res_g.found:
        raise typer.Exit(EXIT_TASK_FAILED)


@robots_app.command("list")
@user_errors
def robots_list(as_json: bool = typer.Option(False, "--json", help="Print JSON.")) -> None:
    """Robots registered in the ``unimanip.robots`` entry-point group."""
    from unimanip.robots import ROBOTS

    rows = []
    for name in ROBOTS.names():
        spec = ROBOTS.get(name)
        rows.append({"name": name, "title": spec.title, "dof": spec.dof, "urdf": str(spec.urdf_path),
                     "origin": ROBOTS.origin(name)})
    if as_json:
        print(json.dumps(rows, indent=2))
        return
    table = Table(title="robots")
    for col in ("name", "title", "dof", "origin"):
        table.add_column(col)
    for r in rows:
        table.add_row(r["name"], r["title"], str(r["dof"]), r["origin"])
    out.print(table)


# -- demo --------------------------------------------------------------------------------


@app.command("demo")
@user_errors
def demo(out_dir: Path = typer.Option(Path("out/demo"), "--out", help="Folder for the pictures.",
                                      callback=output_folder()),
         scene: str = typer.Option("vla12_put_orange_in_yellow_plate", help="Scene to run."),
         seed: int = typer.Option(0, help="Randomisation seed (>= 0).",
                                  callback=_seed_option())) -> None:
    """A scripted demo episode: a picture of the scene, then the oracle solving it, as a GIF."""
    from unimanip.sim.episode import run_oracle_episode
    from unimanip.sim.scene import load_scene

    load_scene(scene)  # an unknown scene stops before the folder is made
    out_dir.mkdir(parents=True, exist_ok=True)
    scenes_show(scene=scene, out_path=out_dir / "scene.png", seed=seed, robot=None, size="640x480")
    with out.status("running the scripted oracle..."):
        result = run_oracle_episode(load_scene(scene), seed=seed, config=_config("320x240"),
                                    video_path=out_dir / "episode.gif")
    (out_dir / "result.json").write_text(json.dumps(result.to_dict(), indent=2))
    _print_verdict(result)
    out.print(f"pictures in [bold]{out_dir}[/]: scene.png, episode.gif, result.json")
    raise typer.Exit(EXIT_OK if result.success else EXIT_TASK_FAILED)


# The agent's commands (run, tools, brains, memory, graph) live in their own module.
from unimanip import cli_agent  # noqa: E402,F401  (registers its commands on `app`)
from unimanip import cli_eval  # noqa: E402,F401
from unimanip import cli_prompts  # noqa: E402,F401


def main() -> None:
    """Console-script entry point."""
    try:
        app()
    except SystemExit:
        raise
    sys.exit(0)


if __name__ == "__main__":  # pragma: no cover
    # `python -m unimanip.cli`: run the imported module's app, on which cli_agent
    # registered its commands (this __main__ copy is a different module object).
    from unimanip.cli import main as _main

    _main()
