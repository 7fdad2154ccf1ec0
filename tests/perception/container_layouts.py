"""Scenes of containers of every size and shape, for the perception tests and
``benchmarks/containers.py``.

Each scene is a few objects at fixed places under the wrist camera: bowls of 10-25 cm
in several colours, plates, trays, frames, pallets, pans, open boxes, bins, rings, peg
boards, cubes and packing boxes. The objects are world objects built in the scene
(``define``, from the simulator's shape classes), sized like everyday and toy things;
nothing here is read by the perception side, which sees only the rendered frames. The
sizes are the scenes' own choices, varied on purpose so that a prior fitted to one
library object fails: a 10 cm bowl 3.5 cm deep, a 12 cm one 3 cm deep (CLIPort's and
Code-as-Policies' footprint, the ring look-alike), 16 / 20 / 25 cm ones 5-8 cm deep.
"""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
EXTERNAL_LIBS = [str(ROOT / "sim" / "external" / "data" / f)
                 for f in ("vima_objects.yaml", "cliport_objects.yaml")]

RGBA = {   # plain colours, sRGB 0-1
    "red": (0.85, 0.12, 0.12), "green": (0.20, 0.65, 0.25), "blue": (0.15, 0.30, 0.85),
    "yellow": (0.95, 0.85, 0.15), "white": (0.93, 0.93, 0.92), "purple": (0.55, 0.25, 0.65),
    "orange": (0.95, 0.55, 0.15), "pink": (0.96, 0.58, 0.72), "grey": (0.5, 0.5, 0.5),
    "brown": (0.61, 0.46, 0.37), "cyan": (0.46, 0.72, 0.70), "beige": (0.90, 0.84, 0.68),
    "black": (0.12, 0.12, 0.12),
}


def _bowl(diam: float, depth: float, colour: str) -> dict:
    # a bowl's floor is about half its rim (everyday bowls: 0.4-0.6)
    return {"category": "bowl", "shape": "bowl", "material": "plastic", "role": "container",
            "colour": colour, "rgba": [*RGBA[colour], 1.0], "extents_m": [diam, diam, depth],
            "mass_kg": 0.3, "geometry": {"floor_thickness_m": 0.004, "wall_thickness_m": 0.004,
                                         "floor_radius_m": round(0.25 * diam + 0.01, 3),
                                         "segments": 28}}


def _plate(diam: float, height: float, colour: str) -> dict:
    return {"category": "plate", "shape": "plate", "material": "plastic", "role": "container",
            "colour": colour, "rgba": [*RGBA[colour], 1.0], "extents_m": [diam, diam, height],
            "mass_kg": 0.3, "geometry": {"floor_thickness_m": 0.005, "wall_thickness_m": 0.004,
                                         "floor_radius_m": round(0.36 * diam, 3), "segments": 32}}


def _open_box(category: str, ext, colour: str, wall: float = 0.004) -> dict:
    """An open-top rectangular box (a tray when shallow, a box or bin when deep)."""
    return {"category": category, "shape": "basket", "material": "plastic", "role": "container",
            "colour": colour, "rgba": [*RGBA[colour], 1.0], "extents_m": list(ext),
            "mass_kg": 0.4, "geometry": {"floor_thickness_m": wall, "wall_thickness_m": wall}}


def _frame(side: float, bar: float, colour: str) -> dict:
    return {"category": "frame", "shape": "frame", "material": "plastic", "role": "container",
            "colour": colour, "rgba": [*RGBA[colour], 1.0], "extents_m": [side, side, 0.01],
            "mass_kg": 0.3, "geometry": {"wall_thickness_m": bar}}


def _slab(category: str, ext, colour: str, role: str = "container") -> dict:
    """A solid flat slab (a pallet) or a closed box (a cube, a packing box)."""
    return {"category": category, "shape": "box", "material": "wood", "role": role,
            "colour": colour, "rgba": [*RGBA[colour], 1.0], "extents_m": list(ext),
            "mass_kg": 0.3 if role == "container" else 0.04}


def _pan(diam: float, depth: float, colour: str) -> dict:
    # a pan's floor is most of its rim (steep low walls), unlike a plate's
    return {"category": "pan", "shape": "plate", "material": "ceramic", "role": "container",
            "colour": colour, "rgba": [*RGBA[colour], 1.0], "extents_m": [diam, diam, depth],
            "mass_kg": 0.4, "geometry": {"floor_thickness_m": 0.004, "wall_thickness_m": 0.004,
                                         "floor_radius_m": round(0.36 * diam, 3), "segments": 32}}


