"""Shared test fixtures. No test may send network traffic: LCM stays in-process."""

import os
from pathlib import Path

import pytest

os.environ.setdefault("LCM_DEFAULT_URL", "memq://")
os.environ["LCM_DEFAULT_URL"] = "memq://"

os.environ.setdefault("MPLBACKEND", "Agg")

TEST_MODELS = Path(__file__).parent / "models"
ROBOT_NAMES = ("bmarm", "spiderarm", "fastkit_planar")


@pytest.fixture(scope="session")
def robots():
    import drake_cable as dc

    return {name: dc.load_robot(name) for name in ROBOT_NAMES}


@pytest.fixture(scope="session")
def branching():
    import drake_cable as dc

    return dc.load_robot(TEST_MODELS / "branching.yaml")
