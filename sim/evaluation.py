"""The evaluation runner: the paper's suites as seeded episode jobs, run in parallel
processes, recorded one JSON line per finished episode so that an interrupted
evaluation resumes where it stopped.

A suite is data: every named scene whose ``suite`` field is ``vla``, ``clutter`` or
``long-horizon`` (:func:`suite_scenes`). :func:`build_jobs` turns an
:class:`EvalSpec` into one :class:`dict` per episode (picklable: names, numbers and
text only -- the worker loads the scene itself); :func:`run_evaluation` runs the jobs
that ``results.jsonl`` does not already hold, in a ``ProcessPoolExecutor`` of
``workers`` processes (in this process when ``workers == 1``), appending each record as
it finishes, and calls ``on_progress`` after each one.

Seeds: trial ``i`` of every task uses seed ``spec.seed + i``, the same for every variant
and agent (paired comparisons). The standard perturbations (:func:`perturbations`):
the D435 depth-noise model (on), a small hand-eye calibration error of the wrist camera
(5 mm in a seeded direction: images come from the true pose, the robot reports the
nominal one), a seeded friction spread (each movable object's lateral friction × a
factor in [0.8, 1.2]) -- both :data:`PERTURBATION_KNOBS`, drawn from the episode seed,
so every variant and agent meets the same ones -- and a seeded *fault mix*
(:data:`FAULT_MIXES`: one for the pick-and-place suites, a heavier one for the
long-horizon tasks) drawn per (task, seed), so V1/V2/V3 meet the same faults.
The oracle runs without the fault mix (it has no recovery, and it bounds what the
physics allows) and without the calibration error (it reads ground truth and never
uses the camera pose); the friction spread is physics and applies to it too.
``EvalSpec.perturb=False`` turns calibration error and friction spread off (depth noise
and the fault mode stay as given); ``--faults none`` turns off only the faults.

Variation (``EvalSpec.variation``, ``--variation``; :mod:`unimanip.sim.variation`): each
episode's objects are resized and recoloured and its light, table and wrist-camera
exposure and white balance varied, drawn from the episode seed (the same for every
variant and agent, the oracle included: it is the world, not a sensor error).
``standard`` by default, ``none`` for the objects exactly as the tables give them.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import time
import zlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

from unimanip.errors import UniManipError
from unimanip.serialise import json_default
from unimanip.sim.external import EXTERNAL_SUITES  # the rebuilt benchmarks, --suite external

VARIATION_LEVELS: tuple[str, ...] = ("none", "standard", "wide")
"""``--variation`` choices (``unimanip.sim.variation.VARIATION_LEVELS``; repeated here so
the CLI validates without importing the simulator)."""

log = logging.getLogger(__name__)

PAPER_SUITES: tuple[str, ...] = ("vla", "clutter", "long-horizon")
"""The paper's table-making suites, in the order ``--suite all`` runs them."""
SUITES: tuple[str, ...] = PAPER_SUITES + EXTERNAL_SUITES
SUITE_GROUPS: dict[str, tuple[str, ...]] = {"all": PAPER_SUITES, "external": EXTERNAL_SUITES}
"""Names that stand for several suites on the command line."""


def default_agents(suites: Sequence[str]) -> list[str]:
    """The agents run when none are named: the agent, and for a rebuilt benchmark also
    the scripted oracle -- its tables show the agent's SR beside the oracle's (is the task
    solvable here?) and the benchmark's published figure."""
    return ["unimanip", "oracle"] if any(s in EXTERNAL_SUITES for s in suites) else ["unimanip"]


def expand_suites(name: str) -> list[str]:
    """The suites a ``--suite`` value names (a suite, ``all``, ``external`` or a comma
    list of them); EvalError naming the choices for anything else."""
    out: list[str] = []
    for part in (p.strip() for p in name.split(",")):
        if part in SUITE_GROUPS:
            out += SUITE_GROUPS[part]
        elif part in SUITES:
            out.append(part)
        else:
            raise EvalError(f"unknown suite {part!r}; choose {', '.join(SUITES)}, all (the "
                            "paper's three) or external (the four rebuilt benchmarks)")
    return list(dict.fromkeys(out))
