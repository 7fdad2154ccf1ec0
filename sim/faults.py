"""Fault injection: seeded, configured failures for testing the agent's recovery.

The simulator may use ground truth to inject a fault -- it is the simulator -- but the
agent side sees nothing of it beyond the physical (or sensor) effect: nothing about
faults appears in an ``Observation`` or in any value ``SimEmbodiment`` returns. What
happened is written to ``SimWorld.fault_log`` (simulator side, for evaluation reports).

Faults are configured by ``SimConfig.faults`` (see :func:`parse_faults` for the text
form, e.g. ``"grasp_slip,depth_noise_burst:frames=3"``):

``grasp_slip``
    The first time the scene's target is held and has been carried ``min_lift_m`` up
    and a seeded ``min_lateral_m .. min_lateral_m + lateral_jitter_m`` sideways from
    where it was grasped, it slips out: the weld assist lets go, the finger pads stop
    colliding with it until it has fallen clear, and the still-closing fingers close on
    nothing. It is not re-welded until the gripper has been opened again.
``target_displaced``
    The first time the gripper is commanded to close near the target, the target is
    moved, before the fingers move, by a seeded ``min_shift_m .. max_shift_m`` in a
    seeded direction to a free, reachable table spot outside the fingers (a vessel's
    loose contents move with it).
Neither grasp_slip nor target_displaced applies when the task's target is a fixed
fixture (a cabinet, a button): the world logs them as skipped.

``depth_noise_burst``
    A window of ``frames`` consecutive observations, starting a seeded 0 ..
    ``start_within - 1`` frames after the first gripper command, gets heavy depth
    noise: Gaussian ``sigma_m``, ``hole_fraction`` of the pixels dropped to 0 and
    ``streaks`` flying-pixel streaks. On top of that, what an active-stereo camera does
    to non-matte surfaces (an object's ``surface`` in the library): a *transparent*
    object (a clear bottle) reads the depth of what is behind it (with ``see_through``
    = 1), a *reflective* one (a metal-jacketed battery) loses ``reflective_hole_fraction``
    of its pixels and the rest scatter by ``reflective_sigma_m``. Colour is unchanged.
``tight_clearance``
    A tall, fixed, thin square post (``height_m``, ``width_m`` a side, dark grey: a lamp
    rod; thinner than any bottle, so perception names it nothing) stands on the
    table on the straight line from the first carried object to its container, a
    seeded ``min_fraction .. max_fraction`` of the way, at least ``task_gap_m`` from
    those two objects' footprints and ``min_gap_m`` from the others' (moved sideways up to ``max_offset_m`` if the line has no
    such spot). It is there from the first frame, in plain view: a carry that plans
    around what it sees passes it, a straight or joint-space move from the object to
    its container runs into it. Skipped (logged) for a task that carries nothing (a
    drawer, a button) or when no spot keeps the gap.
``perception_miss``
    The first ``frames`` observations are rendered with the target moved far out of
    view and put back (same pose and velocity) before anything steps: depth, colour,
    shadows and the simulator's segmentation all show what lies behind it, so the
    labelled oracle perception backend misses it too. (Bullet drops the target's cached
    contacts on the move, so later physics may differ from a fault-free run at the
    1e-13 m level.)

Every fault draws from its own seeded stream (from the world's seed, the scene name
and the fault's kind), so adding one fault does not change another's draws, and a
world without faults is bit-identical to one built before faults existed.
"""

from __future__ import annotations

import logging
import math
import zlib
from collections.abc import Callable, Iterable
from typing import TYPE_CHECKING, Any

import numpy as np
import pybullet as p
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from unimanip.errors import ConfigError
from unimanip.geometry import quat_xyzw

if TYPE_CHECKING:  # pragma: no cover
    from unimanip.sim.camera import RGBDFrame
    from unimanip.sim.world import SimWorld

log = logging.getLogger(__name__)

FAULT_KINDS: tuple[str, ...] = ("grasp_slip", "target_displaced", "depth_noise_burst",
                                "perception_miss", "tight_clearance")
"""Every fault kind, in the order the text form lists them."""

MOVING_FAULTS: tuple[str, ...] = ("grasp_slip", "target_displaced")
"""The faults that move the target; they skip a fixed fixture."""

