"""Fixtures the simulator tests share."""

import pybullet as p
import pytest


@pytest.fixture(scope="module")
def client():
    """A bare pybullet DIRECT client, one per test module."""
    cid = p.connect(p.DIRECT)
    yield cid
    p.disconnect(cid)