AGENTS: tuple[str, ...] = ("unimanip", "oracle", "open-loop")
VARIANTS: tuple[str, ...] = ("V1", "V2", "V3")
DEFAULT_VARIANTS: dict[str, tuple[str, ...]] = {"vla": ("V3",), "clutter": ("V3",),
                                                "long-horizon": ("V1", "V2", "V3")}
# (every other suite: the full system, V3)
"""Variants run when none are given: the full system, and Table VI's three for
long-horizon."""
OPEN_LOOP_VARIANT = "V2"
"""``open-loop`` is the agent without verification and recovery: V2's flags (RIK + CFP,
no FDR)."""

STANDARD_FAULT_MIX: tuple[tuple[str, float], ...] = (
    ("", 0.5),
    ("grasp_slip", 0.15),
    ("target_displaced", 0.15),
    ("depth_noise_burst", 0.1),
    ("perception_miss", 0.1),
)
"""The per-episode fault draw of ``--faults standard`` for the pick-and-place suites (vla,
clutter): (fault text, probability); half of the episodes run clean, the rest meet one
fault the agent must detect and repair."""

LONG_HORIZON_FAULT_MIX: tuple[tuple[str, float], ...] = (
    ("", 0.15),
    ("grasp_slip", 0.25),
    ("target_displaced", 0.25),
    ("depth_noise_burst", 0.1),
    ("perception_miss", 0.1),
    ("tight_clearance", 0.15),
)
"""The draw for the long-horizon suite (Table VI's ablation), so that V1, V2 and V3 differ
for the paper's reasons: slips and displaced targets (which only FDR repairs), depth
noise on the clear bottles and metal-jacketed batteries, and tight clearances (a post on
the carry's straight line, which only CFP goes around). Its tasks take two or three
grasps, each as exposed as the single grasp of a pick-and-place task, so an episode
meets a fault more often. A fixed cabinet or button can neither slip nor be displaced
nor be carried past a post, so those draws leave its episode clean (the world logs them
skipped); so does a layout with no room for the post."""

CLEAN_FAULT_MIX: tuple[tuple[str, float], ...] = (("", 1.0),)
"""No injected faults: the external suites measure what their benchmarks measure --
other people's wording, palettes, sizes and success rules -- and their protocols inject
none (the standard perturbations still apply)."""

FAULT_MIXES: dict[str, tuple[tuple[str, float], ...]] = {
    "vla": STANDARD_FAULT_MIX, "clutter": STANDARD_FAULT_MIX,
    "long-horizon": LONG_HORIZON_FAULT_MIX,
    **{suite: CLEAN_FAULT_MIX for suite in EXTERNAL_SUITES},
}
"""The fault mix of each suite under ``--faults standard`` (the one place they are set)."""

PERTURBATION_KNOBS: dict[str, tuple[str, Any]] = {
    "calibration_error": ("calibration_error_m", 0.005),
    "friction_spread": ("friction_spread", 0.2),
}
"""Perturbation -> (SimConfig field, value) applied when SimConfig has that field:
a small camera calibration error (metres) and a relative spread of friction."""
RESULTS_FILE = "results.jsonl"
ERRORS_FILE = "errors.jsonl"
RECORD_VERSION = 1


class EvalError(UniManipError):
    """An evaluation that cannot run as asked (unknown suite, no tasks, bad option)."""


class MissingSuiteError(EvalError):
    """The suite has no scenes (yet)."""


# -- the job list ---------------------------------------------------------------------------


def suite_scenes(suite: str):
    """The named scenes of ``suite`` (those whose ``.suite`` is it), in file order."""
    from unimanip.sim.scene import named_scenes

    return [s for s in named_scenes().values() if s.suite == suite]


