"""Textures on pybullet bodies: procedural surface detail for library objects, and any
image on any body (the table).

The pictures themselves come from :mod:`unimanip.sim.surface_detail` (pure numpy); this
module writes them as PNG files, loads them into a pybullet client and puts them on a
body's visual shape.

How TinyRenderer (``ER_TINY_RENDERER``) combines a texture with the visual shape's
``rgbaColor`` -- measured with pybullet 3.2.7 on a textured quad under ambient-only light:
it **multiplies** them channel by channel (a grey-128 texel under rgba (1, 0, 0) reads
(128, 0, 0); under (0.5, 0.5, 0.5) it reads 64). A red fruit cannot get a green calyx
by scaling red, so a textured body's ``rgbaColor`` is white and its colour lives in the
texture. It samples the nearest texel (no filtering) and repeats the texture outside
[0, 1]; v = 1 is the PNG's first row.

pybullet keeps every ``loadTexture`` (ids only grow, the same file loaded twice is two
textures) until ``resetSimulation`` or ``disconnect`` frees them (measured: 2000 loads of
a 256 x 128 texture held ~370 MB, released by a reset). Textures are therefore loaded
once per body spawned, never cached across resets (their ids would go stale).

PNG files go to one temporary folder per process (removed at exit), named by a hash of
their content, so each image is written once however many bodies use it.
"""

from __future__ import annotations

import atexit
import functools
import hashlib
import logging
import os
import shutil
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Optional

import numpy as np

from unimanip.sim.surface_detail import (
    TexturedMesh,
    detail_kind,
    table_texture,
    textured_mesh,
)

if TYPE_CHECKING:  # objects imports this module; the spec is only a type here
    from unimanip.sim.objects import ObjectSpec

__all__ = ["TexturedMesh", "apply_texture", "create_visual_shape", "object_texture",
           "table_texture", "texture_body", "texture_file", "visual_rgba"]

log = logging.getLogger(__name__)

WHITE = (1.0, 1.0, 1.0, 1.0)
"""rgbaColor of a textured body: TinyRenderer multiplies it into the texture."""

_cache: dict[str, object] = {}


def _cache_dir() -> Path:
    """This process's texture folder (a fresh one after a fork: pids differ)."""
    pid = os.getpid()
    if _cache.get("pid") != pid:
        folder = Path(tempfile.mkdtemp(prefix=f"unimanip-textures-{pid}-"))
        _cache.update(pid=pid, dir=folder)
        atexit.register(_remove, folder, pid)
    return _cache["dir"]  # type: ignore[return-value]


def _remove(folder: Path, pid: int) -> None:
    if os.getpid() == pid:  # a forked child must not delete its parent's folder
        shutil.rmtree(folder, ignore_errors=True)


def texture_file(image: np.ndarray) -> Path:
    """The PNG file of an (H, W, 3) uint8 image, written once per content."""
    img = np.ascontiguousarray(np.asarray(image, dtype=np.uint8))
    if img.ndim != 3 or img.shape[2] != 3:
        raise ValueError(f"a texture is an (H, W, 3) uint8 image, got shape {img.shape}")
    key = hashlib.sha1(img.tobytes() + str(img.shape).encode()).hexdigest()[:20]
    path = _cache_dir() / f"{key}.png"
    if not path.exists():
        from PIL import Image

        tmp = path.with_suffix(f".{os.getpid()}.tmp.png")
        Image.fromarray(img).save(tmp)
        os.replace(tmp, path)
    return path


def apply_texture(client: int, body: int, link: int, image: np.ndarray,
                  alpha: float = 1.0) -> int:
    """Put ``image`` ((H, W, 3) uint8) on link ``link`` (-1 = base) of ``body``.

    Sets the link's rgbaColor to white (opacity ``alpha``), because TinyRenderer
    multiplies the two (see the module docstring): the image carries the colour.
    Returns the texture id.
    """
    import pybullet as p

    tex = p.loadTexture(str(texture_file(image)), physicsClientId=client)
    if tex < 0:
        raise RuntimeError(f"pybullet could not load a texture for body {body}")
    p.changeVisualShape(body, link, textureUniqueId=tex, rgbaColor=[1.0, 1.0, 1.0, float(alpha)],
                        physicsClientId=client)
    return tex


@functools.lru_cache(maxsize=256)
def object_texture(spec: "ObjectSpec") -> Optional[TexturedMesh]:
    """The textured visual mesh of ``spec``, or None for objects with no surface detail
    (they keep the flat-colour path). Computed once per spec."""
    kind = detail_kind(spec.category, spec.shape, spec.material)
    if kind is None or spec.is_fixture:
        return None
    mesh = spec.body_geometry().visual
    try:
        return textured_mesh(mesh, kind, spec.rgba[:3], spec.extents_m, spec.name,
                             star_points=spec.geometry.star_points)
    except (ValueError, FloatingPointError, np.linalg.LinAlgError) as exc:
        # Detail is cosmetic: an odd user shape keeps its flat colour rather than failing.
        log.warning("no surface detail for %s: %s", spec.name, exc)
        return None


def visual_rgba(spec: "ObjectSpec") -> tuple[float, float, float, float]:
    """The rgbaColor a spawned body of ``spec`` carries: white (at the spec's opacity)
    when its colour is in a texture, else the spec's own."""
    if object_texture(spec) is None:
        return tuple(spec.rgba)  # type: ignore[return-value]
    return (*WHITE[:3], spec.rgba[3])


def create_visual_shape(client: int, spec: "ObjectSpec") -> int:
    """A pybullet visual shape for ``spec``: UV-mapped and white when it has surface
    detail (call :func:`texture_body` on the body made with it), else the flat mesh in
    the spec's colour."""
    import pybullet as p

    tm = object_texture(spec)
    if tm is None:
        mesh = spec.body_geometry().visual
        return p.createVisualShape(
            p.GEOM_MESH, vertices=mesh.vertices.tolist(), indices=mesh.indices.ravel().tolist(),
            normals=mesh.normals.tolist(), rgbaColor=list(spec.rgba),
            specularColor=[0.1, 0.1, 0.1], physicsClientId=client)
    return p.createVisualShape(
        p.GEOM_MESH, vertices=tm.vertices.tolist(), indices=tm.indices.ravel().tolist(),
        normals=tm.normals.tolist(), uvs=tm.uvs.tolist(), rgbaColor=list(visual_rgba(spec)),
        specularColor=[0.1, 0.1, 0.1], physicsClientId=client)


def texture_body(client: int, body: int, spec: "ObjectSpec") -> Optional[int]:
    """Load and apply ``spec``'s texture to ``body`` (made with
    :func:`create_visual_shape`); the texture id, or None when it has no detail."""
    tm = object_texture(spec)
    if tm is None:
        return None
    return apply_texture(client, body, -1, tm.image, alpha=spec.rgba[3])
