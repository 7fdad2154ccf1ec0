"""GroundingDINO boxes + SAM masks (transformers), on the user's local checkpoints.

The queries become one GroundingDINO prompt in its training format, lower case and
dot-separated (``["Orange", "yellow plate"]`` -> ``"orange. yellow plate."``). The
processor's ``post_process_grounded_object_detection`` gives the kept boxes in pixels;
each box is labelled with the query whose tokens score highest for it (the query text
itself, never a decoded token fragment), then SAM, prompted with all kept boxes at
once, turns each into a mask (``post_process_masks`` back to the frame size).

Both checkpoints are local directories in the transformers layout (``config.json``,
weights, and the processor/tokenizer files), e.g. written by ``save_pretrained`` from
``IDEA-Research/grounding-dino-tiny`` and ``facebook/sam-vit-base`` on a machine with
network access. They are loaded with ``local_files_only=True``; nothing is downloaded.

Images are handed to both processors as RGB ``PIL.Image`` s (transformers image
processors take channels in RGB order and normalise with RGB means).
"""

from __future__ import annotations

import inspect
import logging
from pathlib import Path
from typing import Optional, Sequence, Union

import numpy as np

from unimanip.embodiment import Observation
from unimanip.errors import ConfigError, PluginError
from unimanip.perception.backends import check_rgb, clip_box, nms, normalize_queries, require
from unimanip.perception.types import Proposal

log = logging.getLogger(__name__)

PathLike = Union[str, Path]


def build_prompt(queries: Sequence[str]) -> tuple[str, list[str], list[tuple[int, int]]]:
    """GroundingDINO prompt, its phrases, and each phrase's character span in it.

    Phrases are the normalised queries with any '.' (the phrase separator) removed.
    """
    phrases: list[str] = []
    for q in normalize_queries(queries):
        p = " ".join(q.replace(".", " ").split())
        if p and p not in phrases:
            phrases.append(p)
    prompt, spans = "", []
    for p in phrases:
        if prompt:
            prompt += " "
        spans.append((len(prompt), len(prompt) + len(p)))
        prompt += p + "."
    return prompt, phrases, spans


def _check_dir(path: Optional[PathLike], what: str, example: str, arg: str) -> Path:
    if path is None:
        raise PluginError(
            f"the 'gdino-sam' detector needs {arg}=<local {what} checkpoint directory>; "
            "nothing is downloaded")
    p = Path(path).expanduser()
    if not p.is_dir() or not (p / "config.json").is_file():
        state = "does not exist" if not p.exists() else "has no config.json"
        raise PluginError(
            f"{what} checkpoint not found at {p} ({state}). Put a transformers checkpoint "
            f"directory there (config.json, the weights and the processor files), e.g. saved "
            f"with save_pretrained() from {example} on a machine with network access, or pass "
            f"{arg}=<path>; UniManip never downloads weights.")
    return p