@dataclass
class EvalSpec:
    """What to evaluate: suites x tasks x trials x variants x agents, and how."""

    suites: Sequence[str] = ("vla",)
    trials: int = 10
    variants: Optional[Sequence[str]] = None
    """None: :data:`DEFAULT_VARIANTS` per suite."""
    agents: Sequence[str] = ("unimanip",)
    brain: str = "rule"
    brain_kwargs: dict[str, Any] = field(default_factory=dict)
    perception: str = "classic"
    seed: int = 0
    size: tuple[int, int] = (320, 240)
    faults: str = "standard"
    """``standard`` (the seeded mix), ``none``, or a fault text for every episode."""
    tasks: Optional[Sequence[str]] = None
    """Only these scenes (names or name prefixes such as ``vla01``)."""
    robot: Optional[str] = None
    use_memory: bool = False
    memory_dir: Optional[str] = None
    episode_dirs: bool = False
    """Write each episode's folder (trace.json, pictures) under ``episodes/``."""
    record_video: bool = False
    perturb: bool = True
    """Apply :data:`PERTURBATION_KNOBS` (calibration error, friction spread); False for
    tests and ablations. Depth noise and the fault mode do not depend on it."""
    variation: str = "standard"
    """``SimConfig.variation`` of every episode: none, standard or wide."""

    def validate(self) -> None:
        if self.trials < 1:
            raise EvalError(f"--trials must be at least 1, got {self.trials}")
        for s in self.suites:
            if s not in SUITES:
                raise EvalError(f"unknown suite {s!r}; choose {', '.join(SUITES)} or all")
        for a in self.agents:
            if a not in AGENTS:
                raise EvalError(f"unknown agent {a!r}; choose {', '.join(AGENTS)}")
        for v in self.variants or ():
            if v not in VARIANTS:
                raise EvalError(f"unknown variant {v!r}; choose V1 (RIK), V2 (RIK + CFP) or "
                                "V3 (RIK + CFP + FDR)")
        if self.variation not in VARIATION_LEVELS:
            raise EvalError(f"unknown variation {self.variation!r}; choose "
                            f"{', '.join(VARIATION_LEVELS)}")
        if self.faults not in ("standard", "none"):
            from unimanip.sim.faults import parse_faults

            parse_faults(self.faults)  # raises ConfigError with the known kinds


def episode_faults(spec_faults: str, task: str, seed: int, suite: str = "vla") -> str:
    """The fault text of one episode: the seeded draw from the suite's mix
    (:data:`FAULT_MIXES`; the same for every variant and agent), none, or the given text."""
    if spec_faults == "none":
        return ""
    if spec_faults != "standard":
        return spec_faults
    mix = FAULT_MIXES.get(suite, STANDARD_FAULT_MIX)
    u = (zlib.crc32(f"faults:{task}:{seed}".encode()) % 100000) / 100000.0
    acc = 0.0
    for text, p in mix:
        acc += p
        if u < acc:
            return text
    return mix[-1][0]


def config_fingerprint(spec: EvalSpec) -> str:
    """A short hash of everything that changes an episode's outcome besides its key
    fields (brain, perception, image size, fault mode, memory, robot)."""
    data = {"brain": spec.brain, "brain_kwargs": spec.brain_kwargs, "perception": spec.perception,
            "size": list(spec.size), "faults": spec.faults, "memory": spec.use_memory,
            "robot": spec.robot, "v": RECORD_VERSION}
    if spec.perturb:  # absent when off, so unperturbed results keep their old keys
        data["perturbations"] = {name: value for name, value in PERTURBATION_KNOBS.values()}
    if spec.variation != "none":  # likewise: results without variation keep their keys
        data["variation"] = spec.variation
    return hashlib.sha1(json.dumps(data, sort_keys=True).encode()).hexdigest()[:10]


