"""The scene format: a YAML file validated by typed models.

A scene names the robot, the table, the objects and how they are placed (fixed or
seeded random, collision-free and within reach), and the task: the command text, its
family, the target and the container or reference object. Named scenes ship as
package data (``unimanip/sim/scenes/*.yaml``); a user's own file loads the same way::

    name: my_scene
    suite: custom
    command: put the orange in the yellow plate
    task: {family: put_in, target: orange, container: yellow_plate}
    objects:
      - object: orange
      - object: yellow_plate
        xy: [0.40, -0.12]
      - object: apple              # a distractor

Errors name the file and the offending field.
"""

from __future__ import annotations

import enum
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Literal, Optional

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from unimanip.errors import SceneError


class TaskFamily(str, enum.Enum):
    """What success means; each family has a judge and an oracle in ``unimanip.sim``."""

    PUT_IN = "put_in"
    """The target ends inside the container (plate, bowl, basket)."""
    PUT_ON = "put_on"
    """The target ends resting on top of the container object (e.g. a cube on a cube)."""
    MOVE_TO = "move_to"
    """The target ends on the table next to the reference object."""
    MULTI_PLACE = "multi_place"
    """Several objects each end in or on their own container (``task.goals``): sorting
    trash into bins, preparing breakfast, sorting breads."""
    OPEN_DRAWER = "open_drawer"
    """The target cabinet's drawer ends pulled out at least ``OPEN_MIN_M``."""
    CLOSE_DRAWER = "close_drawer"
    """The target cabinet's drawer (which starts open) ends within ``CLOSED_MAX_M`` of shut."""
    PRESS_BUTTON = "press_button"
    """The target button's cap was pushed down to its full travel (within a tolerance)."""
    POUR = "pour"
    """The contents of the target vessel (an open bottle the scene fills with water
    drops, ``objects[].fill``) end in the container: at least ``POUR_MIN_FRACTION`` of
    the drops."""


PLACE_FAMILIES = (TaskFamily.PUT_IN, TaskFamily.PUT_ON, TaskFamily.MOVE_TO)
"""The single-target families: ``task.target`` and ``task.container`` are required."""
TWO_OBJECT_FAMILIES = PLACE_FAMILIES + (TaskFamily.POUR,)
"""Families that need exactly ``task.target`` and ``task.container`` (no goals)."""
FILLABLE_SHAPES = ("bottle",)
"""Shape classes an object placement may ``fill`` (open vessels a drop cannot leave by
itself while the vessel stands)."""
FIXTURE_FAMILIES = {TaskFamily.OPEN_DRAWER: "cabinet", TaskFamily.CLOSE_DRAWER: "cabinet",
                    TaskFamily.PRESS_BUTTON: "button"}
