"""The evaluation commands (``unimanip eval``). Registered on the main app by unimanip.cli."""

from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import Optional

import typer
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)
from rich.table import Table

from unimanip.cli import (
    EXIT_BAD_INPUT,
    EXIT_OK,
    EXIT_TASK_FAILED,
    brain_model_option,
    brain_option,
    brain_url_option,
    _detector_names,
    _variation_levels,
    _image_size,
    _seed_option,
    _size_option,
    app,
    at_least,
    err,
    not_blank,
    one_of,
    out,
    output_folder,
    project_check,
    says_something,
    user_errors,
)
from unimanip.errors import UniManipError


def _list(text: Optional[str]) -> list[str]:
    return [t.strip() for t in (text or "").split(",") if t.strip()]


def _default_workers() -> int:
    return max(1, (os.cpu_count() or 2) - 1)


def _agents() -> tuple[str, ...]:
    from unimanip.sim.evaluation import AGENTS

    return AGENTS


def _variants() -> tuple[str, ...]:
    from unimanip.sim.evaluation import VARIANTS

    return VARIANTS


def _names_in(names, kind: str, upper: bool = False):
    """A comma list each of whose items is one of ``names()``."""

    def validate(text: str) -> None:
        allowed = names()
        items = [t.upper() if upper else t for t in _list(text)]
        if not items:
            raise UniManipError(f"got {text!r}; give one or more {kind}s (comma-separated): "
                                f"{', '.join(allowed)}, or leave the option out")
        for item in items:
            if item not in allowed:
                raise UniManipError(f"unknown {kind} {item!r}; choose {', '.join(allowed)} "
                                    "(a comma list)")

    return project_check(validate)


def _suites(text: str) -> None:
    from unimanip.sim import evaluation

    evaluation.expand_suites(text)


def _eval_faults(text: str) -> None:
    if text in ("standard", "none"):
        return
    if not says_something(text):
        raise UniManipError(f"got {text!r}; give standard, none or fault kinds (e.g. "
                            "grasp_slip)")
    from unimanip.sim.faults import parse_faults

    parse_faults(text)


