"""The model-file part of the input fuzz corpus (tests/fuzz_models.py): every bad model file is
refused with a ModelError naming the file and the field, nothing raises anything else, nothing
hangs, nothing bad loads; the valid rewritings load and run a short run."""

import collections

import pytest

from tests.fuzz_inputs import chunks, corpus, corpus_cached, judge_chunk

pytestmark = pytest.mark.usefixtures("corpus_deadline")


@pytest.mark.parametrize("kinds, index", chunks(("model",)))
def test_model_files(kinds, index, tmp_path):
    bad = judge_chunk(kinds, index, tmp_path)
    assert not bad, "\n".join(bad)


def test_the_corpus_is_large_seeded_and_covers_every_path():
    cases = corpus_cached()
    count = collections.Counter(c.kind for c in cases)
    assert count["model"] >= 500 and count["scenario"] >= 150 and count["override"] >= 50
    assert count["multibody"] >= 40 and count["caspr"] >= 40 and count["study"] >= 15
    valid = collections.Counter(c.kind for c in cases if c.expect == "valid")
    assert all(valid[k] > 0 for k in count), valid
    again = corpus()
    assert [(c.name, c.files, c.target) for c in again] == [(c.name, c.files, c.target) for c in cases]
