"""`unimanip run` end to end through the installed console script, at reduced image size."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

EXE = Path(sys.executable).parent / "unimanip"


def _run(*args, tmp_path, timeout=300):
    cmd = [str(EXE), *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout,
                          env={"UNIMANIP_MEMORY_DIR": str(tmp_path / "memory"),
                               "PATH": str(EXE.parent), "HOME": str(tmp_path),
                               "MPLBACKEND": "Agg"})


def _episode(tmp_path, command, *extra):
    out = tmp_path / "ep"
    proc = _run("run", command, "--size", "320x240", "--no-video", "--json", "--out", str(out),
                *extra, tmp_path=tmp_path)
    assert "Traceback" not in proc.stderr, proc.stderr
    return proc, (json.loads(proc.stdout) if proc.stdout.strip() else None), out


@pytest.mark.slow
def test_run_does_the_whole_loop_and_writes_the_episode_folder(tmp_path):
    proc, res, out = _episode(tmp_path, "put the orange in the yellow plate")
    assert proc.returncode == 0, proc.stderr
    assert res["success"] and res["judged"] and res["judge"]["success"]
    assert [op["tool"] for op in res["plan"]] == ["move_to", "move_to"]
    assert res["nodes_visited"][:3] == ["perceive", "plan", "act"]
    assert res["nodes_visited"].count("verify") >= 2
    assert isinstance(res["reflections"], list) and res["wall_time_s"] > 0
    for f in ("trace.json", "sosg.png", "alg.png", "alg.mmd", "plan.png", "checkpoints.sqlite",
              "occupancy.png", "esdf.png"):
        assert (out / f).exists(), f
    trace = json.loads((out / "trace.json").read_text())
    assert trace["trace"][0]["node"] == "perceive" and trace["sosg"]["nodes"]


@pytest.mark.slow
def test_a_grasp_slip_is_recovered(tmp_path):
    proc, res, _ = _episode(tmp_path, "put the orange in the green plate", "--fault", "grasp_slip")
    assert proc.returncode == 0, (proc.stderr, res and res["reflections"])
    assert res["fault_log"] and res["fault_log"][0]["kind"] == "grasp_slip"
    assert any(r["diagnosis"] == "grasp_slip" and r["action"] == "repair"
               for r in res["reflections"])
    # The memory kept the reflection and its outcome.
    listed = _run("memory", "list", "--json", tmp_path=tmp_path)
    assert any(e["diagnosis"] == "grasp_slip" and e["outcome"] == "success"
               for e in json.loads(listed.stdout))
    cleared = _run("memory", "clear", "--yes", tmp_path=tmp_path)
    assert cleared.returncode == 0 and "removed" in cleared.stdout
    assert json.loads(_run("memory", "list", "--json", tmp_path=tmp_path).stdout) == []


@pytest.mark.parametrize("command, words", [
    ("put the pineapple in the yellow plate", "pineapple"),
    ("dance a jig", "I understand"),
])
def test_absent_objects_and_unknown_grammar_exit_2_without_motion(tmp_path, command, words):
    proc, res, _ = _episode(tmp_path, command, "--scene", "vla12_put_orange_in_yellow_plate")
    assert proc.returncode == 2
    assert res["status"] == "refused" and words in res["message"]
    assert "act" not in res["nodes_visited"]


@pytest.mark.parametrize("args, words", [
    (["--fault", "gremlins"], "known faults: grasp_slip"),
    (["--brain", "oracle-of-delphi"], "known brains"),
    (["--variant", "V9"], "choose V1"),
    (["--scene", "no_such_scene"], "no_such_scene"),
    (["--seed", "-1"], "'--seed': got -1; a seed must be at least 0"),
    (["--perception", "magic"], "unknown detector 'magic'"),
])
def test_bad_options_are_errors_without_a_traceback(tmp_path, args, words):
    proc = _run("run", "put the orange in the yellow plate", "--size", "160x120", *args,
                tmp_path=tmp_path)
    assert proc.returncode == 2
    # An option's bad value is a usage error in typer's box: read it without the box.
    flat = " ".join(proc.stderr.replace("│", " ").split())
    assert words in flat and "Traceback" not in proc.stderr


def test_graph_prints_the_topology_as_mermaid(tmp_path):
    proc = _run("graph", "--mermaid", tmp_path=tmp_path)
    assert proc.returncode == 0
    for node in ("perceive", "plan", "act", "verify", "reflect"):
        assert node in proc.stdout


@pytest.mark.slow
def test_ctrl_c_stops_cleanly_and_keeps_the_trace(tmp_path):
    import signal
    import time

    out = tmp_path / "ep"
    # A three-object task: after its plan it runs for many seconds more, so the signal
    # reaches it mid-run even when the pipe is read late.
    proc = subprocess.Popen([str(EXE), "run", "put the plastic bottle in the blue bin and the "
                             "batteries in the red bin", "--size", "320x240", "--no-video",
                             "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            # As from a terminal: a suite started in the background (nohup,
                            # `&`) ignores SIGINT, and the child would inherit that.
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
                            env={"UNIMANIP_MEMORY_DIR": str(tmp_path / "memory"),
                                 "PATH": str(EXE.parent), "HOME": str(tmp_path),
                                 "MPLBACKEND": "Agg", "PYTHONUNBUFFERED": "1"})
    deadline = time.time() + 240
    for line in proc.stdout:
        if " plan " in line or time.time() > deadline:
            break
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr
    trace = json.loads((out / "trace.json").read_text())
    assert trace["status"] == "interrupted" and trace["trace"][0]["node"] == "perceive"
