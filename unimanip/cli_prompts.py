"""The prompt harness command (``unimanip eval-prompts``). Registered by unimanip.cli.

Scores a brain's plan step against the harness dataset (``prompts/harness``): exact op
match, grounding and refusal correctness per command family, with no simulator. See
:mod:`unimanip.agent.harness`.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

import typer
from rich.table import Table

from unimanip.cli import (EXIT_BAD_INPUT, EXIT_OK, EXIT_TASK_FAILED, app, brain_model_option, brain_option, brain_url_option,
                          at_least, between, err, not_blank, one_of, out, user_errors)
from unimanip.errors import UniManipError


def _pct(x: float) -> str:
    return f"{100.0 * x:5.1f} %"


@app.command("eval-prompts")
@user_errors
def eval_prompts(
        brain: str = brain_option(),
        brain_url: Optional[str] = brain_url_option(),
        brain_model: Optional[str] = brain_model_option(),
        prompts: Optional[Path] = typer.Option(None, "--prompts", help="Folder with "
                                               "plan_cases.jsonl (or the .jsonl file); "
                                               "default: the packaged dataset.", exists=True),
        family: Optional[list[str]] = typer.Option(None, "--family", help="Only this family "
                                                   "(or prefix, e.g. 'refuse'); repeatable.",
                                                   callback=not_blank(
                                                       "give a family or a prefix, e.g. "
                                                       "'refuse'")),
        split: str = typer.Option("all", "--split", help="main (the cases to tune on), "
                                  "heldout (never tuned on) or all (both, scored apart).",
                                  callback=one_of(lambda: ("main", "heldout", "all"),
                                                  "split")),
        limit: Optional[int] = typer.Option(None, "--limit", help="At most N cases (>= 1), "
                                            "spread over the families.",
                                            callback=at_least(1, "the number of cases")),
        retries: int = typer.Option(0, help="Re-ask with the validation error "
                                    "this many times (0..10), as the agent does (default 0: "
                                    "first answers).",
                                    callback=between(0, 10, "the number of retries")),
        min_exact: Optional[float] = typer.Option(None, help="Exit 1 if the exact-match rate "
                                                  "is below this fraction (0..1).",
                                                  callback=between(0.0, 1.0, "the exact-match "
                                                                   "fraction")),
        failures: bool = typer.Option(False, "--failures", help="List every case that is not "
                                      "an exact match, with why."),
        as_json: bool = typer.Option(False, "--json", help="Print one JSON summary object.")
) -> None:
    """Score a brain's plans on the prompt-harness dataset (no simulator): exact ops,
    grounding and refusals, per split (main, heldout) and command family."""
    from unimanip.agent.brains.registry import get_brain
    from unimanip.agent.harness import default_cases_dir, evaluate, load_cases

    if min_exact is not None and not 0.0 <= min_exact <= 1.0:
        raise UniManipError(f"--min-exact is a fraction in [0, 1], got {min_exact}")
    source = prompts if prompts is not None else default_cases_dir()
    if split not in ("main", "heldout", "all"):
        raise UniManipError(f"--split is main, heldout or all, got {split!r}")
    cases = load_cases(source, family=family or None, limit=limit, split=split)
    brain_kwargs = {}
    if brain == "openai":
        brain_kwargs = {k: v for k, v in (("base_url", brain_url), ("model", brain_model)) if v}
    elif brain == "hf" and brain_model:
        brain_kwargs = {"model_path": brain_model}
    b = get_brain(brain, **brain_kwargs)

    def progress(r) -> None:
        if not as_json:
            mark = "[green]ok[/]" if r.exact else "[red]x[/]"
            err.print(f"{mark} {r.id}", highlight=False, end="  ")

    show = not as_json and len(cases) <= 40
    try:
        report = evaluate(b, cases, retries=retries, dataset=str(source), give_up_after=3,
                          on_case=progress if show else None)
    finally:
        if show:
            err.print()
    summary = report.summary()
    summary["brain"] = brain
    if as_json:
        print(json.dumps(summary, indent=1))
    else:
        for name, sp in summary["splits"].items():
            table = Table(title=f"prompt harness: brain {brain}, split {name}, {sp['cases']} "
                                f"cases ({source})")
            for col in ("family", "cases", "exact", "grounding", "refusal", "invalid"):
                table.add_column(col, justify="left" if col == "family" else "right")
            for fam, s in sp["families"].items():
                table.add_row(fam, str(s["cases"]), _pct(s["exact"]), _pct(s["grounding"]),
                              _pct(s["refusal"]), str(s["invalid"]))
            table.add_row(f"[bold]{name}[/]", str(sp["cases"]), _pct(sp["exact"]),
                          _pct(sp["grounding"]), _pct(sp["refusal"]), str(sp["invalid"]))
            out.print(table)
        if len(summary["splits"]) > 1:
            out.print(f"all splits: {summary['cases']} cases, exact {_pct(summary['exact'])}, "
                      f"grounding {_pct(summary['grounding'])}, refusal "
                      f"{_pct(summary['refusal'])}, invalid {summary['invalid']}",
                      highlight=False)
        if failures:
            for f in summary["failures"]:
                out.print(f"[red]{f['id']}[/] {f['command']!r}: {f['reason']}", highlight=False)
        elif summary["failures"]:
            out.print(f"{len(summary['failures'])} case(s) not exact; --failures lists them",
                      highlight=False)
    if min_exact is not None and summary["exact"] < min_exact:
        raise typer.Exit(EXIT_TASK_FAILED)
    raise typer.Exit(EXIT_OK)


_ = EXIT_BAD_INPUT