def _select(scenes, tasks: Optional[Sequence[str]]):
    if not tasks:
        return scenes
    return [s for s in scenes if any(s.name == t or s.name.startswith(t) for t in tasks)]


def build_jobs(spec: EvalSpec) -> tuple[list[dict[str, Any]], list[str]]:
    """(one job per episode, suites without any scene). Raises MissingSuiteError when no
    asked-for suite has scenes, EvalError when ``tasks`` matches none."""
    spec.validate()
    fp = config_fingerprint(spec)
    jobs: list[dict[str, Any]] = []
    missing: list[str] = []
    matched_any = False
    for suite in spec.suites:
        scenes = suite_scenes(suite)
        if not scenes:
            missing.append(suite)
            continue
        scenes = _select(scenes, spec.tasks)
        matched_any = matched_any or bool(scenes)
        variants = tuple(spec.variants or DEFAULT_VARIANTS.get(suite, ("V3",)))
        for agent in spec.agents:
            run_variants: tuple[Optional[str], ...]
            if agent == "oracle":
                run_variants = (None,)
            elif agent == "open-loop":
                run_variants = (OPEN_LOOP_VARIANT,)
            else:
                run_variants = variants
            for variant in run_variants:
                for sc in scenes:
                    for trial in range(spec.trials):
                        seed = spec.seed + trial
                        faults = "" if agent == "oracle" else \
                            episode_faults(spec.faults, sc.name, seed, suite)
                        key = f"{suite}/{sc.name}/{agent}/{variant or '-'}/s{seed}/{fp}"
                        jobs.append({
                            "key": key, "suite": suite, "task": sc.name, "title": sc.title,
                            "task_format": sc.task_format, "has_distractors": bool(sc.distractors),
                            "trial": trial, "seed": seed, "agent": agent, "variant": variant,
                            "brain": spec.brain, "brain_kwargs": dict(spec.brain_kwargs),
                            "perception": spec.perception, "faults": faults,
                            "size": list(spec.size), "robot": spec.robot,
                            "use_memory": spec.use_memory, "memory_dir": spec.memory_dir,
                            "episode_dirs": spec.episode_dirs, "record_video": spec.record_video,
                            "perturb": bool(spec.perturb), "variation": spec.variation,
                            "config": fp,
                        })
    if len(missing) == len(spec.suites):
        raise MissingSuiteError(_missing_text(missing))
    if not matched_any:
        raise EvalError(f"no task of suite(s) {', '.join(s for s in spec.suites if s not in missing)} "
                        f"matches {', '.join(spec.tasks or ())}; `unimanip scenes list` shows the names")
    return jobs, missing


def _missing_text(missing: Sequence[str]) -> str:
    return (f"no scenes in suite(s) {', '.join(missing)} yet (a suite is the named scenes whose "
            "'suite' field names it; `unimanip scenes list` shows what exists)")


# -- perturbations --------------------------------------------------------------------------


ORACLE_SKIPS: frozenset[str] = frozenset({"calibration_error"})
"""Perturbations the oracle runs without: it reads ground truth and never uses the
camera pose, so a calibration error could not touch it (left out so its config says so)."""


def sim_config_for(job: dict[str, Any]):
    """The SimConfig of one job: its image size, depth noise, faults and, unless the job
    says ``perturb: False``, the perturbation knobs (the oracle without calibration)."""
    from unimanip.sim.config import SimConfig

    w, h = job["size"]
    update: dict[str, Any] = {"wrist_width": int(w), "wrist_height": int(h), "depth_noise": True}
    fields = SimConfig.model_fields
    if job.get("perturb", True):
        for what, (name, value) in PERTURBATION_KNOBS.items():
            if name in fields and not (job.get("agent") == "oracle" and what in ORACLE_SKIPS):
                update[name] = value
    if job.get("faults"):
        update["faults"] = job["faults"]
    if "variation" in fields:
        update["variation"] = job.get("variation", "none")
    return SimConfig(**update)


