"""Typed settings of the simulated workcell, with defaults that run."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator
from unimanip.sim.faults import FaultSpec, parse_faults


class SimConfig(BaseModel):
    model_config = ConfigDict(extra="forbid")

    timestep_s: float = Field(1.0 / 240.0, gt=0.0)
    """Physics step, seconds (pybullet's default 240 Hz)."""
    solver_iterations: int = Field(80, ge=10)
    """Constraint-solver iterations per step; more keeps grasps and stacks stiff."""
    wrist_width: int = Field(640, ge=32)
    """Wrist camera image width, pixels (D435 colour stream default)."""
    wrist_height: int = Field(480, ge=24)
    depth_noise: bool = True
    """Apply the D435 depth noise model (noise, holes at edges, min range)."""
    video_width: int = Field(320, ge=32)
    """Third-person video camera width, pixels."""
    video_height: int = Field(240, ge=24)
    video_fps: float = Field(6.0, gt=0.0)
    """Frames per simulated second recorded into videos."""
    settle_s: float = Field(1.0, ge=0.0)
    """Simulated time to let the scene come to rest after loading, seconds."""
    weld_assist: bool = True
    """Stiffen a friction grasp with a force-limited fixed constraint while BOTH fingers
    touch the object; removed as soon as the gripper is commanded open or the object
    leaves the fingers. Without it pybullet's soft contacts let held objects creep."""
    weld_max_force_n: float = Field(25.0, gt=0.0)
    """Largest force the weld assist may apply, newtons (≈ grip force × friction)."""
    contact_stop_force_n: float = Field(12.0, gt=0.0)
    """Normal force on an arm link (not the finger pads) that stops a trajectory, N."""
    finger_stop_force_n: float = Field(40.0, gt=0.0)
    """Normal force between a finger pad and the table that stops a trajectory, N."""
    goal_tolerance_rad: float = Field(0.01, gt=0.0)
    """Joint error under which a trajectory's last point counts as reached, radians."""
    settle_timeout_s: float = Field(1.5, gt=0.0)
    """Time allowed after a trajectory's last stamp to reach its end, seconds."""
    calibration_error_m: float = Field(0.0, ge=0.0, le=0.1)
    """Hand-eye calibration error of the wrist camera, translation part, metres.

    Drawn once per episode from the world's seed: a random direction of this length, in
    the camera's optical frame. The camera really sits at nominal ⊕ error (images are
    rendered from there) while the robot reports the nominal pose of its URDF, so what
    perception back-projects lands about this far from where it is. 0 = perfect."""
    calibration_error_rad: float = Field(0.0, ge=0.0, le=0.2)
    """Rotation part of the hand-eye calibration error, radians: a rotation of this angle
    about a random axis, drawn with the translation part (a point at depth z then moves
    about z × angle more). 0 = none."""
    friction_spread: float = Field(0.0, ge=0.0, lt=1.0)
    """Relative spread of the objects' lateral friction (dimensionless): each movable
    object's coefficient is multiplied by a seeded factor uniform in [1 - s, 1 + s]
    (never below ``unimanip.sim.world.MIN_LATERAL_FRICTION``). The table, the gripper
    pads and fixtures (drawers, buttons) keep theirs. 0 = the library's values."""
    variation: Literal["none", "standard", "wide"] = "none"
    """Seeded variation of the world (``unimanip.sim.variation``, docs/variation.md):
    ``standard`` varies each object's size (±20 %, graspables capped at the gripper's
    width) and colour (LCh hue ±8°, lightness ±10 %), the light's direction and
    intensity, the table's colour and the wrist camera's exposure (±0.3 EV) and white
    balance (±800 K around D65); ``wide`` about 1.75x those ranges. Drawn from the
    world's seed on streams of their own (placement draws unchanged). ``none`` (the
    library default) is the world as its tables describe it, bit for bit; ``unimanip
    eval`` defaults to ``standard``."""
    faults: tuple[FaultSpec, ...] = ()
    """Injected faults for testing failure recovery (``unimanip.sim.faults``): FaultSpecs
    or their text form, e.g. ``"grasp_slip,depth_noise_burst:frames=3"``; none by default."""

    @field_validator("faults", mode="before")
    @classmethod
    def _parse_faults(cls, v: Any) -> tuple[FaultSpec, ...]:
        # parse_faults raises ConfigError (not a ValueError), so pydantic passes it on
        # unwrapped: the CLI prints its message, which lists the known fault kinds.
        return parse_faults(v)
