"""Bad input to the CLI ("ask, never guess"): an empty command and every out-of-range,
unknown or unusable option value exit 2 with a message naming the option, the value and
what is allowed, before any world is built; never a traceback.

In-process through typer's CliRunner on the real app (plus two runs of the installed
console script); nothing here runs a simulation: building a world fails the test."""

import re
import shutil
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import pytest
import typer.main
from typer.testing import CliRunner

from unimanip.cli import app

SCENE = "vla12_put_orange_in_yellow_plate"
EXE = shutil.which("unimanip") or str(Path(sys.executable).with_name("unimanip"))
# What a command needs besides the option under test (its required arguments).
REQUIRED = {
    "perceive": [SCENE],
    "scenes show": [SCENE, "--out", "x.png"],
    "sim oracle": [SCENE],
    "run": ["put the orange in the yellow plate"],
}


def _flat(text: str) -> str:
    """The output without rich's box drawing and line wrapping."""
    return " ".join(re.sub(r"[│╭╮╰╯─]", " ", text).split())


@pytest.fixture
def no_world(monkeypatch, tmp_path):
    """Fail the test if anything builds a world, runs an episode, a scan or an evaluation."""
    import unimanip.agent.harness as harness
    import unimanip.sim.agent_episode as agent_episode
    import unimanip.sim.episode as episode
    import unimanip.sim.evaluation as evaluation
    import unimanip.sim.perception_run as perception_run
    import unimanip.sim.world as world

    def boom(*args, **kwargs):
        raise AssertionError("bad input reached the simulator")

    monkeypatch.setattr(world.SimWorld, "__init__", boom)
    monkeypatch.setattr(agent_episode, "run_agent_episode", boom)
    monkeypatch.setattr(episode, "run_oracle_episode", boom)
    monkeypatch.setattr(perception_run, "perceive_scene", boom)
    monkeypatch.setattr(evaluation, "run_evaluation", boom)
    monkeypatch.setattr(harness, "evaluate", boom)
    monkeypatch.setenv("UNIMANIP_MEMORY_DIR", str(tmp_path / "memory"))
    monkeypatch.chdir(tmp_path)


def invoke(*args):
    # A wide terminal: a long path in a message is not folded across lines.
    res = CliRunner().invoke(app, list(args), env={"COLUMNS": "400", "TERMINAL_WIDTH": "400"})
    text = _flat(res.stdout + res.stderr)
    assert "Traceback" not in text and not isinstance(res.exception, AssertionError), (
        text, res.exception)
    return res, text


def bad_input(*args, needles=()):
    res, text = invoke(*args)
    assert res.exit_code == 2, (args, res.exit_code, text, res.exception)
    for needle in needles:
        assert needle in text, (args, needle, text)
    return text


# -- the command of `run` -------------------------------------------------------------------


@pytest.mark.parametrize("command", ["", "   ", "\t\n", "?!", " ... "])
def test_an_empty_command_is_bad_input_before_any_world(no_world, command):
    text = bad_input("run", command, needles=["the command is empty", "say what to do",
                                               "put the orange"])
    bad_input("run", command, "--scene", SCENE, needles=["the command is empty"])
    assert "COMMAND" in text


def test_no_command_and_no_scene_asks_what_to_do(no_world):
    bad_input("run", needles=["say what to do", "--scene"])


def _fake_episode(calls):
    def run_agent_episode(scene, **kwargs):
        calls.append((scene.name, kwargs["command"]))
        return SimpleNamespace(success=True, status="succeeded", moved=True,
                               to_dict=lambda: {"scene": scene.name})

    return run_agent_episode


def test_without_a_command_scene_runs_that_scenes_own_task(no_world, monkeypatch, tmp_path):
    import unimanip.sim.agent_episode as agent_episode

    calls = []
    monkeypatch.setattr(agent_episode, "run_agent_episode", _fake_episode(calls))
    res, text = invoke("run", "--scene", SCENE, "--json", "--out", str(tmp_path / "ep"))
    assert res.exit_code == 0, text
    # None, not "": the episode runs the scene's own task (a chain scene's whole chain).
    assert calls == [(SCENE, None)]
    assert '"judged": true' in res.stdout
    calls.clear()
    res, text = invoke("run", "put the orange in the green plate", "--scene", SCENE, "--json",
                       "--out", str(tmp_path / "ep"))
    assert res.exit_code == 0, text
    assert calls == [(SCENE, "put the orange in the green plate")]
    assert '"judged": false' in res.stdout


