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


@pytest.fixture(scope="module")
def corpus_deadline():
    """The input fuzz corpus's one generous timeout (tests/fuzz_inputs.py): a hang stops the
    worker with a traceback dump instead of waiting forever; no case has a time verdict."""
    import faulthandler

    from tests.fuzz_inputs import CORPUS_TIMEOUT

    faulthandler.dump_traceback_later(CORPUS_TIMEOUT, exit=True)
    yield
    faulthandler.cancel_dump_traceback_later()