class GroundingDinoSamDetector:
    """Open-vocabulary boxes from GroundingDINO, refined into masks by SAM.

    Args:
        gdino_path: local GroundingDINO checkpoint directory.
        sam_path: local SAM checkpoint directory.
        box_threshold: minimum box confidence (max token probability).
        text_threshold: minimum probability of the box's best query phrase.
        device: torch device (``"cpu"``, ``"cuda:0"``).
        gdino_model, gdino_processor, sam_model, sam_processor: already built
            transformers objects, used instead of loading the corresponding path.
        nms_iou: per-label non-maximum suppression IoU (GroundingDINO keeps duplicates);
            1.0 disables it.
        max_detections: most proposals per frame (best first), which bounds SAM's work.
        mask_threshold: SAM logit threshold of ``post_process_masks``.
        default_queries: queries used when ``detect`` is called without any.
    """

    name = "gdino-sam"
    ground_truth = False

    def __init__(
        self,
        gdino_path: Optional[PathLike] = None,
        sam_path: Optional[PathLike] = None,
        box_threshold: float = 0.35,
        text_threshold: float = 0.25,
        device: str = "cpu",
        gdino_model=None,
        gdino_processor=None,
        sam_model=None,
        sam_processor=None,
        nms_iou: float = 0.5,
        max_detections: int = 20,
        mask_threshold: float = 0.0,
        default_queries: Sequence[str] = (),
    ) -> None:
        for nm, v in (("box_threshold", box_threshold), ("text_threshold", text_threshold)):
            if not 0.0 <= float(v) <= 1.0:
                raise ConfigError(f"{nm} must be in [0, 1]; got {v}")
        self.box_threshold = float(box_threshold)
        self.text_threshold = float(text_threshold)
        self.device = device
        self.nms_iou = float(nms_iou)
        self.max_detections = int(max_detections)
        self.mask_threshold = float(mask_threshold)
        self.default_queries = normalize_queries(default_queries)

        gd_dir = None
        if gdino_model is None or gdino_processor is None:
            gd_dir = _check_dir(gdino_path, "GroundingDINO", "IDEA-Research/grounding-dino-tiny",
                                "gdino_path")
        sam_dir = None
        if sam_model is None or sam_processor is None:
            sam_dir = _check_dir(sam_path, "SAM", "facebook/sam-vit-base", "sam_path")

        require("torch", self.name)
        tf = require("transformers", self.name)
        self.gdino_model = gdino_model if gdino_model is not None else self._load(
            tf.AutoModelForZeroShotObjectDetection, gd_dir, "GroundingDINO model")
        self.gdino_processor = gdino_processor if gdino_processor is not None else self._load(
            tf.AutoProcessor, gd_dir, "GroundingDINO processor")
        self.sam_model = sam_model if sam_model is not None else self._load(
            tf.SamModel, sam_dir, "SAM model")
        self.sam_processor = sam_processor if sam_processor is not None else self._load(
            tf.SamProcessor, sam_dir, "SAM processor")
        self.gdino_model.to(device).eval()
        self.sam_model.to(device).eval()

        post = getattr(self.gdino_processor, "post_process_grounded_object_detection", None)
        if post is None:
            raise PluginError(
                f"{type(self.gdino_processor).__name__} has no "
                "post_process_grounded_object_detection: not a GroundingDINO processor")
        params = inspect.signature(post).parameters
        # transformers >= 4.51 (and 5.x) call the box threshold `threshold`; older `box_threshold`
        self._box_kw = "threshold" if "threshold" in params else "box_threshold"

    @staticmethod
    def _load(cls, path: Path, what: str):
        try:
            return cls.from_pretrained(str(path), local_files_only=True)
        except Exception as exc:
            raise PluginError(
                f"cannot load the {what} from {path}: {type(exc).__name__}: {exc}") from exc

    # ------------------------------------------------------------ internals
    @property
    def _tokenizer(self):
        return getattr(self.gdino_processor, "tokenizer", self.gdino_processor)

    def _phrase_tokens(self, prompt: str, phrases: list[str], spans, input_ids: list[int]):
        """For each phrase, the indices of its tokens in ``input_ids``."""
        tok = self._tokenizer
        try:
            enc = tok(prompt, return_offsets_mapping=True)
            if list(enc["input_ids"]) != list(input_ids):
                raise ValueError("re-tokenised prompt differs")
            offsets = enc["offset_mapping"]
            out = []
            for s, e in spans:
                out.append([i for i, (a, b) in enumerate(offsets) if b > a and a >= s and b <= e])
            if all(out):
                return out
        except Exception:  # slow tokenizer or odd special tokens: match token sub-sequences
            pass
        out, start = [], 0
        for p in phrases:
            sub = list(tok(p, add_special_tokens=False)["input_ids"])
            idx: list[int] = []
            for i in range(start, len(input_ids) - len(sub) + 1):
                if sub and list(input_ids[i:i + len(sub)]) == sub:
                    idx = list(range(i, i + len(sub)))
                    start = i + len(sub)
                    break
            out.append(idx)
        return out

    # ------------------------------------------------------------ detection
    def detect(self, obs: Observation, queries: Sequence[str] = ()) -> list[Proposal]:
        """Proposals for ``queries`` (``default_queries`` when empty), best first."""
        import torch
        from PIL import Image

        rgb = check_rgb(obs.rgb)
        H, W = rgb.shape[:2]
        prompt, phrases, spans = build_prompt(queries or self.default_queries)
        if not phrases:
            return []
        image = Image.fromarray(np.ascontiguousarray(rgb))  # (H, W, 3) uint8 -> RGB

        inputs = self.gdino_processor(images=image, text=prompt, return_tensors="pt")
        inputs = inputs.to(self.device)
        with torch.no_grad():
            outputs = self.gdino_model(**inputs)
        results = self.gdino_processor.post_process_grounded_object_detection(
            outputs, inputs["input_ids"], text_threshold=self.text_threshold,
            target_sizes=[(H, W)], **{self._box_kw: self.box_threshold})[0]

        probs = torch.sigmoid(outputs.logits[0].float()).cpu()  # (queries, text tokens)
        kept = torch.nonzero(probs.max(-1).values > self.box_threshold).reshape(-1).numpy()
        boxes = results["boxes"].detach().float().cpu().numpy().reshape(-1, 4)
        box_scores = results["scores"].detach().float().cpu().numpy().reshape(-1)
        key = "text_labels" if "text_labels" in results else "labels"  # "labels" before 4.51
        raw_labels = [str(t) for t in results.get(key, [""] * len(boxes))]
        if len(kept) != len(boxes):
            raise RuntimeError(
                f"post_process_grounded_object_detection kept {len(boxes)} boxes where the "
                f"logits give {len(kept)}: this transformers version is not supported")

        ids = inputs["input_ids"][0].tolist()
        tokens = self._phrase_tokens(prompt, phrases, spans, ids)
        n_tok = probs.shape[1]  # the model's max_text_len: longer prompts are truncated
        tokens = [[t for t in tt if t < n_tok] for tt in tokens]
        cands = []  # (phrase index, score, box, box score, raw label, phrase scores)
        for k, q in enumerate(kept):
            ps = [float(probs[q, tt].max()) if tt else 0.0 for tt in tokens]
            j = int(np.argmax(ps))
            if not ps[j] > self.text_threshold:  # strict, as in transformers' post-processing
                continue
            box = clip_box(boxes[k], W, H)
            if not (box[2] > box[0] and box[3] > box[1]):
                continue
            raw = raw_labels[k] if k < len(raw_labels) else ""
            cands.append((j, ps[j], box, float(box_scores[k]), raw, dict(zip(phrases, ps))))
        if not cands:
            return []

        keep: list[int] = []
        for j in sorted({c[0] for c in cands}):
            idx = [i for i, c in enumerate(cands) if c[0] == j]
            sel = nms(np.stack([cands[i][2] for i in idx]), np.array([cands[i][1] for i in idx]),
                      self.nms_iou) if self.nms_iou < 1.0 else np.arange(len(idx))
            keep.extend(idx[s] for s in sel)
        keep.sort(key=lambda i: -cands[i][1])
        cands = [cands[i] for i in keep[: self.max_detections]]

        masks, ious = self._segment(image, [c[2] for c in cands], H, W)
        out = []
        for c, m, iou in zip(cands, masks, ious):
            j, score, box, box_score, raw, ps = c
            empty = m is None or not m.any()
            out.append(Proposal(
                label=phrases[j],
                score=float(np.clip(score, 0.0, 1.0)),
                box_xyxy=box,
                mask=None if empty else m,
                query=phrases[j],
                backend=self.name,
                attributes={"box_score": box_score, "phrase_scores": ps, "text_label": raw,
                            "sam_iou": iou, "mask_source": "none" if empty else "sam"},
            ))
        return out

    def _segment(self, image, boxes: list[np.ndarray], H: int, W: int):
        """(H, W) bool SAM mask and predicted IoU for each box."""
        import torch

        sp = self.sam_processor
        inp = sp(images=image, input_boxes=[[b.tolist() for b in boxes]], return_tensors="pt")
        dtype = next(self.sam_model.parameters()).dtype
        pixel_values = inp["pixel_values"].to(self.device, dtype=dtype)
        input_boxes = inp["input_boxes"].to(self.device, dtype=dtype)
        with torch.no_grad():
            emb = self.sam_model.get_image_embeddings(pixel_values)
            out = self.sam_model(image_embeddings=emb, input_boxes=input_boxes,
                                 multimask_output=False)
        masks = sp.post_process_masks(
            out.pred_masks.float().cpu(), inp["original_sizes"].cpu(),
            inp["reshaped_input_sizes"].cpu(), mask_threshold=self.mask_threshold)[0]
        masks = masks.reshape(len(boxes), -1, H, W)[:, 0].numpy().astype(bool)
        ious = out.iou_scores.reshape(len(boxes), -1)[:, 0].float().cpu().numpy()
        return [masks[i] for i in range(len(boxes))], [float(v) for v in ious]