FAULT_DEFAULTS: dict[str, dict[str, float | int]] = {
    "grasp_slip": {
        "count": 1,             # slips per episode
        "min_lift_m": 0.04,     # carried at least this far up from where it was grasped
        "min_lateral_m": 0.03,  # ... and at least this (+ seeded jitter) sideways
        "lateral_jitter_m": 0.02,
    },
    "target_displaced": {
        "count": 1,             # displacements per episode
        "near_xy_m": 0.06,      # a close command counts when the tcp is this near (xy)
        "min_shift_m": 0.04,
        "max_shift_m": 0.08,
        "fallback_max_shift_m": 0.14,  # farther only if no spot in range (long targets)
        "settle_s": 0.2,        # physics time to settle the moved target
    },
    "depth_noise_burst": {
        "frames": 2,            # consecutive corrupted observations
        "start_within": 3,      # window starts 0 .. start_within-1 frames after the first gripper command
        "sigma_m": 0.015,
        "hole_fraction": 0.05,
        "streaks": 4,
        "see_through": 1,       # 1: transparent objects read what is behind them
        "reflective_hole_fraction": 0.5,
        "reflective_sigma_m": 0.03,
    },
    "perception_miss": {
        "frames": 4,            # the first N observations miss the target (one scan)
    },
    "tight_clearance": {
        # Taller than a carry at the 0.20 m transit height reaches over (with the held
        # object below the fingers), lower than the fingertips of a look from 0.40 m
        # (about 0.28 m) and than the 0.30 m ceiling a planned path may climb to.
        "height_m": 0.24,
        "width_m": 0.015,
        "min_gap_m": 0.03,      # from every other object's footprint (room for open fingers)
        "task_gap_m": 0.035,    # from the carried object's and its container's footprints
        "min_fraction": 0.2,    # of the way from the object to its container
        "max_fraction": 0.8,
        "max_offset_m": 0.08,   # sideways off the line, if no spot on it keeps the gap
    },
}
"""Each kind's parameters and their defaults; ints stay ints (counts, frames)."""

def _known_kinds_text() -> str:
    return ", ".join(FAULT_KINDS) + " (or 'none')"


class FaultSpec(BaseModel):
    """One configured fault: its kind and its parameters (defaults filled in)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    kind: str
    """One of :data:`FAULT_KINDS`."""
    params: dict[str, float | int] = Field(default_factory=dict)
    """The kind's parameters (see :data:`FAULT_DEFAULTS`); missing ones get defaults."""

    @field_validator("kind")
    @classmethod
    def _known_kind(cls, v: str) -> str:
        v = v.strip()
        if v not in FAULT_KINDS:
            raise ValueError(f"unknown fault {v!r}; known faults: {_known_kinds_text()}")
        return v

    @model_validator(mode="after")
    def _fill_params(self) -> FaultSpec:
        defaults = FAULT_DEFAULTS[self.kind]
        unknown = sorted(set(self.params) - set(defaults))
        if unknown:
            raise ValueError(f"fault {self.kind} has no parameter {', '.join(unknown)}; "
                             f"its parameters: {', '.join(defaults)}")
        filled: dict[str, float | int] = {}
        for name, default in defaults.items():
            value = self.params.get(name, default)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value):
                raise ValueError(f"fault {self.kind}: {name} must be a finite number, got {value!r}")
            if isinstance(default, int):
                if float(value) != int(value):
                    raise ValueError(f"fault {self.kind}: {name} must be a whole number, got {value!r}")
                value = int(value)
            else:
                value = float(value)
            if value < 0:
                raise ValueError(f"fault {self.kind}: {name} must be >= 0, got {value!r}")
            filled[name] = value
        if self.kind == "target_displaced" and filled["min_shift_m"] > filled["max_shift_m"]:
            raise ValueError("fault target_displaced: min_shift_m must be <= max_shift_m")
        if self.kind == "tight_clearance":
            if not 0 <= filled["min_fraction"] <= filled["max_fraction"] <= 1:
                raise ValueError("fault tight_clearance: need 0 <= min_fraction <= max_fraction <= 1")
            if filled["height_m"] <= 0 or filled["width_m"] <= 0:
                raise ValueError("fault tight_clearance: height_m and width_m must be > 0")
        if self.kind == "depth_noise_burst":
            for name in ("hole_fraction", "reflective_hole_fraction", "see_through"):
                if filled[name] > 1:
                    raise ValueError(f"fault depth_noise_burst: {name} must be in [0, 1]")
            if filled["start_within"] < 1:
                raise ValueError("fault depth_noise_burst: start_within must be >= 1")
        object.__setattr__(self, "params", filled)
        return self

    def __getitem__(self, name: str) -> float | int:
        return self.params[name]

    def __str__(self) -> str:
        """The text form, with the parameters that differ from the defaults."""
        changed = [f"{k}={v}" for k, v in self.params.items() if v != FAULT_DEFAULTS[self.kind][k]]
        return ":".join([self.kind, *changed])