@app.command("eval")
@user_errors
def eval_cmd(
        suite: str = typer.Option("vla", help="vla (Table I), clutter (Table III), long-horizon "
                                  "(Table VI), all (those three); cliport, cap, vima, calvin "
                                  "(rebuilt public benchmarks) or external (those four); or a "
                                  "comma list.", callback=project_check(_suites)),
        trials: int = typer.Option(10, help="Trials per task (seeds SEED .. SEED+N-1; >= 1).",
                                   callback=at_least(1, "the number of trials per task")),
        variant: Optional[str] = typer.Option(None, help="V1, V2, V3 or a comma list (default: V3; "
                                              "V1,V2,V3 for long-horizon).",
                                              callback=_names_in(_variants, "variant", upper=True)),
        brain: str = brain_option(),
        brain_url: Optional[str] = brain_url_option(),
        brain_model: Optional[str] = brain_model_option(),
        perception: str = typer.Option("classic", help="Detector backend (oracle = simulator "
                                       "ground truth, evaluation upper bound only).",
                                       callback=one_of(_detector_names, "detector")),
        agent: Optional[str] = typer.Option(None, help="unimanip, oracle (scripted, ground truth: "
                                            "the upper bound), open-loop (no verification: the "
                                            "lower bound of recovery), or a comma list (default: "
                                            "unimanip; unimanip,oracle for the external suites, "
                                            "whose tables show the two side by side).",
                                            callback=_names_in(_agents, "agent")),
        workers: int = typer.Option(_default_workers(), help="Parallel episode processes (>= 1).",
                                    callback=at_least(1, "the number of workers")),
        seed: int = typer.Option(0, help="First seed (>= 0).", callback=_seed_option()),
        out_dir: Path = typer.Option(Path("out/eval"), "--out", help="Results folder (resumes "
                                     "from its results.jsonl).", callback=output_folder()),
        as_json: bool = typer.Option(False, "--json", help="Print one summary JSON object."),
        size: str = typer.Option("320x240", help="Wrist camera resolution WxH.",
                                 callback=_size_option()),
        task: Optional[str] = typer.Option(None, help="Only these scenes (comma list of names or "
                                           "prefixes, e.g. vla01,vla12).",
                                           callback=not_blank("give scene names or prefixes, "
                                                              "e.g. vla01,vla12")),
        faults: str = typer.Option("standard", help="standard (the seeded fault mix), none, or "
                                   "faults for every episode (e.g. grasp_slip).",
                                   callback=project_check(_eval_faults)),
        perturb: bool = typer.Option(True, "--perturb/--no-perturb", help="The standard "
                                     "perturbations: 5 mm wrist-camera calibration error, "
                                     "+-20 % friction spread."),
        variation: str = typer.Option("standard", help="Seeded variation of each episode's "
                                      "world: none, standard (object size +-20 %, hue +-8 deg, "
                                      "lightness +-10 %, light, table colour, camera exposure "
                                      "and white balance) or wide (about 1.75x); see "
                                      "docs/variation.md.",
                                      callback=one_of(_variation_levels, "variation level")),
        memory: bool = typer.Option(False, help="Use the experience memory across episodes "
                                    "(trials become dependent; runs with one worker)."),
        memory_dir: Optional[Path] = typer.Option(None, help="Experience memory folder (default "
                                                  "OUT/memory).", callback=output_folder()),
        episode_dirs: bool = typer.Option(False, help="Keep each episode's folder (trace, "
                                          "pictures) under OUT/episodes."),
        video: bool = typer.Option(False, help="With --episode-dirs: record each episode's GIF."),
        fresh: bool = typer.Option(False, help="Ignore (move aside) earlier results in OUT."),
        retry_crashed: bool = typer.Option(False, help="Rerun episodes that crashed before."),
        executor: str = typer.Option("local", help="local (process pool, default) or ray (each "
                                     "episode a Ray task; RAY_ADDRESS points at a cluster)."),
) -> None:
    """Run the paper's evaluation suites and print its tables with our numbers beside its own."""
    from unimanip.sim import eval_report, evaluation, executors, metrics

    suites = evaluation.expand_suites(suite)
    if workers < 1:
        raise UniManipError(f"--workers must be at least 1, got {workers}")
    executors.get_executor(executor)   # a bad --executor (or no ray) stops before anything runs
    brain_kwargs = {}
    if brain == "openai":
        brain_kwargs = {k: v for k, v in (("base_url", brain_url), ("model", brain_model)) if v}
    elif brain == "hf" and brain_model:
        brain_kwargs = {"model_path": brain_model}
    if memory and workers > 1:
        err.print("[yellow]--memory: running with one worker (episodes share the memory)[/]")
        workers = 1
    spec = evaluation.EvalSpec(
        suites=suites, trials=trials, variants=[v.upper() for v in _list(variant)] or None,
        agents=_list(agent) or evaluation.default_agents(suites), brain=brain,
        brain_kwargs=brain_kwargs,
        perception=perception, seed=seed, size=_image_size(size), faults=faults,
        tasks=_list(task) or None, use_memory=memory,
        memory_dir=str(memory_dir or (out_dir / "memory")) if memory else None,
        episode_dirs=episode_dirs, record_video=video and episode_dirs, perturb=perturb,
        variation=variation)
    jobs, missing = evaluation.build_jobs(spec)
    for s in missing:
        err.print(f"[yellow]suite {s}: no scenes yet; skipped[/] (a suite is the named scenes "
                  "whose 'suite' field names it)")
    if not as_json:
        tasks = len({j["task"] for j in jobs})
        out.print(f"[bold]eval[/] {', '.join(s for s in suites if s not in missing)}: {tasks} tasks, "
                  f"{len(jobs)} episodes, {workers} worker(s), variation {variation}, results in "
                  f"[bold]{out_dir}[/]", highlight=False)
    t0 = time.perf_counter()
    run = _run_with_progress(evaluation, jobs, out_dir, workers, fresh, retry_crashed, executor)
    crashed = [r for r in run.records if r.get("status") == "crashed"]
    runs = eval_report.attach_paper(metrics.summarize(run.records))
    summary = {"runs": runs, "wall_time_s": round(time.perf_counter() - t0, 2),
               "episodes_run": run.ran - len(run.errors), "episodes_reused": run.reused,
               "errors": [{"key": e["key"], "error": e["error"]} for e in run.errors],
               "crashed": [{"key": r["key"], "error": r.get("error")} for r in crashed],
               "missing_suites": missing, "perturbations": evaluation.perturbations(faults, perturb, variation),
               "config": {"brain": brain, "perception": perception, "size": size, "seed": seed,
                          "trials": trials, "faults": faults, "memory": memory,
                          "perturb": perturb, "variation": variation}}
    files = eval_report.write_results(out_dir, summary, run.records)
    tables = eval_report.suite_tables(runs) if runs else []
    (out_dir / "tables.txt").write_text(eval_report.tables_text(tables))
    files["tables.txt"] = out_dir / "tables.txt"
    if runs:
        files.update(eval_report.write_charts(out_dir, runs))
    if as_json:
        print(json.dumps({k: summary[k] for k in ("runs", "wall_time_s", "episodes_run",
                                                  "episodes_reused", "errors", "crashed", "missing_suites",
                                                  "perturbations", "config")}, default=str))
    else:
        for t in tables:
            _print_table(t)
        for s in missing:
            out.print(f"[yellow]suite {s}: no scenes yet, nothing to report[/]")
        not_applied = [k for k, v in summary["perturbations"].items() if "not applied" in str(v)]
        if not_applied:
            out.print(f"[dim]perturbations not applied yet: {', '.join(not_applied)}[/]")
        out.print(f"{run.ran} episodes run, {run.reused} reused, {len(run.errors)} errors; "
                  f"{summary['wall_time_s']:.1f} s", highlight=False)
        out.print(f"wrote {', '.join(sorted(files))} in [bold]{out_dir}[/]", highlight=False)
        for r in crashed:
            err.print(f"[yellow]episode {r['key']} crashed (counted as a failure, category "
                      f"other):[/] {r.get('error')}", highlight=False)
        for e in run.errors:
            err.print(f"[red]episode {e['key']} did not run:[/] {e['error']}", highlight=False)
    raise typer.Exit(EXIT_TASK_FAILED if run.errors else EXIT_OK)