"""The articulated families and the fixture shape their target must be."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Goal(_Strict):
    """One placement of a multi_place task: ``target`` ends ``relation`` ``container``."""

    target: str
    relation: Literal["in", "on"] = "in"
    """``in``: inside a container (plate, bowl, bin); ``on``: resting on top of it."""
    container: str


class TaskSpec(_Strict):
    family: TaskFamily
    target: Optional[str] = None
    """Instance id of the object to move (the fixture to operate for the articulated
    families); for multi_place the first goal's target unless given."""
    container: Optional[str] = None
    """Instance id of the container (put_in / put_on) or reference object (move_to); for
    multi_place the first goal's container; none for the articulated families."""
    goals: tuple[Goal, ...] = ()
    """multi_place only: every placement the command asks for, in the command's order."""

    @model_validator(mode="before")
    @classmethod
    def _first_goal(cls, data):
        if isinstance(data, dict) and data.get("goals") and data.get("family") == "multi_place":
            first = data["goals"][0]
            if isinstance(first, dict):
                data = {**data}
                data.setdefault("target", first.get("target"))
                data.setdefault("container", first.get("container"))
        return data

    @model_validator(mode="after")
    def _fields_for_family(self):
        f = self.family
        if f in TWO_OBJECT_FAMILIES:
            if self.target is None or self.container is None:
                raise ValueError(f"a {f.value} task needs both target and container")
            if self.goals:
                raise ValueError(f"goals: only multi_place tasks list goals, not {f.value}")
        elif f is TaskFamily.MULTI_PLACE:
            if not self.goals:
                raise ValueError("goals: a multi_place task lists at least one goal")
            targets = [g.target for g in self.goals]
            if len(set(targets)) != len(targets):
                raise ValueError("goals: each object can have only one goal")
        else:
            if self.target is None:
                raise ValueError(f"a {f.value} task needs a target (the fixture)")
            if self.container is not None or self.goals:
                raise ValueError(f"a {f.value} task has a target only (no container, goals)")
        return self

    @property
    def all_goals(self) -> tuple[Goal, ...]:
        """The placements to make: ``goals``, or the one put_in / put_on goal."""
        if self.goals:
            return self.goals
        if self.family in (TaskFamily.PUT_IN, TaskFamily.PUT_ON):
            rel = "in" if self.family is TaskFamily.PUT_IN else "on"
            return (Goal(target=self.target, relation=rel, container=self.container),)
        return ()

    @property
    def objects(self) -> list[str]:
        """Instance ids the task names (targets, containers, the fixture), no repeats."""
        ids = [self.target, self.container] + [i for g in self.goals for i in (g.target, g.container)]
        return list(dict.fromkeys(i for i in ids if i is not None))


class Region(_Strict):
    """An axis-aligned box on the table top, base frame, metres."""

    x: tuple[float, float] = (0.24, 0.52)
    y: tuple[float, float] = (-0.24, 0.24)

    @model_validator(mode="after")
    def _ordered(self):
        if self.x[0] >= self.x[1] or self.y[0] >= self.y[1]:
            raise ValueError("region bounds must be (low, high) with low < high")
        return self


class Fill(_Strict):
    """Loose contents of an open vessel: water as small, light, slippery spheres.

    They are spawned in layers inside the vessel when the scene is built and settle
    with it; a judge counts where they end. Sizes in metres, mass per drop in kg.
    """

    count: int = Field(30, ge=1, le=60)
    """Number of drops (each is one rigid body: more cost simulation time)."""
    radius_m: float = Field(0.006, ge=0.003, le=0.012)
    mass_kg: float = Field(0.001, gt=0.0, le=0.02)
    """Mass of one drop (a 6 mm water sphere is 0.9 g)."""
    lateral_friction: float = Field(0.1, ge=0.0, le=1.0)
    """Low: the drops slide out of a tilted vessel like a liquid would."""
    rgba: tuple[float, float, float, float] = (0.25, 0.55, 0.95, 1.0)


class ObjectPlacement(_Strict):
    object: str
    """Key in the object library, e.g. ``orange`` or ``yellow_plate``."""
    id: Optional[str] = None
    """Instance id; defaults to the object key (give one when an object appears twice)."""
    xy: Optional[tuple[float, float]] = None
    """Fixed position on the table, base frame, metres; random within ``region`` if absent."""
    yaw: Optional[float] = None
    """Fixed heading about +z, radians; uniform random if absent."""
    region: Optional[Region] = None
    """Where a random position may fall; the scene's ``placement.region`` if absent."""
    joint_m: Optional[float] = None
    """Fixtures only: initial position of the moving part (drawer opening, button
    depression), metres; 0 (closed / released) if absent."""
    fill: Optional[Fill] = None
    """Open vessels only (a bottle): what it holds at the start, e.g. ``fill: {count: 30}``."""

    @property
    def instance_id(self) -> str:
        return self.id or self.object