_PERTURBATION_TEXT = {
    "calibration_error": "wrist camera hand-eye error, {value} m in a seeded direction "
                         "(images from the true pose, the nominal pose reported; oracle: none)",
    "friction_spread": "each movable object's lateral friction x U[1 - {value}, 1 + {value}], "
                       "seeded (table, pads, fixtures unchanged; oracle too)",
}


def perturbations(faults: str = "standard", perturb: bool = True,
                  variation: str = "none") -> dict[str, Any]:
    """Which of the suite's standard perturbations this build applies, for the summary.

    One text per perturbation: ``SimConfig.<field>=<value>: what it does``, or ``off
    (...)`` / ``not applied (...)`` (the CLI lists the latter as not applied)."""
    from unimanip.sim.config import SimConfig

    fields = SimConfig.model_fields
    out: dict[str, Any] = {"depth_noise": "D435 model (SimConfig.depth_noise=True)"}
    for what, (name, value) in PERTURBATION_KNOBS.items():
        if name not in fields:
            out[what] = f"not applied (SimConfig has no '{name}' knob yet)"
        elif not perturb:
            out[what] = f"off (EvalSpec.perturb=False; SimConfig.{name}=0)"
        else:
            out[what] = f"SimConfig.{name}={value}: " + _PERTURBATION_TEXT.get(
                what, "").format(value=value)
    out["variation"] = _variation_text(variation)
    if faults == "standard":
        out["faults"] = "; ".join(
            f"{'/'.join(suites)}: " + ", ".join(f"{t or 'none'} {p:.0%}" for t, p in mix)
            for mix, suites in _mixes_by_suite()) + " (oracle: none)"
    else:
        out["faults"] = faults
    return out


def _variation_text(level: str) -> str:
    from unimanip.sim.variation import ranges

    if level == "none":
        return "none (SimConfig.variation=none: objects, light and camera as the tables give them)"
    r = ranges(level)
    return (f"SimConfig.variation={level}: object size x U[{1 - r.scale:.2f}, {1 + r.scale:.2f}] "
            f"(graspables capped at the gripper's width), hue +-{r.hue_deg:g} deg, lightness "
            f"+-{r.lightness:.0%}; light azimuth +-{r.light_azimuth_deg:g} deg, elevation "
            f"+-{r.light_elevation_deg:g} deg, intensity +-{r.light_intensity:.0%}; table hue "
            f"+-{r.table_hue_deg:g} deg, lightness +-{r.table_lightness:.0%}; exposure "
            f"+-{r.exposure_ev:g} EV, white balance +-{r.white_balance_k:g} K around D65; "
            "seeded per episode (oracle too)")


def _mixes_by_suite() -> list[tuple[tuple[tuple[str, float], ...], list[str]]]:
    """Each distinct fault mix with the suites that use it, in :data:`FAULT_MIXES` order."""
    groups: dict[tuple[tuple[str, float], ...], list[str]] = {}
    for suite, mix in FAULT_MIXES.items():
        groups.setdefault(mix, []).append(suite)
    return list(groups.items())


# -- one episode (runs in a worker process) ---------------------------------------------------


def _init_worker() -> None:
    # Each worker is one of several on a shared CPU: no nested thread pools.
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    os.environ.setdefault("MPLBACKEND", "Agg")


