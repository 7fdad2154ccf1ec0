"""The long-term experience store: round trip, persistence, filters, ranking, repairs, fallback."""

import logging
import os
from pathlib import Path

import numpy as np
import pytest

from unimanip.errors import UniManipError
from unimanip.memory import experience as xp
from unimanip.memory.experience import (
    EMBEDDING_DIM,
    Experience,
    ExperienceEmbedding,
    ExperienceStore,
    MemoryStoreError,
    Retrieved,
    default_memory_dir,
    hashed_embedding,
)
from unimanip.perception import embedding as emb_mod


def exp(task="put the orange in the plate", op="move_to(orange_1, grasp)", tool="move_to",
        diagnosis="grasp_slip", repair="re-grasp lower by 1 cm", outcome="success",
        scene="orange_1 on table_1; plate_1 on table_1", stamp=None, **kw):
    fields = dict(task=task, op=op, tool=tool, diagnosis=diagnosis, repair=repair,
                  outcome=outcome, scene=scene, **kw)
    if stamp is not None:
        fields["stamp"] = stamp
    return Experience(**fields)


@pytest.fixture
def store(tmp_path):
    """A store with the hashed embedding: no model load, fast."""
    return ExperienceStore(tmp_path / "mem", embedding=ExperienceEmbedding("hashed"))


@pytest.fixture
def no_embedder(monkeypatch):
    """UNIMANIP_NO_EMBEDDER=1 and a fresh embedder singleton; all restored afterwards.

    The singleton's state is patched (not reset), so a MiniLM already loaded by another
    test is back in place afterwards and is not loaded a second time.
    """
    monkeypatch.setenv(emb_mod.DISABLE_ENV, "1")
    monkeypatch.setattr(emb_mod, "_EMBEDDER", None)
    monkeypatch.setattr(emb_mod, "_FAILED", None)
    monkeypatch.setattr(xp, "_FALLBACK_WARNED", False)
    yield


def minilm():
    pytest.importorskip("torch")
    pytest.importorskip("transformers")
    if not emb_mod.available():
        pytest.skip(f"MiniLM unavailable: {emb_mod.missing_requirements()}")


# ------------------------------------------------------------------ round trip
def test_add_list_count_clear_round_trip(store):
    assert store.count() == 0 and store.list() == []
    a = store.add(exp(stamp=100.0))
    b = store.add(exp(task="open the drawer", op="operate(drawer_1, pull)", tool="operate",
                      diagnosis="collision", repair="", outcome="failure", stamp=200.0,
                      robot="a1"))
    assert a != b and store.count() == 2
    listed = store.list()
    assert [e.id for e in listed] == [b, a]  # newest first
    assert listed[0].task == "open the drawer" and listed[0].robot == "a1"
    assert listed[0].outcome == "failure" and listed[0].stamp == 200.0
    assert listed[1] == exp(stamp=100.0).model_copy(update={"id": a})
    assert store.list(limit=1)[0].id == b
    assert store.get(a).repair == "re-grasp lower by 1 cm" and store.get("nope") is None
    assert store.clear() == 2
    assert store.count() == 0 and store.list() == [] and store.clear() == 0


def test_persists_across_instances(tmp_path):
    path = tmp_path / "mem"
    first = ExperienceStore(path, embedding=ExperienceEmbedding("hashed"))
    i = first.add(exp())
    again = ExperienceStore(str(path), embedding=ExperienceEmbedding("hashed"))
    assert again.path == path and again.count() == 1
    assert again.list()[0].id == i and again.list()[0].task == "put the orange in the plate"
    hits = again.retrieve("put the orange in the plate", k=3)
    assert [h.id for h in hits] == [i]


def test_path_from_env_and_default(tmp_path, monkeypatch):
    monkeypatch.setenv(xp.MEMORY_DIR_ENV, str(tmp_path / "envmem"))
    assert default_memory_dir() == tmp_path / "envmem"
    assert ExperienceStore(embedding=ExperienceEmbedding("hashed")).path == tmp_path / "envmem"
    assert (tmp_path / "envmem").is_dir()
    monkeypatch.delenv(xp.MEMORY_DIR_ENV)
    import platformdirs

    assert default_memory_dir() == Path(platformdirs.user_data_dir("unimanip")) / "memory"


