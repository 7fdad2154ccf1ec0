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
from typing import Optional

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


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class TaskSpec(_Strict):
    family: TaskFamily
    target: str
    """Instance id of the object to move."""
    container: str
    """Instance id of the container (put_in / put_on) or reference object (move_to)."""


class Region(_Strict):
    """An axis-aligned box on the table top, base frame, metres."""

    x: tuple[float, float] = (0.24, 0.52)
    y: tuple[float, float] = (-0.24, 0.24)

    @model_validator(mode="after")
    def _ordered(self):
        if self.x[0] >= self.x[1] or self.y[0] >= self.y[1]:
            raise ValueError("region bounds must be (low, high) with low < high")
        return self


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
            if ref not in ids:
                raise ValueError(f"task.{role} {ref!r} is not among the scene's objects ({', '.join(ids)})")
        if self.task.target == self.task.container:
            raise ValueError("task.target and task.container must be different objects")
        return self

    @property
    def distractors(self) -> list[str]:
        """Instance ids of every object that is neither target nor container."""
        keep = {self.task.target, self.task.container}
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

    library = load_object_library()
    for i, o in enumerate(scene.objects):
        if o.object not in library:
            raise SceneError(
                f"{source}: objects.{i}.object: unknown object {o.object!r}; "
                f"known objects: {', '.join(sorted(library))}"
            )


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
