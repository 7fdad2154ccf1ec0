"""YOLOE (ultralytics) as an open-vocabulary detector, on the user's local weights.

YOLOE is prompted with one *text embedding* per class (``YOLOE.set_classes(names,
embeddings)``). Those embeddings normally come from the model's CLIP text encoder
(MobileCLIP), which is a separate download and therefore not available offline. So the
detector takes the embeddings from, in order:

1. ``class_embeddings={"orange": vec, ...}`` given by the caller;
2. ``embeddings_file=`` or, when not given, ``<weights stem>.npz`` next to the weights
   (``yoloe-11s-seg.pt`` -> ``yoloe-11s-seg.npz``);
3. ``text_encoder=`` for the queries still missing: ``"model"`` calls the checkpoint's
   own ``get_text_pe`` (works when its text encoder files are present locally), or any
   callable ``names -> (N, D) array``.

A query with no embedding from any of these is a :class:`ConfigError` naming it.

Embedding file format (``.npz``, ``numpy.savez``), either of:

* ultralytics' own (what ``YOLOE.save_prompt_embeddings`` writes): ``names`` (N,) str
  and ``embeddings`` (1, N, D) or (N, D) float; an optional ``model`` entry is ignored;
* one array per class: key = the class text (``"yellow plate"``), value (D,) or (1, D).

Each vector is what ``YOLOE.get_text_pe([name])`` returns for the checkpoint (the text
embedding after the model's text-prompt head), D = the head's ``embed`` (512 for the
released YOLOE checkpoints). Vectors are L2-normalised on load, as ``get_text_pe``'s are.
To make a file on a machine that has the text encoder::

    det = YOLOEDetector("yoloe-11s-seg.pt", text_encoder="model")
    det.embed_texts(["orange", "yellow plate"])
    det.save_class_embeddings("yoloe-11s-seg.npz")

Colour order: ultralytics treats a numpy image as OpenCV BGR (``LoadPilAndNumpy``
"NumPy color inputs are assumed to use OpenCV-compatible BGR order"; the predictor
flips BGR to RGB before the network), so the RGB observation is flipped to BGR here.
"""

from __future__ import annotations

import logging
import os
import tempfile
from pathlib import Path
from typing import Callable, Mapping, Optional, Sequence, Union

import numpy as np

from unimanip.embodiment import Observation
from unimanip.errors import ConfigError, PluginError
from unimanip.perception.backends import check_rgb, clip_box, normalize_queries, require
from unimanip.perception.types import Proposal

log = logging.getLogger(__name__)

TextEncoder = Union[str, Callable[[list], np.ndarray], None]


def ultralytics_env() -> None:
    """Keep ultralytics offline and out of the home directory (unless the user chose).

    Must run before ultralytics is first imported: it reads these at import time.
    """
    os.environ.setdefault("YOLO_OFFLINE", "1")
    os.environ.setdefault("YOLO_AUTOINSTALL", "0")
    if not os.environ.get("YOLO_CONFIG_DIR"):
        d = Path(tempfile.gettempdir()) / "unimanip-ultralytics"
        d.mkdir(parents=True, exist_ok=True)
        os.environ["YOLO_CONFIG_DIR"] = str(d)