# -- every numeric option ------------------------------------------------------------------


def _commands(group=None, path=()):
    group = group or typer.main.get_command(app)
    for name, cmd in sorted(group.commands.items()):
        if hasattr(cmd, "commands"):
            yield from _commands(cmd, (*path, name))
        else:
            yield " ".join((*path, name)), cmd


NUMERIC = [(path, p.opts[0]) for path, cmd in _commands() for p in cmd.params
           if p.param_type_name == "option" and p.type_descriptor.annotation in (int, float)]


def test_the_numeric_options_are_all_found():
    assert {("run", "--seed"), ("eval", "--trials"), ("eval", "--workers"),
            ("memory list", "--limit"), ("eval-prompts", "--min-exact")} <= set(NUMERIC)


@pytest.mark.parametrize("path, option", NUMERIC, ids=[f"{p}{o}" for p, o in NUMERIC])
def test_every_numeric_option_refuses_a_negative_value(no_world, path, option):
    """Seeds, counts, limits and fractions: none of them may be negative."""
    bad_input(*path.split(), *REQUIRED.get(path, []), option, "-1",
              needles=[f"Invalid value for '{option}'", "got -1", "must be"])


@pytest.mark.parametrize("args, needles", [
    (("eval", "--trials", "0"), ["'--trials'", "got 0", "at least 1"]),
    (("eval", "--workers", "0"), ["'--workers'", "got 0", "at least 1"]),
    (("eval-prompts", "--limit", "0"), ["'--limit'", "got 0", "at least 1"]),
    (("eval-prompts", "--retries", "11"), ["'--retries'", "got 11", "between 0 and 10"]),
    (("eval-prompts", "--min-exact", "1.5"), ["'--min-exact'", "got 1.5", "between 0.0 and 1.0"]),
    (("run", "x", "--seed", "many"), ["'--seed'", "integer"]),
])
def test_out_of_range_numbers(no_world, args, needles):
    bad_input(*args, needles=needles)


# -- choices, text, sizes and paths --------------------------------------------------------


@pytest.mark.parametrize("args, needles", [
    (("run", "x", "--brain", "delphi"), ["'--brain'", "unknown brain 'delphi'", "rule"]),
    (("run", "x", "--perception", "magic"), ["'--perception'", "unknown detector 'magic'",
                                             "classic"]),
    (("run", "x", "--robot", "r2d2"), ["'--robot'", "unknown robot 'r2d2'", "a1, rm65"]),
    (("run", "x", "--variant", "V9"), ["'--variant'", "'V9'", "choose V1"]),
    (("run", "x", "--fault", "gremlins"), ["'--fault'", "'gremlins'", "known faults: grasp_slip"]),
    (("run", "x", "--fault", ""), ["'--fault'", "got ''"]),
    (("run", "x", "--scene", " "), ["'--scene'", "got ' '", "scenes list"]),
    (("run", "x", "--brain-url", ""), ["'--brain-url'", "base URL"]),
    (("eval", "--suite", "mobile"), ["'--suite'", "unknown suite 'mobile'", "vla"]),
    (("eval", "--variant", "V1,V7"), ["'--variant'", "unknown variant 'V7'", "V1, V2, V3"]),
    (("eval", "--agent", "robot"), ["'--agent'", "unknown agent 'robot'", "oracle"]),
    (("eval", "--faults", "lightning"), ["'--faults'", "unknown fault 'lightning'"]),
    (("eval", "--task", ","), ["'--task'", "got ','", "vla01"]),
    (("eval", "--brain", "delphi"), ["'--brain'", "unknown brain 'delphi'"]),
    (("eval", "--perception", "magic"), ["'--perception'", "unknown detector 'magic'"]),
    (("eval", "--executor", "bogus"), ["unknown executor 'bogus'", "local or ray"]),
    (("eval-prompts", "--brain", "delphi"), ["'--brain'", "unknown brain 'delphi'"]),
    (("eval-prompts", "--family", " "), ["'--family'", "got ' '"]),
    (("perceive", SCENE, "--backend", "magic"), ["'--backend'", "unknown detector 'magic'"]),
    (("perceive", SCENE, "--query", ""), ["'--query'", "got ''", "the left plate"]),
    (("tools", "list", "--robot", "r2d2"), ["'--robot'", "unknown robot 'r2d2'"]),
    (("sim", "oracle", SCENE, "--robot", "r2d2"), ["'--robot'", "unknown robot 'r2d2'"]),
    (("scenes", "show", SCENE, "--out", "x.png", "--robot", "r2d2"), ["unknown robot 'r2d2'"]),
    (("scenes", "list", "--suite", "mobile"), ["no scenes in suite 'mobile'"]),
])
def test_unknown_choices_and_blank_text(no_world, args, needles):
    bad_input(*args, needles=needles)