# --------------------------------------------------------------------- retrieve
def test_retrieve_filters_by_metadata(store):
    store.add(exp(diagnosis="grasp_slip", outcome="success"))
    store.add(exp(diagnosis="grasp_slip", outcome="failure", repair="push harder"))
    store.add(exp(diagnosis="collision", repair="raise the approach"))
    store.add(exp(diagnosis="collision", tool="operate", op="operate(drawer_1, pull)"))
    query = "put the orange in the plate"
    assert len(store.retrieve(query, k=10)) == 4
    slips = store.retrieve(query, k=10, diagnosis="grasp_slip")
    assert len(slips) == 2 and {r.experience.diagnosis for r in slips} == {"grasp_slip"}
    both = store.retrieve(query, k=10, diagnosis="grasp_slip", outcome="failure")
    assert [r.experience.repair for r in both] == ["push harder"]
    three = store.retrieve(query, k=10, diagnosis="collision", tool="operate")
    assert [r.experience.op for r in three] == ["operate(drawer_1, pull)"]
    assert store.retrieve(query, k=10, diagnosis="occlusion") == []
    assert len(store.retrieve(query, k=1)) == 1 and store.retrieve(query, k=0) == []


def test_retrieve_empty_store(store):
    assert store.retrieve("anything") == []


def test_retrieved_text_is_one_prompt_line(store):
    store.add(exp(scene="line one\nline two"))
    (hit,) = store.retrieve("orange plate")
    assert isinstance(hit, Retrieved)
    assert hit.text() == ("[worked] grasp_slip on move_to(orange_1, grasp): re-grasp lower "
                          "by 1 cm (put the orange in the plate)")
    assert 0.0 <= hit.distance <= 2.0 and hit.similarity == pytest.approx(1 - hit.distance)
    failed = Retrieved(experience=exp(outcome="failure", repair=""), id="x", distance=0.5)
    assert failed.text().startswith("[failed] grasp_slip on ") and "no repair" in failed.text()
    assert "\n" not in exp(scene="a\nb").document()


def test_similarity_ranks_semantically_close_task_first(tmp_path):
    minilm()
    s = ExperienceStore(tmp_path / "mem")  # default: auto -> the shared MiniLM
    s.add(exp(task="open the drawer of the cabinet", op="operate(drawer_1, pull)",
              tool="operate", diagnosis="handle_missed", scene="cabinet_1 with drawer_1"))
    s.add(exp(task="put the orange in the plate"))
    s.add(exp(task="wipe the table with the sponge", op="move_to(sponge_1, grasp)",
              diagnosis="occlusion", scene="sponge_1 on table_1"))
    assert s.embedding_kind == "minilm"
    assert s._col.metadata[xp._META_KIND] == "minilm"
    hits = s.retrieve("drop the fruit onto the dish", k=3)
    assert hits[0].experience.task == "put the orange in the plate"
    assert hits[0].similarity > hits[1].similarity


# ---------------------------------------------------------------- preferred repair
def test_preferred_repair_prefers_what_worked(store):
    store.add(exp(repair="push harder", outcome="failure", stamp=1.0))
    store.add(exp(repair="push harder", outcome="failure", stamp=2.0))
    store.add(exp(repair="push harder", outcome="failure", stamp=3.0))
    assert store.preferred_repair("grasp_slip", "move_to") is None  # nothing worked
    store.add(exp(repair="re-grasp lower by 1 cm", outcome="success", stamp=4.0))
    store.add(exp(repair="Re-grasp  lower by 1 cm", outcome="success", stamp=5.0))
    store.add(exp(repair="open the gripper wider", outcome="success", stamp=6.0))
    # another tool's and another diagnosis' successes do not count
    store.add(exp(tool="operate", repair="open the gripper wider", outcome="success"))
    store.add(exp(diagnosis="collision", repair="open the gripper wider", outcome="success"))
    assert store.preferred_repair("grasp_slip", "move_to") == "Re-grasp  lower by 1 cm"
    assert store.preferred_repair("occlusion", "move_to") is None
    assert store.preferred_repair("grasp_slip", "operate") == "open the gripper wider"


def test_preferred_repair_ties_go_to_similar_then_recent(store):
    store.add(exp(task="put the orange in the plate", repair="re-grasp lower",
                  stamp=10.0))
    store.add(exp(task="stack the red cube on the blue cube", op="move_to(cube_1, grasp)",
                  scene="cube_1 and cube_2 on table_1", repair="close the gripper slower",
                  stamp=20.0))
    assert store.preferred_repair("grasp_slip", "move_to") == "close the gripper slower"
    assert store.preferred_repair("grasp_slip", "move_to",
                                  query="put the orange in the plate") == "re-grasp lower"
    assert store.preferred_repair("grasp_slip", "move_to",
                                  query="stack the red cube") == "close the gripper slower"