def _compact_trace(trace: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    out = []
    for e in trace:
        node = e.get("node")
        if node == "act":
            r = e.get("result") or {}
            out.append({"node": "act", "op": e.get("op"),
                        "result": {"ok": bool(r.get("ok")), "failure": r.get("failure", ""),
                                   "moved": bool(r.get("moved")), "message": r.get("message", "")}})
        elif node == "verify":
            v = e.get("verdict") or {}
            out.append({"node": "verify", "op": e.get("op"),
                        "verdict": {"success": bool(v.get("success")), "checks": v.get("checks", {}),
                                    "reason": v.get("reason", "")}})
        elif node in ("plan", "perceive", "reflect"):
            keep = {k: e.get(k) for k in ("op", "ok", "diagnosis", "action", "refusal", "missing",
                                          "error", "objects") if k in e}
            out.append({"node": node, **keep})
    return out


def _judge_dict(j) -> dict[str, Any]:
    d = j.to_dict()
    out = {k: d.get(k) for k in ("success", "family", "checks", "reason", "target_grasped",
                                 "distractors_grasped", "distractors_in_container")}
    for k in ("chain_completed", "chain_length"):   # a chain's measure (CALVIN's)
        if k in (d.get("measures") or {}):
            out[k] = d["measures"][k]
    return out


_ORACLE_FAILURES = (("closed on nothing", "missed_grasp"), ("IK", "unreachable"),
                    ("reachable spot", "unreachable"), ("ended with contact", "collision"),
                    ("ended with", "blocked"))


def _oracle_trace(failure: str) -> list[dict[str, Any]]:
    if not failure:
        return []
    kind = next((k for text, k in _ORACLE_FAILURES if text in failure), "")
    grasp = any(w in failure for w in ("grasp", "above the target", "closed on nothing"))
    op = ("oracle grasp: " if grasp else "oracle: ") + failure
    return [{"node": "act", "op": op,
             "result": {"ok": False, "failure": kind, "moved": True, "message": failure}}]


def run_job(job: dict[str, Any]) -> dict[str, Any]:
    """Run one episode job; its record (see :mod:`unimanip.sim.metrics` for the keys
    the metrics read)."""
    from unimanip.sim import metrics
    from unimanip.sim.scene import load_scene

    scene = load_scene(job["task"])
    cfg = sim_config_for(job)
    folder = None
    if job.get("episode_dirs"):
        folder = Path(job["out_dir"]) / "episodes" / job["key"].rsplit("/", 1)[0].replace("/", "__")
    rec: dict[str, Any] = {k: job[k] for k in ("key", "suite", "task", "title", "task_format",
                                                "has_distractors", "trial", "seed", "agent",
                                                "variant", "brain", "perception", "faults",
                                                "config")}
    rec["size"] = "x".join(str(v) for v in job["size"])
    rec["variation"] = cfg.variation
    if job["agent"] == "oracle":
        from unimanip.sim.episode import run_oracle_episode

        video = (folder / "episode.gif") if (folder is not None and job.get("record_video")) else None
        res = run_oracle_episode(scene, seed=job["seed"], robot=job.get("robot"), config=cfg,
                                 video_path=video)
        rec.update(success=bool(res.success), judge=_judge_dict(res.judge),
                   status="succeeded" if not res.failure else "failed",
                   message=res.failure or "oracle finished", trace=_oracle_trace(res.failure),
                   reflections=[], wall_time_s=round(res.wall_time_s, 3),
                   sim_time_s=round(res.sim_time_s, 3), timings_ms={}, fault_log=[],
                   perturbation_log=res.perturbation_log, plan=list(res.steps))
        rec["perception"] = "ground truth"
        rec["brain"] = "scripted"
    else:
        from unimanip.agent.config import AgentConfig
        from unimanip.sim.agent_episode import run_agent_episode

        if job["agent"] == "open-loop":
            acfg = AgentConfig(rik=True, cfp=True, fdr=False, seed=job["seed"],
                               memory=job.get("use_memory", False))
        else:
            acfg = AgentConfig.for_variant(job["variant"], seed=job["seed"],
                                           memory=job.get("use_memory", False))
        mem_dir = Path(job["memory_dir"]) if job.get("memory_dir") else None
        ep = run_agent_episode(scene, seed=job["seed"], robot=job.get("robot"),
                               brain=job["brain"], brain_kwargs=job.get("brain_kwargs") or {},
                               perception=job["perception"], variant=job["variant"] or "V3",
                               sim_config=cfg, agent_config=acfg, out_dir=folder,
                               record_video=bool(job.get("record_video")), memory_dir=mem_dir,
                               use_memory=bool(job.get("use_memory")))
        rec.update(success=bool(ep.success), judge=_judge_dict(ep.judge), status=ep.status,
                   message=ep.message, trace=_compact_trace(ep.trace),
                   reflections=[{k: r.get(k) for k in ("diagnosis", "action", "repair", "outcome",
                                                       "op")} for r in ep.reflections],
                   wall_time_s=round(ep.wall_time_s, 3), sim_time_s=round(ep.sim_time_s, 3),
                   timings_ms={k: round(v, 1) for k, v in ep.timings_ms.items()},
                   fault_log=ep.fault_log, perturbation_log=ep.perturbation_log,
                   plan=[_op_text(o) for o in ep.plan])
        rec["perception"] = ep.perception + (" (ground truth)" if ep.ground_truth_perception else "")
    if rec["judge"].get("family") == "chain":
        rec["chain_completed"] = int(rec["judge"].get("chain_completed") or 0)
        rec["chain_length"] = int(rec["judge"].get("chain_length") or 0)
    rec["partial_success"] = metrics.partial_success(rec)
    rec["distractor_grasped"] = metrics.distractor_grasped(rec)
    rec["failure_category"] = metrics.assign_failure_category(rec)
    rec["first_failure_category"] = metrics.first_failure_category(rec)
    rec["episode_dir"] = str(folder) if folder is not None else None
    rec["finished_at"] = time.strftime("%Y-%m-%dT%H:%M:%S")
    return rec


def _op_text(raw: dict) -> str:
    args = ", ".join(f"{k}={v!r}" for k, v in (raw.get("args") or {}).items())
    return f"{raw.get('tool')}({args})"


def _run_job_safe(job: dict[str, Any]) -> tuple[bool, dict[str, Any]]:
    """(True, record) or (False, error record): one broken episode does not stop the rest.

    An exception inside the episode (the agent or the simulator raised) is the episode's
    outcome: a failed record with ``status="crashed"``, category ``other`` and the error
    text; it counts in the metrics like any failure (``--retry-crashed`` reruns those).
    Only a job that cannot even start (a bad job) is an error record.
    """
    try:
        return True, run_job(job)
    except KeyboardInterrupt:
        raise
    except Exception as exc:  # any error inside an episode is its outcome (logged)
        text = f"{type(exc).__name__}: {exc}"
        log.warning("episode %s crashed: %s", job["key"], text)
        log.debug("episode %s crashed", job["key"], exc_info=True)
        try:
            return True, crashed_record(job, text)
        except (KeyError, TypeError):  # pragma: no cover - the job itself is malformed
            return False, {"key": job.get("key"), "error": text,
                           "finished_at": time.strftime("%Y-%m-%dT%H:%M:%S")}


def crashed_record(job: dict[str, Any], error: str) -> dict[str, Any]:
    """The record of an episode that raised: a failure with category ``other``."""
    from unimanip.sim import metrics

    rec: dict[str, Any] = {k: job[k] for k in ("key", "suite", "task", "title", "task_format",
                                                "has_distractors", "trial", "seed", "agent",
                                                "variant", "brain", "perception", "faults",
                                                "config")}
    rec.update(size="x".join(str(v) for v in job["size"]), variation=job.get("variation", "none"),
               success=False, judge={},
               status="crashed", message=error, error=error, trace=[], reflections=[],
               wall_time_s=None, sim_time_s=None, timings_ms={}, fault_log=[], plan=[],
               partial_success=False, distractor_grasped=False,
               failure_category=metrics.OTHER, first_failure_category=metrics.OTHER,
               episode_dir=None, finished_at=time.strftime("%Y-%m-%dT%H:%M:%S"))
    return rec


# -- the runner -------------------------------------------------------------------------------


def load_results(path: Path, retry_crashed: bool = False) -> dict[str, dict[str, Any]]:
    """Finished records by key from a ``results.jsonl`` (a torn last line is ignored; the
    last record of a key wins; crashed episodes are left out with ``retry_crashed``)."""
    done: dict[str, dict[str, Any]] = {}
    path = Path(path)
    if not path.exists():
        return done
    for line in path.read_text().splitlines():
        line = line.strip()
        if not line:
            continue
        try:
            rec = json.loads(line)
        except json.JSONDecodeError:
            log.warning("%s: skipping a line that is not JSON (an interrupted write)", path)
            continue
        if not (isinstance(rec, dict) and "key" in rec and "task" in rec):
            continue
        if retry_crashed and rec.get("status") == "crashed":
            done.pop(rec["key"], None)
            continue
        done[rec["key"]] = rec
    return done


@dataclass
class EvalRun:
    records: list[dict[str, Any]]
    """One per job that has a result, in job order (reused and new)."""
    reused: int
    ran: int
    errors: list[dict[str, Any]]
    """Jobs that could not start (not counted in the metrics; rerun next time)."""
    wall_time_s: float
    missing_suites: list[str] = field(default_factory=list)


ProgressFn = Callable[[dict[str, Any]], None]


def run_evaluation(jobs: Sequence[dict[str, Any]], out_dir: Path, workers: int = 1,
                   on_progress: Optional[ProgressFn] = None, fresh: bool = False,
                   retry_crashed: bool = False, executor: str = "local") -> EvalRun:
    """Run the jobs ``out_dir/results.jsonl`` lacks (all of them with ``fresh``; crashed
    ones again with ``retry_crashed``).

    ``on_progress`` gets ``{"event": "start", "total", "to_run", "reused"}`` once, then
    ``{"event": "episode", "done", "to_run", "record" | "error"}`` after each episode.
    KeyboardInterrupt cancels what has not started; every finished episode is on disk.
    ``executor`` names where episodes run (:data:`unimanip.sim.executors.EXECUTORS`:
    ``local`` process pool, ``ray`` tasks); an unknown one is an EvalError before
    anything runs. Either way the records are the same: this function keeps them.
    """
    from unimanip.sim.executors import get_executor

    execute = get_executor(executor)
    start = time.perf_counter()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    results_path = out_dir / RESULTS_FILE
    if fresh and results_path.exists():
        results_path.replace(out_dir / (RESULTS_FILE + ".old"))
    done = load_results(results_path, retry_crashed=retry_crashed)
    _end_with_newline(results_path)
    todo = [dict(j, out_dir=str(out_dir)) for j in jobs if j["key"] not in done]
    reused = len(jobs) - len(todo)
    notify = on_progress or (lambda e: None)
    notify({"event": "start", "total": len(jobs), "to_run": len(todo), "reused": reused})
    errors: list[dict[str, Any]] = []
    n_done = 0

    def finish(ok: bool, rec: dict[str, Any]) -> None:
        nonlocal n_done
        n_done += 1
        target = results_path if ok else out_dir / ERRORS_FILE
        with open(target, "a") as fh:
            fh.write(json.dumps(rec, default=json_default) + "\n")
        if ok:
            done[rec["key"]] = rec
        else:
            errors.append(rec)
        notify({"event": "episode", "done": n_done, "to_run": len(todo),
                ("record" if ok else "error"): rec})

    if todo:
        execute(todo, workers, finish)
    records = [done[j["key"]] for j in jobs if j["key"] in done]
    return EvalRun(records=records, reused=reused, ran=n_done, errors=errors,
                   wall_time_s=time.perf_counter() - start)


def _end_with_newline(path: Path) -> None:
    """Close a torn last line (an interrupted write) so the next record starts its own."""
    if path.exists() and path.stat().st_size:
        with open(path, "rb+") as fh:
            fh.seek(-1, os.SEEK_END)
            if fh.read(1) != b"\n":
                fh.write(b"\n")