# kind (what the object truly is, for the confusion table) -> entries and places.
# Places: x 0.34-0.48 and y -0.15-0.15 (metres, base frame) are seen whole by the scan.
SCENES: dict[str, list[tuple[str, str, dict, tuple[float, float]]]] = {
    "bowls_10_12": [
        ("bowl", "bowl_10_red", _bowl(0.10, 0.035, "red"), (0.36, -0.10)),
        ("bowl", "bowl_12_green", _bowl(0.12, 0.03, "green"), (0.36, 0.08)),
    ],
    "bowl_12_white": [
        ("bowl", "bowl_12_white", _bowl(0.12, 0.03, "white"), (0.50, -0.02)),
        ("cube", "red_cube", {}, (0.38, 0.02)),
    ],
    "bowls_10_12_b": [
        ("bowl", "bowl_10_blue", _bowl(0.10, 0.035, "blue"), (0.36, 0.10)),
        ("bowl", "bowl_12_brown", _bowl(0.12, 0.03, "brown"), (0.36, -0.08)),
        ("bowl", "bowl_12_yellow", _bowl(0.12, 0.03, "yellow"), (0.50, 0.02)),
    ],
    "bowls_16_20": [
        ("bowl", "bowl_16_purple", _bowl(0.16, 0.05, "purple"), (0.40, -0.13)),
        ("bowl", "bowl_20_orange", _bowl(0.20, 0.07, "orange"), (0.42, 0.12)),
    ],
    "bowl_25": [
        ("bowl", "bowl_25_grey", _bowl(0.25, 0.08, "grey"), (0.42, 0.0)),
    ],
    "ring_beside_bowl": [
        ("ring", "green_ring", {}, (0.38, -0.10)),
        ("bowl", "bowl_12_pink", _bowl(0.12, 0.03, "pink"), (0.40, 0.08)),
        ("cube", "red_cube", {}, (0.50, -0.06)),
    ],
    "plate": [
        ("plate", "plate_18_blue", _plate(0.18, 0.02, "blue"), (0.40, -0.06)),
        ("cube", "yellow_cube", {}, (0.42, 0.14)),
    ],
    "pan": [
        ("pan", "pan_20_black", _pan(0.20, 0.04, "black"), (0.40, 0.0)),
    ],
    "tray": [
        ("tray", "tray_white", _open_box("tray", (0.26, 0.18, 0.025), "white"), (0.40, -0.05)),
        ("cube", "yellow_cube", {}, (0.42, 0.16)),
    ],
    "frame": [
        ("frame", "frame_16_purple", _frame(0.16, 0.02, "purple"), (0.40, -0.08)),
        ("cube", "blue_cube", {}, (0.42, 0.12)),
    ],
    "frame_b": [
        ("frame", "frame_20_yellow", _frame(0.20, 0.028, "yellow"), (0.42, 0.0)),
    ],
    "pallet": [
        ("pallet", "pallet_red", _slab("pallet", (0.19, 0.16, 0.03), "red"), (0.40, -0.07)),
        ("cube", "green_cube", {}, (0.42, 0.14)),
    ],
    "box": [
        ("box", "box_brown", _open_box("box", (0.21, 0.15, 0.05), "brown"), (0.40, -0.06)),
        ("cube", "packing_box_blue", _slab("box", (0.05, 0.045, 0.04), "blue", "both"),
         (0.42, 0.14)),
    ],
    "bin": [
        ("bin", "blue_bin", {}, (0.40, -0.06)),
        ("cube", "blue_cube", {}, (0.42, 0.14)),
    ],
    "peg_board": [
        ("peg board", "peg_board", {}, (0.37, 0.02)),
        ("ring", "green_ring", {}, (0.47, -0.14)),
    ],
    "vima_frame": [
        ("frame", "vima_blue_frame", {}, (0.40, -0.08)),
        ("frame", "vima_red_square", {}, (0.42, 0.16)),
    ],
    "vima_pan": [
        ("pan", "vima_purple_pan", {}, (0.40, -0.08)),
        ("bowl", "vima_olive_bowl", {}, (0.42, 0.10)),
    ],
    "vima_pallet": [
        ("pallet", "vima_olive_pallet", {}, (0.40, -0.08)),
        ("box", "vima_cyan_container", {}, (0.42, 0.11)),
    ],
}


def scene_dict(name: str) -> dict:
    """The scene ``name`` of :data:`SCENES` in the scene file format (yaw 0.3 rad)."""
    objects, define = [], {}
    for _, iid, entry, xy in SCENES[name]:
        if entry:
            define[iid] = entry
        objects.append({"object": iid, "xy": list(xy), "yaw": 0.3})
    first = objects[0]["object"]
    return {"name": f"containers_{name}", "command": "lift the object",
            "task": {"family": "lift", "target": first}, "object_library": EXTERNAL_LIBS,
            "define": define, "objects": objects, "placement": {"min_gap_m": 0.0}}


def load(name: str):
    """The parsed :class:`unimanip.sim.scene.Scene` of ``name``."""
    from unimanip.sim.scene import parse_scene

    return parse_scene(scene_dict(name), f"container layout {name}", base_dir=ROOT)


def true_kinds(name: str) -> dict[str, str]:
    """Instance id -> the kind it truly is."""
    return {iid: kind for kind, iid, _, _ in SCENES[name]}