def load_embeddings_file(path: Union[str, Path]) -> dict[str, np.ndarray]:
    """Class name -> (D,) float32 vector from an ``.npz`` in either documented format."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"YOLOE class-embedding file not found: {path}")
    try:
        with np.load(path, allow_pickle=False) as data:
            files = set(data.files)
            if {"names", "embeddings"} <= files:
                names = [str(n) for n in np.asarray(data["names"]).reshape(-1).tolist()]
                emb = np.asarray(data["embeddings"], dtype=np.float32)
                if emb.ndim == 3 and emb.shape[0] == 1:
                    emb = emb[0]
                if emb.ndim != 2 or emb.shape[0] != len(names):
                    raise ConfigError(
                        f"{path}: 'embeddings' has shape {emb.shape}; expected (1, N, D) or "
                        f"(N, D) with N = {len(names)} names")
                return {n: emb[i] for i, n in enumerate(names)}
            return {k: np.asarray(data[k], dtype=np.float32) for k in data.files if k != "model"}
    except ConfigError:
        raise
    except Exception as exc:
        raise ConfigError(f"cannot read YOLOE class embeddings from {path}: {exc}") from exc


class YOLOEDetector:
    """Open-vocabulary boxes and masks from a YOLOE segmentation checkpoint.

    Args:
        weights: local YOLOE checkpoint (``.pt``); never downloaded.
        model: an already built ``ultralytics.YOLOE`` (instead of ``weights``).
        class_embeddings: class text -> (D,) text embedding (see the module doc).
        conf: minimum confidence of a kept detection.
        device: torch device for inference (``"cpu"``, ``"cuda:0"``).
        imgsz: inference size (longest side, pixels, a multiple of 32).
        iou: NMS IoU threshold.
        max_det: most detections per frame.
        embeddings_file: ``.npz`` of class embeddings; default ``<weights stem>.npz``
            next to the weights, when it exists.
        text_encoder: ``"model"`` to compute missing embeddings with the checkpoint's
            ``get_text_pe``, or a callable ``names -> (N, D) array``; None: never.
    """

    name = "yoloe"
    ground_truth = False

    def __init__(
        self,
        weights: Union[str, Path, None] = None,
        model=None,
        class_embeddings: Optional[Mapping[str, np.ndarray]] = None,
        conf: float = 0.25,
        device: str = "cpu",
        imgsz: int = 640,
        iou: float = 0.7,
        max_det: int = 100,
        embeddings_file: Union[str, Path, None] = None,
        text_encoder: TextEncoder = None,
    ) -> None:
        if not 0.0 <= float(conf) <= 1.0:
            raise ConfigError(f"conf must be in [0, 1]; got {conf}")
        self.conf = float(conf)
        self.iou = float(iou)
        self.device = device
        self.imgsz = int(imgsz)
        self.max_det = int(max_det)
        if text_encoder is not None and text_encoder != "model" and not callable(text_encoder):
            raise ConfigError("text_encoder must be None, 'model' or a callable names -> (N, D)")
        self.text_encoder = text_encoder
        self.weights = Path(weights).expanduser() if weights is not None else None

        if model is None:
            if self.weights is None:
                raise PluginError(
                    "the 'yoloe' detector needs weights=<path to a YOLOE checkpoint, e.g. "
                    "yoloe-11s-seg.pt> (or model=<ultralytics.YOLOE>); nothing is downloaded")
            self._check_weights_path(self.weights)
        if embeddings_file is None and self.weights is not None:
            sibling = self.weights.with_suffix(".npz")
            embeddings_file = sibling if sibling.is_file() else None
        self.embeddings_file = Path(embeddings_file) if embeddings_file is not None else None

        ultralytics_env()
        require("torch", self.name)
        if model is None:
            model = self._load(self.weights)
        self._model = model
        self._check_model(model)
        self._head = model.model.model[-1]
        self.embed_dim = int(getattr(self._head, "embed", 0)) or None
        self.prompt_free = hasattr(self._head, "lrpc")

        self._embeddings: dict[str, np.ndarray] = {}
        if self.embeddings_file is not None:
            self.add_class_embeddings(load_embeddings_file(self.embeddings_file))
        if class_embeddings:
            self.add_class_embeddings(class_embeddings)
        self._active: Optional[tuple[str, ...]] = None

    # ---------------------------------------------------------------- loading
    @staticmethod
    def _check_weights_path(path: Path) -> None:
        if not path.is_file():
            raise PluginError(
                f"YOLOE weights not found at {path}. Put your YOLOE segmentation checkpoint "
                f"(e.g. yoloe-11s-seg.pt) at that path, or pass weights=<path>; UniManip never "
                f"downloads weights. Class text embeddings go next to it as {path.stem}.npz.")
        if path.suffix.lower() != ".pt":
            raise PluginError(f"YOLOE weights must be a PyTorch checkpoint (.pt); got {path}")

    def _load(self, path: Path):
        ul = require("ultralytics", self.name)
        try:
            return ul.YOLOE(str(path))
        except Exception as exc:
            raise PluginError(
                f"cannot load YOLOE weights {path}: {type(exc).__name__}: {exc}") from exc

    @staticmethod
    def _check_model(model) -> None:
        try:
            from ultralytics.nn.tasks import YOLOEModel
        except ImportError as exc:  # pragma: no cover
            raise PluginError(f"ultralytics with YOLOE support is needed ({exc})") from exc
        inner = getattr(model, "model", None)
        if not isinstance(inner, YOLOEModel) or not hasattr(model, "predict"):
            raise PluginError(
                f"the 'yoloe' detector needs a YOLOE model (ultralytics YOLOE); got "
                f"{type(model).__name__} wrapping {type(inner).__name__}")

    @property
    def model(self):
        """The wrapped ``ultralytics.YOLOE``."""
        return self._model

    # ------------------------------------------------------------- vocabulary
    @property
    def class_names(self) -> list[str]:
        """Classes the detector can be prompted with now (its known embeddings)."""
        if self.prompt_free:
            return normalize_queries(self._model_names())
        return list(self._embeddings)

    def _model_names(self) -> list[str]:
        names = self._model.model.names
        return list(names.values()) if isinstance(names, dict) else list(names)

    def add_class_embeddings(self, embeddings: Mapping[str, np.ndarray]) -> None:
        """Add or replace class text embeddings (class text -> (D,) vector)."""
        for raw, vec in embeddings.items():
            names = normalize_queries([raw])
            if not names:
                raise ConfigError(f"empty class name in YOLOE class embeddings: {raw!r}")
            v = np.asarray(vec, dtype=np.float32).reshape(-1)
            if self.embed_dim is not None and v.shape[0] != self.embed_dim:
                raise ConfigError(
                    f"YOLOE class embedding for {raw!r} has {v.shape[0]} dimensions; this "
                    f"model's text-prompt head expects {self.embed_dim}")
            n = float(np.linalg.norm(v))
            if not np.isfinite(v).all() or n == 0.0:
                raise ConfigError(f"YOLOE class embedding for {raw!r} is zero or not finite")
            self._embeddings[names[0]] = v / n
        self._active = None

    def embed_texts(self, names: Sequence[str]) -> dict[str, np.ndarray]:
        """Compute (and keep) embeddings for ``names`` with the ``text_encoder`` hook."""
        names = normalize_queries(names)
        if not names:
            return {}
        if self.text_encoder is None:
            raise ConfigError(
                f"no YOLOE class embeddings for {names}: pass class_embeddings={{name: vector}}, "
                f"an embeddings .npz (see unimanip.perception.backends.yoloe), or "
                f"text_encoder='model' when the model's CLIP text encoder is available locally")
        if self.text_encoder == "model":
            self._check_text_encoder_local()
        try:
            if self.text_encoder == "model":
                out = self._model.get_text_pe(names)
                out = out.detach().float().cpu().numpy() if hasattr(out, "detach") else out
            else:
                out = self.text_encoder(list(names))
            arr = np.asarray(out, dtype=np.float32).reshape(len(names), -1)
        except (ConfigError, PluginError):
            raise
        except Exception as exc:
            raise PluginError(
                f"the YOLOE text encoder failed for {names} ({type(exc).__name__}: {exc}); "
                "offline, supply precomputed class embeddings instead") from exc
        new = {n: arr[i] for i, n in enumerate(names)}
        self.add_class_embeddings(new)
        return {n: self._embeddings[n] for n in names}

    def _check_text_encoder_local(self) -> None:
        """Refuse ``text_encoder="model"`` unless its files are local (ultralytics would
        otherwise download them)."""
        import importlib.util

        variant = str(getattr(self._model.model, "text_model", "mobileclip:blt"))
        base, _, size = variant.partition(":")
        if importlib.util.find_spec("clip") is None:
            raise PluginError(
                f"the YOLOE text encoder ({variant}) needs the 'clip' package (ultralytics/CLIP), "
                "which is not installed; supply precomputed class embeddings instead")
        from ultralytics.utils import WEIGHTS_DIR

        if base in ("mobileclip", "mobileclip2"):
            fname = "mobileclip_blt.ts" if base == "mobileclip" else "mobileclip2_b.ts"
            where = [Path(fname), Path(WEIGHTS_DIR) / fname]
        elif base == "clip":
            import clip

            url = getattr(clip, "_MODELS", {}).get(size, size)
            fname = os.path.basename(url)
            where = [Path(size), Path(WEIGHTS_DIR) / "clip" / fname]
        else:
            raise PluginError(f"unknown YOLOE text encoder {variant!r}")
        if not any(p.is_file() for p in where):
            raise PluginError(
                f"the YOLOE text encoder file {fname} is not available locally (looked at "
                f"{', '.join(str(p) for p in where)}); put it there, or supply precomputed "
                "class embeddings; UniManip never downloads weights")

    def save_class_embeddings(self, path: Union[str, Path]) -> Path:
        """Write the known embeddings as ``names`` + ``embeddings`` (1, N, D) ``.npz``."""
        path = Path(path)
        names = list(self._embeddings)
        emb = np.stack([self._embeddings[n] for n in names])[None] if names else np.zeros((1, 0, 0))
        np.savez(path, names=np.asarray(names, dtype=np.str_), embeddings=emb.astype(np.float32))
        return path

    def _activate(self, names: list[str]) -> None:
        key = tuple(names)
        if self._active == key:
            return
        import torch

        param = next(self._model.model.parameters())
        pe = torch.from_numpy(np.stack([self._embeddings[n] for n in names])[None].copy())
        self._model.set_classes(list(names), pe.to(device=param.device, dtype=param.dtype))
        self._active = key

    # -------------------------------------------------------------- detection
    def detect(self, obs: Observation, queries: Sequence[str] = ()) -> list[Proposal]:
        """Proposals for ``queries`` (every known class when empty), best first."""
        rgb = check_rgb(obs.rgb)
        H, W = rgb.shape[:2]
        queries = normalize_queries(queries)

        if self.prompt_free:
            vocab = self.class_names
            wanted = set(queries or vocab)
            unknown = [q for q in queries if q not in vocab]
            if unknown:
                log.info("YOLOE prompt-free vocabulary has no %s", unknown)
            names = None
        else:
            names = queries or list(self._embeddings)
            if not names:
                return []
            missing = [q for q in names if q not in self._embeddings]
            if missing:
                self.embed_texts(missing)
            self._activate(names)
            wanted = set(names)

        bgr = np.ascontiguousarray(rgb[..., ::-1])  # ultralytics reads numpy images as BGR
        results = self._model.predict(
            bgr, conf=self.conf, iou=self.iou, imgsz=self.imgsz, device=self.device,
            max_det=self.max_det, retina_masks=True, verbose=False, save=False)
        if not results:
            return []
        return self._to_proposals(results[0], H, W, wanted)

    def _to_proposals(self, r, H: int, W: int, wanted: set) -> list[Proposal]:
        boxes = getattr(r, "boxes", None)
        if boxes is None or len(boxes) == 0:
            return []
        xyxy = boxes.xyxy.detach().float().cpu().numpy().reshape(-1, 4)
        conf = boxes.conf.detach().float().cpu().numpy().reshape(-1)
        cls = boxes.cls.detach().cpu().numpy().astype(int).reshape(-1)
        masks = self._frame_masks(r, H, W, len(xyxy))
        names = r.names if isinstance(r.names, dict) else dict(enumerate(r.names))
        out: list[Proposal] = []
        for i in range(len(xyxy)):
            label = normalize_queries([str(names.get(int(cls[i]), cls[i]))])
            label = label[0] if label else str(cls[i])
            if label not in wanted:
                continue
            box = clip_box(xyxy[i], W, H)
            if not (box[2] > box[0] and box[3] > box[1]):
                continue
            out.append(Proposal(
                label=label,
                score=float(np.clip(conf[i], 0.0, 1.0)),
                box_xyxy=box,
                mask=None if masks is None else masks[i],
                query=label,
                backend=self.name,
                attributes={"class_id": int(cls[i])},
            ))
        out.sort(key=lambda p: -p.score)
        return out

    @staticmethod
    def _frame_masks(r, H: int, W: int, n: int) -> Optional[np.ndarray]:
        """(n, H, W) bool masks in frame pixels, or None for a detection-only model."""
        m = getattr(r, "masks", None)
        if m is None or getattr(m, "data", None) is None:
            return None
        data = m.data
        if tuple(data.shape[-2:]) != (H, W):  # not retina: undo the letterbox, then resize
            from ultralytics.utils import ops

            data = ops.scale_masks(data[None].float(), (H, W))[0]
        arr = data.detach().float().cpu().numpy() > 0.5
        if arr.shape != (n, H, W):
            raise RuntimeError(f"YOLOE masks have shape {arr.shape}; expected {(n, H, W)}")
        return arr
