"""Pictures and videos of the workcell for people: a fixed third-person camera
(used only for pictures, never given to the agent) and the wrist view."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from unimanip.sim.camera import RGBDCamera, look_at
from unimanip.embodiment import CameraIntrinsics
from unimanip.sim.world import SimWorld

log = logging.getLogger(__name__)

THIRD_PERSON_EYE_M = (1.05, -0.75, 0.70)
THIRD_PERSON_TARGET_M = (0.32, 0.0, 0.08)


def third_person_camera(world: SimWorld, width: int, height: int) -> tuple[RGBDCamera, np.ndarray]:
    """The fixed scene camera (about 55° horizontal field of view) and its pose."""
    f = 0.9 * width
    intr = CameraIntrinsics(width, height, f, f, width / 2 - 0.5, height / 2 - 0.5)
    # The world's light (SimConfig.variation); its own exposure is right (a person's camera).
    return (RGBDCamera(world.client, intr, noise=None, lighting=world.lighting),
            look_at(THIRD_PERSON_EYE_M, THIRD_PERSON_TARGET_M))


def depth_to_rgb(depth: np.ndarray, max_m: float = 1.0) -> np.ndarray:
    """A depth image as a colour picture (near = bright); invalid pixels black."""
    from matplotlib import colormaps

    d = np.clip(depth / max_m, 0.0, 1.0)
    rgb = (colormaps["viridis"](1.0 - d)[..., :3] * 255).astype(np.uint8)
    rgb[depth <= 0] = 0
    return rgb


def _resize_nearest(img: np.ndarray, height: int) -> np.ndarray:
    rows = np.linspace(0, img.shape[0] - 1, height).round().astype(int)
    width = int(round(img.shape[1] * height / img.shape[0]))
    cols = np.linspace(0, img.shape[1] - 1, width).round().astype(int)
    return img[rows][:, cols]


def side_by_side(*images: np.ndarray) -> np.ndarray:
    """Images scaled to the first one's height and joined left to right."""
    h = images[0].shape[0]
    return np.concatenate([_resize_nearest(im, h) if im.shape[0] != h else im for im in images], axis=1)


def save_scene_picture(path: Path, third_rgb: np.ndarray, wrist_rgb: np.ndarray,
                       wrist_depth: np.ndarray, title: str) -> Path:
    """A three-panel PNG: third-person view, wrist RGB, wrist depth."""
    from unimanip.plotting import pyplot, save_png

    plt = pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2), dpi=100)
    for ax, img, name in zip(axes, (third_rgb, wrist_rgb, depth_to_rgb(wrist_depth)),
                             ("third-person (pictures only)", "wrist RGB (D435)", "wrist depth")):
        ax.imshow(img)
        ax.set_title(name, fontsize=10)
        ax.axis("off")
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    return save_png(fig, path, tight=False)


class VideoRecorder:
    """Records third-person and wrist frames at ``fps`` of simulated time into a GIF."""

    def __init__(self, world: SimWorld, wrist_camera_link: int, fps: float | None = None,
                 width: int | None = None, height: int | None = None) -> None:
        cfg = world.config
        self.world = world
        self.fps = fps or cfg.video_fps
        self.camera, self.camera_T = third_person_camera(world, width or cfg.video_width,
                                                         height or cfg.video_height)
        w = width or cfg.video_width
        h = height or cfg.video_height
        f = 615.0 * h / 480.0
        # As the agent saw it: the world's light, the wrist camera's exposure and balance.
        self.wrist = RGBDCamera(world.client, CameraIntrinsics(w, h, f, f, w / 2 - 0.5, h / 2 - 0.5),
                                noise=None, lighting=world.lighting,
                                response=world.camera_response)
        self.wrist_link = wrist_camera_link
        self.frames: list[np.ndarray] = []
        self._next_t = world.sim_time_s
        world.add_step_callback(self._on_step)

    def _on_step(self, world: SimWorld) -> None:
        if world.sim_time_s + 1e-9 < self._next_t:
            return
        self._next_t += 1.0 / self.fps
        self.capture()

    def capture(self) -> None:
        third = self.camera.render_rgb(self.camera_T)
        # Where the camera really is (the calibration error included), as the agent saw.
        wrist = self.wrist.render_rgb(self.world.camera_pose()
                                      if self.wrist_link == self.world.camera_link
                                      else self.world.link_pose(self.wrist_link))
        self.frames.append(side_by_side(third, wrist))

    def save(self, path: Path) -> Path:
        import imageio.v3 as iio

        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        if not self.frames:
            self.capture()
        iio.imwrite(path, np.stack(self.frames), duration=1000.0 / self.fps, loop=0)
        log.info("wrote %d frames to %s", len(self.frames), path)
        return path