def _run_with_progress(evaluation, jobs, out_dir: Path, workers: int, fresh: bool,
                       retry_crashed: bool, executor: str = "local"):
    """The runner with a rich progress bar (on stderr) and an ETA."""
    columns = (TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
               TextColumn("{task.fields[stats]}"), TimeElapsedColumn(), TextColumn("ETA"),
               TimeRemainingColumn())
    with Progress(*columns, console=err, transient=False) as progress:
        bar = progress.add_task("episodes", total=None, stats="")
        counts = {"ok": 0, "n": 0}

        def on_progress(e: dict) -> None:
            if e["event"] == "start":
                progress.update(bar, total=e["to_run"])
                progress.console.print(f"{e['total']} episodes: {e['reused']} already done, "
                                       f"{e['to_run']} to run", highlight=False)
                return
            counts["n"] += 1
            rec = e.get("record")
            if rec is not None and rec.get("success"):
                counts["ok"] += 1
            stats = f"{counts['ok']}/{counts['n']} succeeded"
            progress.update(bar, advance=1, stats=stats)

        return evaluation.run_evaluation(jobs, out_dir, workers=workers, on_progress=on_progress,
                                         fresh=fresh, retry_crashed=retry_crashed,
                                         executor=executor)


def _print_table(t) -> None:
    if not out.is_terminal:  # a file or a pipe: the plain-text table, never wrapped
        print(t.text() + "\n")
        return
    table = Table(title=t.title, caption=t.note or None, title_justify="left")
    for i, c in enumerate(t.columns):
        table.add_column(c, justify="left" if i < t.left else "right",
                         style="dim" if c.startswith("paper") or "paper" in c else None)
    for r in t.rows:
        table.add_row(*r)
    if t.average_row:
        table.add_section()
        table.add_row(*[f"[bold]{c}[/]" for c in t.average_row])
    out.print(table)


_ = EXIT_BAD_INPUT
