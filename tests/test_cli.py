"""The CLI through its real entry point (the installed ``unimanip`` script)."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

EXE = shutil.which("unimanip") or str(Path(sys.executable).with_name("unimanip"))


def run(*args, timeout=300):
    return subprocess.run([EXE, *args], capture_output=True, text=True, timeout=timeout)


def test_scenes_list_json():
    res = run("scenes", "list", "--json")
    assert res.returncode == 0, res.stderr
    rows = json.loads(res.stdout)
    assert {"name", "suite", "command"} <= set(rows[0])
    by_suite = {s: sum(r["suite"] == s for r in rows) for s in {r["suite"] for r in rows}}
    assert by_suite["vla"] == 16 and by_suite["clutter"] == 8  # the paper's 24
    assert by_suite["long-horizon"] >= 8


def test_scenes_list_table():
    res = run("scenes", "list")
    assert res.returncode == 0 and "vla01_put_carrot_in_yellow_plate" in res.stdout


def test_scenes_show_writes_a_png(tmp_path):
    out = tmp_path / "scene.png"
    res = run("scenes", "show", "vla01_put_carrot_in_yellow_plate", "--seed", "1", "--out", str(out),
              "--size", "160x120")
    assert res.returncode == 0, res.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_sim_oracle_json_and_video(tmp_path):
    gif = tmp_path / "ep.gif"
    res = run("sim", "oracle", "vla10_put_orange_in_green_plate", "--seed", "0", "--json",
              "--video", str(gif), "--size", "160x120")
    assert res.returncode in (0, 1), res.stderr
    data = json.loads(res.stdout)
    for key in ("scene", "seed", "success", "judge", "sim_time_s", "wall_time_s"):
        assert key in data
    assert data["success"] is (res.returncode == 0)
    assert data["judge"]["checks"]
    assert gif.read_bytes()[:3] == b"GIF"


@pytest.mark.parametrize("args, needle", [
    (("sim", "oracle", "no_such_scene"), "unknown scene 'no_such_scene'"),
    (("scenes", "show", "no_such_scene", "--out", "x.png"), "known scenes"),
    (("scenes", "show", "vla01_put_carrot_in_yellow_plate", "--out", "x.jpg"), ".png"),
    (("sim", "oracle", "vla01_put_carrot_in_yellow_plate", "--robot", "r2d2"), "unknown robot 'r2d2'"),
    (("scenes", "list", "--suite", "mobile"), "no scenes in suite"),
    (("sim", "oracle", "vla01_put_carrot_in_yellow_plate", "--seed", "-1"), "got -1"),
    (("perceive", "vla01_put_carrot_in_yellow_plate", "--size", "0x0"), "got '0x0'"),
    (("run", " "), "the command is empty"),
])
def test_bad_input_exits_2_with_one_line(args, needle, tmp_path):
    res = subprocess.run([EXE, *args], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert res.returncode == 2
    assert needle in res.stderr
    assert "Traceback" not in res.stderr


def test_malformed_scene_file_names_the_field(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\ncommand: put it there\ntask: {family: put_in, target: a, container: b}\n"
                   "objects: [{object: orange, mass: 3}]\n")
    res = run("sim", "oracle", str(bad))
    assert res.returncode == 2
    assert "bad.yaml" in res.stderr and "mass" in res.stderr
    assert "Traceback" not in res.stderr


def test_robots_list_shows_both_arms():
    res = run("robots", "list", "--json")
    assert res.returncode == 0, res.stderr
    assert {r["name"] for r in json.loads(res.stdout)} >= {"a1", "rm65"}


def test_perceive_prints_the_sosg_and_writes_a_picture(tmp_path):
    out = tmp_path / "perceive.png"
    graph = tmp_path / "sosg.png"
    res = run("perceive", "vla12_put_orange_in_yellow_plate", "--query", "the orange",
              "--size", "320x240", "--out", str(out), "--graph", str(graph))
    assert res.returncode == 0, res.stderr
    assert "orange_1" in res.stdout and "plate" in res.stdout
    for f in (out, graph):
        assert f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_perceive_json_grounds_and_says_what_it_used():
    res = run("perceive", "vla12_put_orange_in_yellow_plate", "--query", "the yellow plate",
              "--size", "320x240", "--json")
    assert res.returncode == 0, res.stderr
    doc = json.loads(res.stdout)
    assert doc["backend"] == "classic" and doc["ground_truth"] is False
    assert doc["grounding"]["kind"] == "unique"
    assert doc["grounding"]["node"].startswith("plate")
    assert {n["id"] for n in doc["sosg"]["nodes"]} >= {doc["grounding"]["node"]}


def test_perceive_an_absent_object_is_a_task_failure_with_what_was_seen():
    res = run("perceive", "vla12_put_orange_in_yellow_plate", "--query", "the banana",
              "--size", "320x240")
    assert res.returncode == 1
    assert "not found" in res.stdout and "orange" in res.stdout


def test_perceive_oracle_output_is_labelled_ground_truth():
    res = run("perceive", "vla12_put_orange_in_yellow_plate", "--backend", "oracle",
              "--size", "320x240")
    assert res.returncode == 0, res.stderr
    assert "ground truth" in res.stdout


def test_perceive_unknown_backend_is_bad_input():
    res = run("perceive", "vla12_put_orange_in_yellow_plate", "--backend", "magic")
    assert res.returncode == 2
    assert "unknown detector 'magic'" in res.stderr and "classic" in res.stderr