@pytest.mark.parametrize("path", ["run", "eval", "perceive", "scenes show", "sim oracle"])
@pytest.mark.parametrize("size", ["0x0", "-640x480", "640", "axb", "31x24", "99999x480"])
def test_bad_sizes(no_world, path, size):
    bad_input(*path.split(), *REQUIRED.get(path, []), "--size", size,
              needles=["'--size'", f"got '{size}'", "at least 32x24"])


def test_paths_that_cannot_be_used(no_world, tmp_path):
    a_file = tmp_path / "a_file"
    a_file.write_text("")
    for args in (("run", "x", "--out", str(a_file)), ("eval", "--out", str(a_file)),
                 ("demo", "--out", str(a_file)), ("run", "x", "--memory-dir", str(a_file))):
        bad_input(*args, needles=[f"{a_file} is a file; give a folder"])
    bad_input("graph", "--out", str(a_file / "alg.png"), needles=["'--out'", "is a file, so"])
    bad_input("graph", "--out", str(tmp_path), needles=["'--out'", "give a .png file name"])
    bad_input("graph", "--out", "alg.jpg", needles=["got 'alg.jpg'", ".png"])
    bad_input("perceive", SCENE, "--graph", "sosg.svg", needles=["'--graph'", ".png"])
    bad_input("sim", "oracle", SCENE, "--video", "ep.mp4", needles=["'--video'", ".gif"])
    for args in (("memory", "list"), ("memory", "clear", "--yes")):
        bad_input(*args, "--memory-dir", str(tmp_path / "nowhere"),
                  needles=["'--memory-dir'", "nowhere", "does not exist"])
    bad_input("eval-prompts", "--prompts", str(tmp_path / "nowhere.jsonl"),
              needles=["'--prompts'", "does not exist"])
    assert not (tmp_path / "out").exists()


def test_demo_with_an_unknown_scene_makes_no_folder(no_world, tmp_path):
    bad_input("demo", "--scene", "no_such_scene", "--out", str(tmp_path / "demo"),
              needles=["unknown scene 'no_such_scene'"])
    assert not (tmp_path / "demo").exists()


def test_good_values_still_pass(no_world):
    res, text = invoke("graph", "--mermaid")
    assert res.exit_code == 0, text
    res, text = invoke("memory", "list", "--limit", "0", "--json")
    assert res.exit_code == 0, text


# -- through the installed console script ---------------------------------------------------


@pytest.mark.parametrize("args, needle", [
    (["run", ""], "the command is empty"),
    (["run", "put the orange in the yellow plate", "--seed", "-1"], "got -1"),
])
def test_the_console_script_refuses_before_any_scan(tmp_path, args, needle):
    t0 = time.perf_counter()
    proc = subprocess.run([EXE, *args, "--out", str(tmp_path / "ep")], capture_output=True,
                          text=True, timeout=60, cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    assert needle in _flat(proc.stderr) and "Traceback" not in proc.stderr + proc.stdout
    assert proc.stdout == "" and not (tmp_path / "ep").exists()
    assert time.perf_counter() - t0 < 30   # a scan alone takes longer