class Placement(_Strict):
    region: Region = Region()
    min_gap_m: float = Field(0.025, ge=0.0)
    """Smallest horizontal gap between two objects' footprints, metres."""
    min_separation_target_m: float = Field(0.06, ge=0.0)
    """For move_to: extra gap between target and reference so that doing nothing fails."""
    max_tries: int = Field(2000, ge=1)


class TableSpec(_Strict):
    size_m: tuple[float, float] = (1.0, 1.2)
    """Table top extent along base x and y, metres."""
    x_offset_m: float = -0.15
    """Where the table's near edge is along base x (the robot stands near it)."""
    rgba: tuple[float, float, float, float] = (0.72, 0.62, 0.50, 1.0)


class Scene(_Strict):
    name: str
    suite: str = "custom"
    """Which evaluation suite lists the scene (``vla``, ``clutter``, ``custom``, ...)."""
    title: str = ""
    """The task as the paper's table names it."""
    task_format: str = ""
    """The paper's category, e.g. ``Put U in S``."""
    command: str
    task: TaskSpec
    robot: str = "a1"
    table: TableSpec = TableSpec()
    placement: Placement = Placement()
    objects: list[ObjectPlacement]
    description: str = ""

    @model_validator(mode="after")
    def _consistent(self):
        ids = [o.instance_id for o in self.objects]
        dupes = sorted({i for i in ids if ids.count(i) > 1})
        if dupes:
            raise ValueError(f"object ids appear twice: {', '.join(dupes)} (give each an 'id')")
        for role in ("target", "container"):
            ref = getattr(self.task, role)
            if ref is not None and ref not in ids:
                raise ValueError(f"task.{role} {ref!r} is not among the scene's objects ({', '.join(ids)})")
        if self.task.target == self.task.container:
            raise ValueError("task.target and task.container must be different objects")
        for i, g in enumerate(self.task.goals):
            for role in ("target", "container"):
                ref = getattr(g, role)
                if ref not in ids:
                    raise ValueError(f"task.goals.{i}.{role} {ref!r} is not among the scene's "
                                     f"objects ({', '.join(ids)})")
            if g.target == g.container:
                raise ValueError(f"task.goals.{i}: target and container must be different objects")
        return self

    @property
    def distractors(self) -> list[str]:
        """Instance ids of every object that is neither target nor container."""
        keep = set(self.task.objects)
        return [o.instance_id for o in self.objects if o.instance_id not in keep]

    def placement_of(self, instance_id: str) -> ObjectPlacement:
        for o in self.objects:
            if o.instance_id == instance_id:
                return o
        raise KeyError(instance_id)


def _format_validation(err: ValidationError) -> str:
    first = err.errors()[0]
    where = ".".join(str(p) for p in first["loc"]) or "(top level)"
    more = f" (+{err.error_count() - 1} more)" if err.error_count() > 1 else ""
    return f"{where}: {first['msg']}{more}"


def parse_scene(data: object, source: str = "<scene>") -> Scene:
    """Validate a scene from already-parsed YAML data; SceneError says what is wrong."""
    if not isinstance(data, dict):
        raise SceneError(f"{source}: a scene must be a mapping of fields, got {type(data).__name__}")
    try:
        scene = Scene.model_validate(data)
    except ValidationError as err:
        raise SceneError(f"{source}: {_format_validation(err)}") from None
    _check_objects_known(scene, source)
    return scene


