"""The learned detector backends, run for real on tiny models with random weights.

Nothing is downloaded: YOLOE is built from the ultralytics yaml, GroundingDINO (with a
tiny Swin backbone and a tiny BERT whose tokenizer is read from a vocab file written
here) and SAM from tiny configs, saved to a tmp dir and loaded back from the path.
Random weights give meaningless detections, so thresholds are ~0: what is checked is
that real model outputs are converted into valid Proposals.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from unimanip.embodiment import CameraIntrinsics, Observation
from unimanip.errors import ConfigError, PluginError
from unimanip.perception.backends import nms, normalize_queries
from unimanip.perception.backends.gdino_sam import GroundingDinoSamDetector, build_prompt
from unimanip.perception.backends.yoloe import YOLOEDetector, load_embeddings_file
from unimanip.perception.types import Detector, Proposal

H, W = 240, 320
QUERIES = ["orange", "yellow plate"]


def _scene_rgb() -> np.ndarray:
    """A grey table with an orange disc and a yellow rectangle."""
    img = np.full((H, W, 3), 120, np.uint8)
    yy, xx = np.mgrid[:H, :W]
    img[(yy - 120) ** 2 + (xx - 90) ** 2 < 30 ** 2] = (255, 140, 0)
    img[150:210, 180:290] = (240, 220, 40)
    return img


def _obs(rgb: np.ndarray | None = None) -> Observation:
    return Observation(
        rgb=_scene_rgb() if rgb is None else rgb,
        depth=np.full((H, W), 0.5, np.float32),
        intrinsics=CameraIntrinsics(W, H, 307.5, 307.5, 159.5, 119.5),
        base_T_camera=np.eye(4),
        joint_positions=np.zeros(6),
        gripper_opening_m=0.06,
        base_T_tcp=np.eye(4),
    )


def _check_proposals(props, backend: str, labels) -> None:
    assert props, "expected proposals with thresholds ~0"
    assert [p.score for p in props] == sorted((p.score for p in props), reverse=True)
    for p in props:
        assert isinstance(p, Proposal)
        assert p.backend == backend
        assert p.label in labels and p.query == p.label
        assert isinstance(p.score, float) and 0.0 <= p.score <= 1.0
        b = p.box_xyxy
        assert isinstance(b, np.ndarray) and b.shape == (4,) and np.isfinite(b).all()
        assert 0.0 <= b[0] < b[2] <= W and 0.0 <= b[1] < b[3] <= H
        if p.mask is not None:
            assert p.mask.shape == (H, W) and p.mask.dtype == bool and p.mask.any()


@pytest.fixture(scope="module")
def offline_env(tmp_path_factory):
    """Offline, home-free settings for ultralytics and the HF hub, before they import."""
    cfg = tmp_path_factory.mktemp("yolo_config")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("YOLO_OFFLINE", "1")
        mp.setenv("YOLO_AUTOINSTALL", "0")
        mp.setenv("YOLO_CONFIG_DIR", str(cfg))
        mp.setenv("HF_HUB_OFFLINE", "1")
        mp.setenv("TRANSFORMERS_OFFLINE", "1")
        yield cfg


# ------------------------------------------------------------------ no heavy imports


def test_modules_import_without_torch():
    code = (
        "import sys, unimanip.perception.backends, unimanip.perception.backends.yoloe, "
        "unimanip.perception.backends.gdino_sam\n"
        "heavy = {'torch', 'ultralytics', 'transformers', 'pybullet', 'unimanip.sim'}\n"
        "print(sorted(heavy & set(sys.modules)))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout + out.stderr


def test_helpers():
    assert normalize_queries(["  Orange ", "yellow   Plate", "orange", ""]) == QUERIES
    prompt, phrases, spans = build_prompt(["Orange", "yellow  plate", "orange", "a.b"])
    assert prompt == "orange. yellow plate. a b."
    assert phrases == ["orange", "yellow plate", "a b"]
    assert [prompt[s:e] for s, e in spans] == phrases
    boxes = np.array([[0, 0, 10, 10], [1, 1, 10, 10], [20, 20, 30, 30]], float)
    assert nms(boxes, np.array([0.5, 0.9, 0.1]), 0.5).tolist() == [1, 2]


# ------------------------------------------------------------------ loading errors


def test_yoloe_missing_weights_is_a_clear_error(tmp_path):
    missing = tmp_path / "weights" / "yoloe-11s-seg.pt"
    with pytest.raises(PluginError) as err:
        YOLOEDetector(weights=missing)
    msg = str(err.value)
    assert str(missing) in msg and "not found" in msg and "never downloads" in msg
    assert "yoloe-11s-seg.npz" in msg
    with pytest.raises(PluginError, match="needs weights="):
        YOLOEDetector()
    onnx = tmp_path / "model.onnx"
    onnx.write_bytes(b"x")
    with pytest.raises(PluginError, match=r"\.pt"):
        YOLOEDetector(weights=onnx)


def test_gdino_sam_missing_paths_are_clear_errors(tmp_path):
    missing = tmp_path / "grounding-dino-tiny"
    with pytest.raises(PluginError) as err:
        GroundingDinoSamDetector(missing, tmp_path / "sam")
    msg = str(err.value)
    assert "GroundingDINO" in msg and str(missing) in msg and "does not exist" in msg
    assert "never downloads" in msg
    (tmp_path / "gd").mkdir()
    (tmp_path / "gd" / "config.json").write_text("{}")
    (tmp_path / "sam").mkdir()  # exists, but no config.json
    with pytest.raises(PluginError, match=r"SAM checkpoint not found .*has no config\.json"):
        GroundingDinoSamDetector(tmp_path / "gd", tmp_path / "sam")
    with pytest.raises(PluginError, match="needs gdino_path="):
        GroundingDinoSamDetector(None, tmp_path / "sam")


# ------------------------------------------------------------------ YOLOE


@pytest.fixture(scope="module")
def yoloe(offline_env):
    pytest.importorskip("torch", reason="torch is not importable")
    ul = pytest.importorskip("ultralytics", reason="ultralytics is not importable")
    import torch

    # Random weights, but the same ones every run: with unseeded weights a draw now and
    # then gives no box at all after NMS and the conversion code would go untested.
    torch.manual_seed(0)
    model = ul.YOLOE("yoloe-11n-seg.yaml")  # the packaged yaml: random weights, offline
    return model, int(model.model.model[-1].embed)


def _embeddings(names, dim, seed=0):
    rng = np.random.default_rng(seed)
    return {n: rng.normal(size=dim).astype(np.float32) for n in names}


def test_yoloe_detect_on_random_weights(yoloe):
    model, dim = yoloe
    det = YOLOEDetector(model=model, class_embeddings=_embeddings(QUERIES, dim), conf=0.0,
                        imgsz=320, max_det=30)
    assert isinstance(det, Detector) and det.name == "yoloe" and det.ground_truth is False
    assert det.embed_dim == dim and det.class_names == QUERIES
    props = det.detect(_obs(), ["Orange", "yellow plate"])
    _check_proposals(props, "yoloe", set(QUERIES))
    assert len(props) <= 30
    assert any(p.mask is not None for p in props)
    assert all(isinstance(p.attributes["class_id"], int) for p in props)
    only = det.detect(_obs(), ["yellow plate"])  # re-prompts the model with one class
    assert only and {p.label for p in only} == {"yellow plate"}
    assert list(model.model.names.values()) == ["yellow plate"]


def test_yoloe_feeds_bgr_to_ultralytics(yoloe):
    """ultralytics reads numpy input as BGR and flips it: the network must see RGB."""
    model, dim = yoloe
    seen = []
    hook = model.model.register_forward_pre_hook(lambda m, args: seen.append(args[0].detach()))
    try:
        det = YOLOEDetector(model=model, class_embeddings=_embeddings(QUERIES, dim), imgsz=320)
        red = np.zeros((H, W, 3), np.uint8)
        red[..., 0] = 255
        det.detect(_obs(red), QUERIES)
    finally:
        hook.remove()
    x = seen[-1][0].float()  # (3, h, w), RGB in [0, 1], letterboxed with grey
    centre = x[:, x.shape[1] // 2, x.shape[2] // 2]
    assert centre[0] > 0.99 and centre[1] < 0.01 and centre[2] < 0.01


def test_yoloe_weights_file_and_sibling_npz(yoloe, tmp_path):
    model, dim = yoloe
    weights = tmp_path / "yoloe-test.pt"
    model.save(str(weights))
    emb = _embeddings(["red cube", "blue bowl"], dim, seed=1)
    # ultralytics' own layout: names (N,) + embeddings (1, N, D)
    np.savez(tmp_path / "yoloe-test.npz", names=np.asarray(list(emb), dtype=np.str_),
             embeddings=np.stack(list(emb.values()))[None])
    det = YOLOEDetector(weights=weights, conf=0.0, imgsz=320, max_det=10)
    assert det.embeddings_file == tmp_path / "yoloe-test.npz"
    assert det.class_names == ["red cube", "blue bowl"]
    props = det.detect(_obs())  # no queries: every known class
    _check_proposals(props, "yoloe", {"red cube", "blue bowl"})

    # one array per class name, given explicitly
    np.savez(tmp_path / "simple.npz", **{"Green Cup": np.ones(dim, np.float32)})
    det2 = YOLOEDetector(weights=weights, embeddings_file=tmp_path / "simple.npz", conf=0.0,
                         imgsz=320)
    assert det2.class_names == ["green cup"]
    np.testing.assert_allclose(np.linalg.norm(det2._embeddings["green cup"]), 1.0, rtol=1e-6)

    saved = det.save_class_embeddings(tmp_path / "out.npz")
    back = load_embeddings_file(saved)
    assert list(back) == ["red cube", "blue bowl"]
    np.testing.assert_allclose(back["red cube"], det._embeddings["red cube"])


def test_yoloe_embedding_errors_and_text_encoder_hook(yoloe):
    model, dim = yoloe
    det = YOLOEDetector(model=model, class_embeddings=_embeddings(["orange"], dim), conf=0.0,
                        imgsz=320)
    with pytest.raises(ConfigError, match=r"no YOLOE class embeddings for \['yellow plate'\]"):
        det.detect(_obs(), QUERIES)
    with pytest.raises(ConfigError, match=f"expects {dim}"):
        YOLOEDetector(model=model, class_embeddings={"orange": np.ones(dim + 1)})

    asked = []

    def encoder(names):
        asked.append(list(names))
        return np.random.default_rng(2).normal(size=(len(names), dim))

    det = YOLOEDetector(model=model, class_embeddings=_embeddings(["orange"], dim),
                        text_encoder=encoder, conf=0.0, imgsz=320)
    props = det.detect(_obs(), QUERIES)
    assert asked == [["yellow plate"]]
    _check_proposals(props, "yoloe", set(QUERIES))
    with pytest.raises(ConfigError, match="text_encoder"):
        YOLOEDetector(model=model, text_encoder="clip")
    # the model's own encoder: refused up front unless its files are local (no download)
    det = YOLOEDetector(model=model, text_encoder="model")
    with pytest.raises(PluginError, match="text encoder"):
        det.detect(_obs(), ["orange"])


# ------------------------------------------------------------------ GroundingDINO + SAM

VOCAB = ["[PAD]", "[UNK]", "[CLS]", "[SEP]", "[MASK]", ".", "orange", "yellow", "plate",
         "red", "cube", "a", "the", "bowl"]


@pytest.fixture(scope="module")
def gdino_sam_dirs(offline_env, tmp_path_factory):
    """Tiny random GroundingDINO and SAM checkpoints written with save_pretrained."""
    pytest.importorskip("torch", reason="torch is not importable")
    tf = pytest.importorskip("transformers", reason="transformers is not importable")
    import torch

    torch.manual_seed(0)  # random weights, the same every run
    root = tmp_path_factory.mktemp("hf")
    (root / "tok").mkdir()
    (root / "tok" / "vocab.txt").write_text("\n".join(VOCAB) + "\n")
    tokenizer = tf.BertTokenizer.from_pretrained(str(root / "tok"), local_files_only=True)

    backbone = tf.SwinConfig(window_size=7, embed_dim=8, depths=[1, 1, 1, 1],
                             num_heads=[1, 1, 1, 1], image_size=64,
                             out_features=["stage2", "stage3", "stage4"], out_indices=[2, 3, 4])
    text = tf.BertConfig(vocab_size=len(VOCAB), hidden_size=16, num_hidden_layers=1,
                         num_attention_heads=2, intermediate_size=16, max_position_embeddings=64)
    gd_cfg = tf.GroundingDinoConfig(
        backbone_config=backbone, text_config=text, d_model=32,  # GroupNorm(32, d_model)
        encoder_layers=1, decoder_layers=2,  # decoder box heads are tied across >= 2 layers
        encoder_attention_heads=2, decoder_attention_heads=2, encoder_ffn_dim=16,
        decoder_ffn_dim=16, num_queries=12, num_feature_levels=4, encoder_n_points=2,
        decoder_n_points=2, max_text_len=32)
    gd = tf.GroundingDinoForObjectDetection(gd_cfg)
    gd_proc = tf.GroundingDinoProcessor(
        image_processor=tf.GroundingDinoImageProcessor(
            size={"shortest_edge": 120, "longest_edge": 160}),
        tokenizer=tokenizer)
    gd.save_pretrained(root / "gdino")
    gd_proc.save_pretrained(root / "gdino")

    sam_cfg = tf.SamConfig(
        vision_config=dict(hidden_size=16, num_hidden_layers=2, num_attention_heads=2,
                           image_size=64, patch_size=16, output_channels=16, window_size=2,
                           global_attn_indexes=[1], num_pos_feats=8, mlp_dim=32),
        prompt_encoder_config=dict(hidden_size=16, image_size=64, patch_size=16,
                                   mask_input_channels=4),
        mask_decoder_config=dict(hidden_size=16, mlp_dim=32, num_hidden_layers=2,
                                 num_attention_heads=2, iou_head_hidden_dim=16))
    sam = tf.SamModel(sam_cfg)
    sam_proc = tf.SamProcessor(image_processor=tf.SamImageProcessor(
        size={"longest_edge": 64}, pad_size={"height": 64, "width": 64}))
    sam.save_pretrained(root / "sam")
    sam_proc.save_pretrained(root / "sam")
    return root / "gdino", root / "sam"


def test_gdino_sam_end_to_end_from_paths(gdino_sam_dirs):
    gdino_dir, sam_dir = gdino_sam_dirs
    det = GroundingDinoSamDetector(gdino_dir, sam_dir, box_threshold=0.0, text_threshold=0.0,
                                   max_detections=8)
    assert isinstance(det, Detector) and det.name == "gdino-sam" and det.ground_truth is False
    assert det._box_kw == "threshold"  # transformers 5.x post-processing signature
    props = det.detect(_obs(), ["Orange", "yellow plate"])
    _check_proposals(props, "gdino-sam", set(QUERIES))
    assert len(props) <= 8
    assert any(p.mask is not None for p in props)
    for p in props:
        assert set(p.attributes["phrase_scores"]) == set(QUERIES)
        assert p.score == pytest.approx(max(p.attributes["phrase_scores"].values()))
        assert 0.0 <= p.attributes["box_score"] <= 1.0
        assert p.attributes["mask_source"] in ("sam", "none")
    # nothing passes a threshold of 1 (sigmoid < 1): SAM is not even run
    strict = GroundingDinoSamDetector(gdino_dir, sam_dir, box_threshold=1.0)
    assert strict.detect(_obs(), QUERIES) == []
    assert det.detect(_obs(), []) == []  # no prompt, no default queries


def test_gdino_sam_gets_rgb_and_prebuilt_models(gdino_sam_dirs):
    import transformers as tf

    gdino_dir, sam_dir = gdino_sam_dirs
    gd = tf.AutoModelForZeroShotObjectDetection.from_pretrained(gdino_dir, local_files_only=True)
    seen = {}
    gd.register_forward_pre_hook(
        lambda m, args, kwargs: seen.update(kwargs), with_kwargs=True)
    det = GroundingDinoSamDetector(
        gdino_model=gd,
        gdino_processor=tf.AutoProcessor.from_pretrained(gdino_dir, local_files_only=True),
        sam_model=tf.SamModel.from_pretrained(sam_dir, local_files_only=True),
        sam_processor=tf.SamProcessor.from_pretrained(sam_dir, local_files_only=True),
        box_threshold=0.0, text_threshold=0.0, default_queries=["red cube"])
    red = np.zeros((H, W, 3), np.uint8)
    red[..., 0] = 255
    props = det.detect(_obs(red))  # default query
    _check_proposals(props, "gdino-sam", {"red cube"})
    px = seen["pixel_values"][0]  # ImageNet-normalised, RGB: red is +2.2, blue -1.8
    centre = px[:, px.shape[1] // 2, px.shape[2] // 2]
    assert centre[0] > 2.0 and centre[1] < -1.5 and centre[2] < -1.5
    assert seen["input_ids"][0].tolist()[:4] == [2, VOCAB.index("red"), VOCAB.index("cube"), 5]
