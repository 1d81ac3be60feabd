"""The scenario-file, --set and study-file part of the input fuzz corpus
(tests/fuzz_scenarios.py): every bad input is refused with a ScenarioError (or the ModelError
of the model file it names) naming the file or the override and the field; the valid ones load
and run a short run."""

import pytest

from tests.fuzz_inputs import chunks, judge_chunk

pytestmark = pytest.mark.usefixtures("corpus_deadline")


@pytest.mark.parametrize("kinds, index", chunks(("scenario", "override", "study")))
def test_scenarios_overrides_and_studies(kinds, index, tmp_path):
    bad = judge_chunk(kinds, index, tmp_path)
    assert not bad, "\n".join(bad)