def _number(text: str) -> float | int:
    try:
        return int(text)
    except ValueError:
        return float(text)


def _parse_one(text: str) -> FaultSpec:
    kind, *assignments = [part.strip() for part in text.split(":")]
    if kind not in FAULT_KINDS:
        raise ConfigError(f"unknown fault {kind!r}; known faults: {_known_kinds_text()}")
    params: dict[str, Any] = {}
    for a in assignments:
        name, eq, value = a.partition("=")
        if not eq or not name.strip():
            raise ConfigError(f"fault {text!r}: parameters are name=value, got {a!r} "
                              f"(e.g. depth_noise_burst:frames=3)")
        try:
            params[name.strip()] = _number(value.strip())
        except ValueError:
            raise ConfigError(f"fault {text!r}: {name.strip()} must be a number, got {value.strip()!r}") from None
    return _validate({"kind": kind, "params": params})


def _validate(data: Any) -> FaultSpec:
    try:
        return FaultSpec.model_validate(data)
    except ValidationError as err:
        msg = err.errors()[0]["msg"].removeprefix("Value error, ")
        raise ConfigError(msg) from None


def parse_faults(spec: str | FaultSpec | Iterable[str | FaultSpec | dict] | None) -> tuple[FaultSpec, ...]:
    """Faults from their text form or a list; ConfigError names what is wrong.

    ``"grasp_slip"``, ``"grasp_slip,depth_noise_burst"``, ``"depth_noise_burst:frames=3"``
    (parameters ``name=value`` after the kind, separated by ``:``), ``"none"`` or ``""``
    (no faults). A list may mix such strings, ``FaultSpec`` and ``{"kind": ..,
    "params": ..}`` mappings. Each kind may appear once (use ``count`` for more).
    """
    if spec is None:
        return ()
    items: list[Any]
    if isinstance(spec, (str, FaultSpec, dict)):
        items = [spec]
    else:
        items = list(spec)
    out: list[FaultSpec] = []
    for item in items:
        if isinstance(item, FaultSpec):
            out.append(item)
        elif isinstance(item, dict):
            out.append(_validate(item))
        elif isinstance(item, str):
            for part in item.split(","):
                part = part.strip()
                if part and part.lower() != "none":
                    out.append(_parse_one(part))
        else:
            raise ConfigError(f"a fault is a name like 'grasp_slip' or a FaultSpec, got {item!r}; "
                              f"known faults: {_known_kinds_text()}")
    kinds = [f.kind for f in out]
    twice = sorted({k for k in kinds if kinds.count(k) > 1})
    if twice:
        raise ConfigError(f"fault {', '.join(twice)} is given twice; give it once "
                          "(grasp_slip and target_displaced take count=N)")
    return tuple(out)


# --------------------------------------------------------------------------- injector