# -------------------------------------------------------------- hashed fallback
def test_hashed_embedding_is_deterministic_unit_and_lexical():
    a = hashed_embedding("put the orange in the plate")
    assert a.shape == (EMBEDDING_DIM,) and a.dtype == np.float32
    assert np.linalg.norm(a) == pytest.approx(1.0, abs=1e-5)
    assert np.array_equal(a, hashed_embedding("Put the ORANGE in the plate!"))
    close = float(a @ hashed_embedding("put the oranges on the plate"))
    far = float(a @ hashed_embedding("open the drawer of the cabinet"))
    assert close > far
    assert np.linalg.norm(hashed_embedding("")) == pytest.approx(1.0, abs=1e-5)


def test_fallback_without_embedder(tmp_path, no_embedder, caplog):
    ef = ExperienceEmbedding()
    with caplog.at_level(logging.WARNING, logger=xp.__name__):
        s = ExperienceStore(tmp_path / "mem", embedding=ef)
        s.add(exp())
        s.add(exp(task="open the drawer", op="operate(drawer_1, pull)", tool="operate",
                  diagnosis="collision", scene="cabinet_1"))
        assert ef.kind == "hashed" and s.embedding_kind == "hashed"
        ExperienceStore(tmp_path / "mem2").add(exp())  # a second store: no second warning
    warnings = [r for r in caplog.records if r.name == xp.__name__ and "hashed" in r.message]
    assert len(warnings) == 1
    assert s._col.metadata[xp._META_KIND] == "hashed"
    hits = s.retrieve("open the drawer", k=2)
    assert hits[0].experience.task == "open the drawer"
    rows = ef(["open the drawer"])
    assert len(rows) == 1 and np.array_equal(rows[0], hashed_embedding("open the drawer"))
    with pytest.raises(MemoryStoreError, match="unavailable"):
        ExperienceEmbedding("minilm")(["x"])


def test_reopened_with_other_embedding_is_reembedded(tmp_path, monkeypatch):
    minilm()
    path = tmp_path / "mem"
    ExperienceStore(path).add(exp(task="open the drawer", op="operate(drawer_1, pull)",
                                  tool="operate", diagnosis="collision"))
    ExperienceStore(path).add(exp())
    # now as on a core install: the same directory, without the model
    monkeypatch.setenv(emb_mod.DISABLE_ENV, "1")
    monkeypatch.setattr(emb_mod, "_EMBEDDER", None)
    monkeypatch.setattr(emb_mod, "_FAILED", None)
    s = ExperienceStore(path)
    hits = s.retrieve("open the drawer", k=2)
    assert s._col.metadata[xp._META_KIND] == "hashed"
    assert hits[0].experience.task == "open the drawer"
    expected = 1 - float(hashed_embedding("open the drawer")
                         @ hashed_embedding(hits[0].experience.document()))
    assert hits[0].distance == pytest.approx(expected, abs=1e-4)  # hashed vectors now


def test_config_round_trip_registered():
    from chromadb.utils.embedding_functions import known_embedding_functions

    ef = ExperienceEmbedding("hashed")
    assert known_embedding_functions[ef.name()] is ExperienceEmbedding
    rebuilt = ExperienceEmbedding.build_from_config(ef.get_config())
    assert rebuilt.requested == "hashed" and not ef.is_legacy()
    assert ExperienceEmbedding().get_config() == {"kind": "auto"}
    with pytest.raises(MemoryStoreError):
        ExperienceEmbedding("onnx")


# ----------------------------------------------------------------------- errors
def test_unwritable_path_is_a_memory_store_error(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a directory")
    with pytest.raises(MemoryStoreError, match="cannot create") as info:
        ExperienceStore(blocker / "mem", embedding=ExperienceEmbedding("hashed"))
    assert isinstance(info.value, UniManipError) and str(blocker) in str(info.value)


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0,
                    reason="permissions do not bind root")
def test_read_only_dir_is_a_memory_store_error(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        with pytest.raises(MemoryStoreError, match="not writable"):
            ExperienceStore(ro, embedding=ExperienceEmbedding("hashed"))
    finally:
        ro.chmod(0o700)


def test_corrupt_database_is_a_memory_store_error(tmp_path):
    path = tmp_path / "mem"
    path.mkdir()
    (path / "chroma.sqlite3").write_bytes(b"this is not sqlite" * 300)
    with pytest.raises(MemoryStoreError, match="cannot open the experience memory"):
        ExperienceStore(path, embedding=ExperienceEmbedding("hashed"))