def _check_objects_known(scene: Scene, source: str) -> None:
    from unimanip.sim.objects import load_object_library

    library = load_object_library(extensions=True)
    for i, o in enumerate(scene.objects):
        if o.object not in library:
            raise SceneError(
                f"{source}: objects.{i}.object: unknown object {o.object!r}; "
                f"known objects: {', '.join(sorted(library))}"
            )
        spec = library[o.object]
        if o.joint_m is not None:
            if not spec.is_fixture:
                raise SceneError(f"{source}: objects.{i}.joint_m: {o.object!r} is not a fixture")
            if not 0.0 <= o.joint_m <= spec.geometry.travel_m:
                raise SceneError(f"{source}: objects.{i}.joint_m: {o.joint_m} is outside "
                                 f"[0, {spec.geometry.travel_m}]")
        if o.fill is not None:
            if spec.shape not in FILLABLE_SHAPES:
                raise SceneError(f"{source}: objects.{i}.fill: only an open vessel "
                                 f"({', '.join(FILLABLE_SHAPES)}) can be filled, not {o.object!r}")
            _check_fill_fits(o.fill, spec, f"{source}: objects.{i}.fill")
    family = scene.task.family
    if family is TaskFamily.POUR:
        vessel = scene.placement_of(scene.task.target)
        if vessel.fill is None:
            raise SceneError(f"{source}: task.target: a pour task needs a filled vessel; "
                             f"give {vessel.instance_id!r} a 'fill'")
        if not library[scene.placement_of(scene.task.container).object].is_container:
            raise SceneError(f"{source}: task.container: {scene.task.container!r} is not a "
                             "container to pour into")
    if family in FIXTURE_FAMILIES:
        spec = library[scene.placement_of(scene.task.target).object]
        if spec.shape != FIXTURE_FAMILIES[family]:
            raise SceneError(f"{source}: task.target: a {family.value} task operates a "
                             f"{FIXTURE_FAMILIES[family]}, not {spec.name!r}")
    else:
        for iid in scene.task.objects:
            if library[scene.placement_of(iid).object].is_fixture:
                raise SceneError(f"{source}: task: {iid!r} is a fixture; it cannot be "
                                 f"moved or filled by a {family.value} task")


def _check_fill_fits(fill: Fill, spec, where: str) -> None:
    from unimanip.sim.objects import fill_positions

    try:
        fill_positions(fill.count, fill.radius_m, spec)
    except ValueError as err:
        raise SceneError(f"{where}: {err}") from None


def load_scene_file(path: Path) -> Scene:
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as err:
        raise SceneError(f"cannot read scene file {path}: {err.strerror}") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        at = f" at line {mark.line + 1}" if mark else ""
        raise SceneError(f"{path}: not valid YAML{at}: {getattr(err, 'problem', err)}") from None
    return parse_scene(data, source=str(path))


def _scenes_dir() -> Path:
    return Path(str(resources.files("unimanip.sim.scenes")))


PICK_AND_PLACE_SUITES = ("vla", "clutter")
"""The suites of the paper's 24 pick-and-place scenes (Tables I-IV)."""


def pick_and_place_scenes() -> dict[str, "Scene"]:
    """The 24 pick-and-place scenes (suites ``vla`` and ``clutter``), by name."""
    return {n: s for n, s in named_scenes().items() if s.suite in PICK_AND_PLACE_SUITES}


@lru_cache(maxsize=1)
def named_scenes() -> dict[str, Scene]:
    """Every scene shipped with the package, by name, in suite then file order."""
    scenes: dict[str, Scene] = {}
    for path in sorted(_scenes_dir().glob("*.yaml")):
        scene = load_scene_file(path)
        if scene.name in scenes:
            raise SceneError(f"two packaged scenes are named {scene.name!r}")
        scenes[scene.name] = scene
    return scenes


def load_scene(name_or_path: str | Path) -> Scene:
    """A named scene, or a scene file when the argument is a path to one."""
    text = str(name_or_path)
    scenes = named_scenes()
    if text in scenes:
        return scenes[text]
    path = Path(text)
    if path.suffix in (".yaml", ".yml") or path.exists():
        if not path.exists():
            raise SceneError(f"scene file {path} does not exist")
        return load_scene_file(path)
    close = [n for n in scenes if text.lower() in n] or list(scenes)
    raise SceneError(
        f"unknown scene {text!r}; known scenes: {', '.join(close)} "
        "(or give a path to a scene .yaml file; `unimanip scenes list` shows all)"
    )