class FaultInjector:
    """Injects a world's configured faults through hooks in the world and the body.

    ``SimWorld`` builds one (always; with no faults every hook does nothing and no step
    callback is registered). Hooks: a step callback (grasp_slip),
    :meth:`before_gripper` from ``SimEmbodiment.set_gripper`` (target_displaced, and
    the start of the depth_noise_burst window), :meth:`render` from
    ``SimEmbodiment.observe`` (perception_miss, depth_noise_burst).
    """

    def __init__(self, world: SimWorld, faults: Iterable[FaultSpec | str] | str,
                 rng: np.random.Generator) -> None:
        self.world = world
        # Parsed again: ``SimConfig.model_copy(update=...)`` skips the config's validator.
        self.faults: dict[str, FaultSpec] = {f.kind: f for f in parse_faults(faults)}
        base = int(rng.integers(2**62))
        # A fixed fixture (a cabinet, a button) can neither slip from the fingers nor be
        # nudged across the table: those faults do not apply to it (logged, not injected).
        target_spec = getattr(world.objects.get(world.scene.task.target), "spec", None)
        if target_spec is not None and target_spec.role == "fixture":
            for kind in MOVING_FAULTS:
                if self.faults.pop(kind, None) is not None:
                    self._log(kind, skipped=f"{world.scene.task.target} is a fixed fixture")
        # One stream per kind: adding a fault does not change another's draws.
        self.rng = {k: np.random.default_rng([base, zlib.crc32(k.encode())]) for k in self.faults}
        self.frames_observed = 0
        self._first_gripper_frame: int | None = None
        if "grasp_slip" in self.faults:
            f = self.faults["grasp_slip"]
            self._slips_left = f["count"]
            self._slip_lateral_m = f["min_lateral_m"] + f["lateral_jitter_m"] * float(self.rng["grasp_slip"].random())
            self._held_from: np.ndarray | None = None
            self._falling: dict | None = None
            world.add_step_callback(self._after_step)
        if "target_displaced" in self.faults:
            self._displacements_left = self.faults["target_displaced"]["count"]
        if "depth_noise_burst" in self.faults:
            f = self.faults["depth_noise_burst"]
            self._burst_offset = int(self.rng["depth_noise_burst"].integers(f["start_within"]))
        self.post_id: int | None = None
        """pybullet body of the tight_clearance post (None without one)."""
        if "tight_clearance" in self.faults:
            self._place_post(self.faults["tight_clearance"])

    @property
    def active(self) -> bool:
        return bool(self.faults)

    @property
    def target(self):
        return self.world.objects[self.world.scene.task.target]

    def _log(self, kind: str, **what: Any) -> dict:
        entry = {"kind": kind, "sim_time_s": round(self.world.sim_time_s, 4), **what}
        self.world.fault_log.append(entry)
        log.info("fault %s: %s", kind, what)
        return entry

    # -- grasp_slip ---------------------------------------------------------------------

    def _target_held(self) -> bool:
        """Held by the weld assist, or squeezed by both pads of a closing gripper.

        The weld may come late (it waits for the pads to stop, and a friction grasp can
        creep through the lift), so the pads' contact counts from the first moment.
        """
        w, body = self.world, self.target.body_id
        return w.held_body == body or (w._gripper_closing and w.fingers_touching(body))

    def _after_step(self, world: SimWorld) -> None:
        if self._falling is not None:
            self._fall_step()
            return
        if self._slips_left <= 0:
            return
        if not self._target_held():
            self._held_from = None
            return
        xyz = world.body_pose(self.target.body_id)[:3, 3]
        if self._held_from is None:
            self._held_from = xyz.copy()
            return
        lift = float(xyz[2] - self._held_from[2])
        lateral = float(np.hypot(*(xyz[:2] - self._held_from[:2])))
        if lift >= self.faults["grasp_slip"]["min_lift_m"] and lateral >= self._slip_lateral_m:
            self._slip(xyz, lift, lateral)

    def _finger_pairs(self) -> list[tuple[int, int]]:
        return [(f, -1) for f in self.world.finger_idx]

    def _set_finger_collision(self, enable: bool) -> None:
        w = self.world
        for finger, link in self._finger_pairs():
            p.setCollisionFilterPair(w.robot_id, self.target.body_id, finger, link, int(enable),
                                     physicsClientId=w.client)

    def _slip(self, xyz: np.ndarray, lift: float, lateral: float) -> None:
        w, body = self.world, self.target.body_id
        self._slips_left -= 1
        self._held_from = None
        w.release_weld()
        w.weld_blocked.add(body)  # no new weld until the gripper opens again
        self._set_finger_collision(False)
        entry = self._log("grasp_slip", object=self.target.instance_id, phase="transport",
                          lift_m=round(lift, 4), lateral_m=round(lateral, 4),
                          threshold_lateral_m=round(self._slip_lateral_m, 4),
                          slipped_at_xyz=[round(float(v), 4) for v in xyz])
        self._falling = {"entry": entry, "t0": w.sim_time_s, "clear": False}

    def _fall_step(self) -> None:
        """Keep the pads from touching the falling target until it has fallen clear."""
        w, body, state = self.world, self.target.body_id, self._falling
        if not state["clear"]:
            clear = not any(p.getClosestPoints(w.robot_id, body, 0.005, linkIndexA=f,
                                               physicsClientId=w.client) for f in w.finger_idx)
            if clear or w.sim_time_s - state["t0"] > 2.0:
                self._set_finger_collision(True)
                state["clear"] = True
            else:
                # The world re-enables pairs it filtered for one step: keep ours off.
                self._set_finger_collision(False)
                return
        # Report where it came to rest (for evaluation), then stop watching.
        if w.object_speed(self.target.instance_id) < 0.01 or w.sim_time_s - state["t0"] > 3.0:
            xyz = w.body_pose(body)[:3, 3]
            lo, _ = w.object_aabb(self.target.instance_id)
            state["entry"]["landed_xyz"] = [round(float(v), 4) for v in xyz]
            state["entry"]["landed_bottom_z_m"] = round(float(lo[2]), 4)
            state["entry"]["landed_after_s"] = round(w.sim_time_s - state["t0"], 3)
            self._falling = None

    # -- target_displaced ----------------------------------------------------------------

    def before_gripper(self, width_m: float) -> None:
        """Hook: ``SimEmbodiment.set_gripper`` is about to command ``width_m``."""
        if not self.faults:
            return
        if self._first_gripper_frame is None:
            self._first_gripper_frame = self.frames_observed
        if "target_displaced" in self.faults and self._displacements_left > 0:
            w = self.world
            if width_m < w.gripper_opening() - 0.002:
                tcp = w.link_pose(w.tcp_link)[:3, 3]
                obj = w.body_pose(self.target.body_id)[:3, 3]
                if np.hypot(*(tcp[:2] - obj[:2])) <= self.faults["target_displaced"]["near_xy_m"]:
                    self._displacements_left -= 1
                    self._displace()

    def _finger_zone(self) -> tuple[np.ndarray, np.ndarray]:
        """(world_T_zone, half extents) of the gap between the finger pads, as a box.

        A target left in this box would still be caught by the closing fingers; one
        touching the fingers themselves is caught by the robot clearance check.
        """
        w = self.world
        tcp_T = w.link_pose(w.tcp_link)
        tcp_inv = np.linalg.inv(tcp_T)
        boxes = []
        for f in w.finger_idx:
            lo, hi = (np.asarray(v) for v in p.getAABB(w.robot_id, f, physicsClientId=w.client))
            corners = np.array(np.meshgrid(*zip(lo, hi))).T.reshape(-1, 3)
            local = (tcp_inv[:3, :3] @ corners.T).T + tcp_inv[:3, 3]
            boxes.append((local.min(axis=0), local.max(axis=0)))
        lo = np.minimum(boxes[0][0], boxes[1][0])
        hi = np.maximum(boxes[0][1], boxes[1][1])
        # The closing axis is the one the two fingers sit apart along; between them the
        # gap is bounded by their inner faces.
        centres = [(b[0] + b[1]) / 2 for b in boxes]
        axis = int(np.argmax(np.abs(centres[0] - centres[1])))
        first, second = sorted(boxes, key=lambda b: b[0][axis] + b[1][axis])
        lo[axis], hi[axis] = first[1][axis], second[0][axis]
        if lo[axis] > hi[axis]:  # closed (or AABBs overlapping): a thin slab at the middle
            mid = (lo[axis] + hi[axis]) / 2
            lo[axis], hi[axis] = mid, mid
        lo, hi = lo - 0.005, hi + 0.005
        zone_T = tcp_T.copy()
        zone_T[:3, 3] = (tcp_T @ np.append((lo + hi) / 2, 1.0))[:3]
        return zone_T, (hi - lo) / 2

    def _spot_ok(self, xy: np.ndarray) -> bool:
        """Table, reach and footprint checks for the target's centre at ``xy``."""
        w, tgt = self.world, self.target
        x, y = float(xy[0]), float(xy[1])
        if not (0.22 <= x <= 0.55 and abs(y) <= 0.3):
            return False
        if not w.spec.min_reach_m <= math.hypot(x, y) <= w.spec.reach_m:
            return False
        t = w.scene.table
        r = tgt.spec.footprint_radius_m
        if not (t.x_offset_m + r <= x <= t.x_offset_m + t.size_m[0] - r
                and -t.size_m[1] / 2 + r <= y <= t.size_m[1] / 2 - r):
            return False
        for other in w.objects.values():
            if other is tgt:
                continue
            oxy = w.body_pose(other.body_id)[:2, 3]
            if math.hypot(x - oxy[0], y - oxy[1]) < r + other.spec.footprint_radius_m + 0.005:
                return False
        return True

    def _displace(self) -> None:
        w, tgt, f = self.world, self.target, self.faults["target_displaced"]
        rng = self.rng["target_displaced"]
        c = w.client
        pos, orn = p.getBasePositionAndOrientation(tgt.body_id, physicsClientId=c)
        pos = np.asarray(pos)
        T_before = w.body_pose(tgt.body_id)
        # Same orientation, set down on the table top. A pad may have propped it up or
        # tilted it while the gripper came down: then its resting tilt, at today's heading.
        T_now = w.body_pose(tgt.body_id)
        R_init = tgt.initial_T[:3, :3]
        if T_now[:3, 2] @ R_init[:, 2] < math.cos(math.radians(3)):
            dyaw = _heading(T_now[:3, :3]) - _heading(R_init)
            rest = np.eye(4)
            rest[:3, :3] = _rot_z(dyaw) @ R_init
            orn = tuple(quat_xyzw(rest))
            T_now = rest
        lo = tgt.spec.world_aabb(T_now)[0]
        z_new = float(0.0005 - (lo[2] - T_now[2, 3]))  # lowest point 0.5 mm above the table top
        angle0 = float(rng.uniform(-math.pi, math.pi))
        shift0 = float(rng.uniform(f["min_shift_m"], f["max_shift_m"]))
        # The seeded draw first; then the other directions nearest to it, then other shifts.
        shifts = [shift0] + [float(v) for v in np.linspace(f["min_shift_m"], f["max_shift_m"], 5)]
        # A long target held across its middle cannot leave the fingers within 8 cm of
        # sideways travel: only then, farther, up to fallback_max_shift_m.
        shifts += [float(v) for v in np.arange(f["max_shift_m"] + 0.01, f["fallback_max_shift_m"] + 1e-9, 0.01)]
        turns = [0] + [s * k for k in range(1, 9) for s in (1, -1)][:-1]
        zone_T, zone_half = self._finger_zone()
        zone_col = p.createCollisionShape(p.GEOM_BOX, halfExtents=list(zone_half), physicsClientId=c)
        zone = p.createMultiBody(0, zone_col, -1, list(zone_T[:3, 3]),
                                 list(quat_xyzw(zone_T)), physicsClientId=c)
        chosen = None
        try:
            for shift in shifts:
                for k in turns:
                    angle = angle0 + k * 2 * math.pi / 16
                    xy = pos[:2] + shift * np.array([math.cos(angle), math.sin(angle)])
                    if not self._spot_ok(xy):
                        continue
                    new = [float(xy[0]), float(xy[1]), z_new]
                    p.resetBasePositionAndOrientation(tgt.body_id, new, orn, physicsClientId=c)
                    blocked = p.getClosestPoints(zone, tgt.body_id, 0.0, physicsClientId=c) or \
                        p.getClosestPoints(w.robot_id, tgt.body_id, 0.003, physicsClientId=c) or any(
                            p.getClosestPoints(o.body_id, tgt.body_id, 0.003, physicsClientId=c)
                            for o in w.objects.values() if o is not tgt)
                    if not blocked:
                        chosen = (xy, shift, angle)
                        break
                if chosen:
                    break
        finally:
            p.removeBody(zone, physicsClientId=c)
        if chosen is None:
            p.resetBasePositionAndOrientation(tgt.body_id, list(pos), orn, physicsClientId=c)
            self._log("target_displaced", object=tgt.instance_id, skipped="no free, reachable spot "
                      f"{f['min_shift_m']}-{f['fallback_max_shift_m']} m away outside the fingers")
            return
        xy, shift, angle = chosen
        p.resetBaseVelocity(tgt.body_id, [0, 0, 0], [0, 0, 0], physicsClientId=c)
        self._carry_contents(tgt.instance_id, T_before, w.body_pose(tgt.body_id))
        w.settle(f["settle_s"])
        now = w.body_pose(tgt.body_id)[:3, 3]
        self._log("target_displaced", object=tgt.instance_id,
                  from_xy=[round(float(v), 4) for v in pos[:2]],
                  to_xy=[round(float(v), 4) for v in now[:2]],
                  displacement_xy=[round(float(v), 4) for v in now[:2] - pos[:2]],
                  shift_m=round(float(shift), 4), direction_rad=round(float(angle), 4),
                  seeded_direction=bool(angle == angle0),
                  in_range=bool(shift <= f["max_shift_m"] + 1e-9))

    def _carry_contents(self, instance_id: str, T_before: np.ndarray, T_after: np.ndarray) -> None:
        """Move a vessel's loose contents (water drops) rigidly with it: a nudged bottle
        keeps its water, it is not left hanging in the air where the bottle was."""
        w = self.world
        move = T_after @ np.linalg.inv(T_before)
        for body in getattr(w, "particles", {}).get(instance_id, []):
            xyz, orn = p.getBasePositionAndOrientation(body, physicsClientId=w.client)
            p.resetBasePositionAndOrientation(body, list(move[:3, :3] @ np.asarray(xyz) + move[:3, 3]),
                                              orn, physicsClientId=w.client)
            p.resetBaseVelocity(body, [0, 0, 0], [0, 0, 0], physicsClientId=w.client)

    # -- tight_clearance -----------------------------------------------------------------

    def _post_spot(self, f: FaultSpec, pair: tuple[str, str]) -> np.ndarray | None:
        """A spot for the post on the line ``start`` -> ``end`` (xy), or beside it: the
        seeded fraction first, then the others nearest it; on the line before off it."""
        w = self.world
        rng = self.rng["tight_clearance"]
        start, end = (w.object_pose(i)[:2, 3] for i in pair)
        fractions = np.linspace(f["min_fraction"], f["max_fraction"], 9)
        first = float(rng.uniform(f["min_fraction"], f["max_fraction"]))
        fractions = sorted(fractions, key=lambda v: abs(v - first))
        fractions.insert(0, first)
        line = end - start
        normal = np.array([-line[1], line[0]]) / max(float(np.linalg.norm(line)), 1e-9)
        offsets = [0.0] + [s * d for d in np.arange(0.01, f["max_offset_m"] + 1e-9, 0.01)
                           for s in (1.0, -1.0)]
        boxes = [(w.object_aabb(i), f["task_gap_m"] if i in pair else f["min_gap_m"])
                 for i in w.objects]
        t = w.scene.table
        r = f["width_m"] / 2 * math.sqrt(2)   # the square's circumscribed circle
        for off in offsets:
            for frac in fractions:
                xy = start + frac * line + off * normal
                if not (t.x_offset_m + r <= xy[0] <= t.x_offset_m + t.size_m[0] - r
                        and abs(xy[1]) <= t.size_m[1] / 2 - r):
                    continue
                # Distance from the post's circle to each object's footprint rectangle.
                if all(float(np.hypot(*np.maximum(np.maximum(lo[:2] - xy, xy - hi[:2]), 0.0))) - r
                       >= gap for (lo, hi), gap in boxes):
                    return xy
        return None

    def _place_post(self, f: FaultSpec) -> None:
        """Stand the post between the first carried object and its container."""
        w = self.world
        task = w.scene.task
        # The first carry: the first goal's, or a pour's (the bottle to the bowl).
        goals = task.all_goals
        pair = (goals[0].target, goals[0].container) if goals else (task.target, task.container)
        if pair[1] is None or w.objects[pair[0]].spec.is_fixture:
            self._log("tight_clearance", skipped=f"the task carries nothing ({task.family.value})")
            return
        start = w.object_pose(pair[0])[:2, 3]
        end = w.object_pose(pair[1])[:2, 3]
        xy = self._post_spot(f, pair)
        if xy is None:
            self._log("tight_clearance", between=list(pair),
                      skipped=f"no spot {f['min_gap_m']} m clear of every object near the line")
            return
        c, h, half = w.client, f["height_m"], f["width_m"] / 2
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=[half, half, h / 2], physicsClientId=c)
        vis = p.createVisualShape(p.GEOM_BOX, halfExtents=[half, half, h / 2],
                                  rgbaColor=[0.22, 0.22, 0.24, 1.0], physicsClientId=c)
        # Mass 0: fixed to the table, like a lamp stand or a shelf upright.
        self.post_id = p.createMultiBody(0, col, vis, [float(xy[0]), float(xy[1]), h / 2],
                                         physicsClientId=c)
        p.changeDynamics(self.post_id, -1, lateralFriction=0.8, physicsClientId=c)
        along = float(np.dot(xy - start, end - start) / max(float(np.dot(end - start, end - start)), 1e-12))
        self._log("tight_clearance", between=list(pair),
                  xy_m=[round(float(v), 4) for v in xy], height_m=h, width_m=2 * half,
                  fraction=round(along, 3))

    # -- observation faults -------------------------------------------------------------

    def render(self, render_fn: Callable[[], RGBDFrame]) -> RGBDFrame:
        """Hook: ``SimEmbodiment.observe`` renders its frame through this."""
        frame_no = self.frames_observed
        self.frames_observed += 1
        if not self.faults:
            return render_fn()
        miss = self.faults.get("perception_miss")
        if miss is not None and frame_no < miss["frames"]:
            frame = self._render_without_target(render_fn)
            self._log("perception_miss", object=self.target.instance_id, frame=frame_no)
        else:
            frame = render_fn()
        burst = self.faults.get("depth_noise_burst")
        if burst is not None and self._first_gripper_frame is not None:
            start = self._first_gripper_frame + self._burst_offset
            if start <= frame_no < start + burst["frames"]:
                surfaces = self._surfaces(frame, render_fn, burst)
                frame.depth = self._burst(frame.depth, burst)
                self._log("depth_noise_burst", frame=frame_no, window=[start, start + burst["frames"]],
                          **surfaces)
        return frame

    def _surfaces(self, frame: RGBDFrame, render_fn: Callable[[], RGBDFrame],
                  f: FaultSpec) -> dict[str, list[str]]:
        """The burst's effect on the transparent and reflective objects in ``frame``
        (depth changed in place); returns which objects it changed, by surface."""
        seen: dict[str, list] = {"transparent": [], "reflective": []}
        for obj in self.world.objects.values():
            if obj.spec.surface in seen and (frame.segmentation == obj.body_id).any():
                seen[obj.spec.surface].append(obj)
        rng = self.rng["depth_noise_burst"]
        if seen["transparent"] and f["see_through"] >= 1:
            behind = self._render_without([o.body_id for o in seen["transparent"]], render_fn)
            mask = np.isin(frame.segmentation, [o.body_id for o in seen["transparent"]])
            frame.depth[mask] = behind.depth[mask]
        if seen["reflective"]:
            mask = np.isin(frame.segmentation, [o.body_id for o in seen["reflective"]])
            z = frame.depth[mask]
            z = z + np.float32(f["reflective_sigma_m"]) * rng.standard_normal(z.shape, dtype=np.float32)
            z[rng.random(z.shape) < f["reflective_hole_fraction"]] = 0.0
            frame.depth[mask] = z
        return {k: [o.instance_id for o in v] for k, v in seen.items() if v}

    def _render_without_target(self, render_fn: Callable[[], RGBDFrame]) -> RGBDFrame:
        """Render with the target far out of view, then put it back exactly (no step between)."""
        return self._render_without([self.target.body_id], render_fn)

    def _render_without(self, bodies: list[int], render_fn: Callable[[], RGBDFrame]) -> RGBDFrame:
        """Render with ``bodies`` far out of view, then put them back exactly (no step between)."""
        c = self.world.client
        saved = [(b, *p.getBasePositionAndOrientation(b, physicsClientId=c),
                  *p.getBaseVelocity(b, physicsClientId=c)) for b in bodies]
        for b, pos, orn, _, _ in saved:
            p.resetBasePositionAndOrientation(b, [pos[0], pos[1], pos[2] - 100.0], orn, physicsClientId=c)
        try:
            return render_fn()
        finally:
            for b, pos, orn, lin, ang in saved:
                p.resetBasePositionAndOrientation(b, pos, orn, physicsClientId=c)
                p.resetBaseVelocity(b, lin, ang, physicsClientId=c)

    def _burst(self, depth: np.ndarray, f: FaultSpec) -> np.ndarray:
        """Heavy depth corruption: Gaussian noise, holes and flying-pixel streaks."""
        rng = self.rng["depth_noise_burst"]
        z = depth.astype(np.float32, copy=True)
        h, w = z.shape
        valid = z > 0
        base = float(np.median(z[valid])) if valid.any() else 0.5
        z[valid] += np.float32(f["sigma_m"]) * rng.standard_normal(int(valid.sum()), dtype=np.float32)
        z[rng.random(z.shape) < f["hole_fraction"]] = 0.0
        for _ in range(int(f["streaks"])):
            # A two-pixel-wide streak whose depth runs from the surface towards the
            # camera: points flying in mid-air, as a bad stereo match smears them.
            r0, c0 = int(rng.integers(h)), int(rng.integers(w))
            angle = rng.uniform(0, 2 * math.pi)
            length = int(rng.integers(max(2, w // 8), max(3, w // 3)))
            t = np.linspace(0.0, 1.0, length)
            rr = np.clip(np.round(r0 + t * length * math.sin(angle)).astype(int), 0, h - 1)
            cc = np.clip(np.round(c0 + t * length * math.cos(angle)).astype(int), 0, w - 1)
            pull = rng.uniform(0.2, 0.6)
            for dr in (0, 1):
                r = np.clip(rr + dr, 0, h - 1)
                surface = np.where(z[r, cc] > 0, z[r, cc], base)
                z[r, cc] = surface * (1.0 - pull * t).astype(np.float32)
        z = (np.round(z.astype(np.float64) / 0.001) * 0.001).astype(np.float32)
        z[z < 0.11] = 0.0  # the sensor's minimum range: anything nearer reads invalid
        return z


def _heading(R: np.ndarray) -> float:
    """Heading of a rotation's x axis about world +z, radians."""
    return math.atan2(R[1, 0], R[0, 0])


def _rot_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
