"""Every registered detector plugin: it loads, says who it is, and refuses clearly.

The ones that need nothing external (``classic``; ``oracle`` with the simulated body)
also run on a rendered frame and must return well-formed proposals. ``yoloe`` and
``gdino-sam`` need the user's weights: built without them they must fail with a
PluginError that says what to provide (tests/perception/test_backends.py runs them on
tiny random-weight models).
"""

import pytest

from unimanip.errors import UniManipError
from unimanip.perception.registry import DETECTORS, get_detector
from unimanip.perception.types import Detector, Proposal


def _check(proposals, obs):
    h, w = obs.depth.shape
    for p in proposals:
        assert isinstance(p, Proposal)
        assert isinstance(p.label, str) and p.label
        assert 0.0 <= p.score <= 1.0
        x0, y0, x1, y1 = p.box_xyxy
        assert 0 <= x0 < x1 <= w and 0 <= y0 < y1 <= h
        if p.mask is not None:
            assert p.mask.shape == (h, w) and p.mask.dtype == bool and p.mask.any()


@pytest.fixture(scope="module")
def frame():
    from unimanip.motion.trajectory import smoothstep_move
    from unimanip.sim.config import SimConfig
    from unimanip.sim.embodiment import SimEmbodiment
    from unimanip.sim.scene import named_scenes
    from unimanip.sim.world import SimWorld

    with SimWorld(named_scenes()["vla12_put_orange_in_yellow_plate"], seed=0,
                  config=SimConfig(wrist_width=160, wrist_height=120)) as world:
        body = SimEmbodiment(world)
        body.follow_joint_trajectory(smoothstep_move(world.arm_q(), body.spec.observe_q,
                                                     body.spec.velocity_limits))
        yield body, body.observe()


def test_the_builtins_are_registered():
    assert {"classic", "yoloe", "gdino-sam", "oracle"} <= set(DETECTORS.names())


@pytest.mark.parametrize("name", DETECTORS.names())
def test_every_registered_detector_conforms(name, frame):
    body, obs = frame
    cls = DETECTORS.factory(name)
    assert isinstance(getattr(cls, "name", None), str)
    assert isinstance(getattr(cls, "ground_truth", None), bool)
    kwargs = {"body": body} if name == "oracle" else {}
    try:
        det = get_detector(name, **kwargs)
    except UniManipError as exc:  # needs the user's weights: must say so
        msg = str(exc)
        assert name in ("yoloe", "gdino-sam"), f"{name} failed to build: {msg}"
        assert "weights" in msg.lower() or "path" in msg.lower() or "download" in msg.lower()
        return
    assert isinstance(det, Detector)
    assert det.ground_truth == (name == "oracle")
    _check(det.detect(obs), obs)
    _check(det.detect(obs, ["the orange"]), obs)


def test_the_oracle_without_the_simulator_says_what_it_needs():
    with pytest.raises(UniManipError, match="oracle"):
        get_detector("oracle")
