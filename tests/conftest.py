"""Shared fixtures: small images keep simulated tests fast."""

import os

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture
def small_config():
    from unimanip.sim.config import SimConfig

    return SimConfig(wrist_width=160, wrist_height=120, video_width=96, video_height=72)
