"""The XML part of the input fuzz corpus (tests/fuzz_xml.py): URDF/SDFormat/MJCF files named by
a model file and CASPR folders; hostile, non-finite, out-of-range and including files are
refused naming the file; the valid ones load (or import) and run a short run."""

import pytest

from tests.fuzz_inputs import chunks, judge_chunk

pytestmark = pytest.mark.usefixtures("corpus_deadline")


@pytest.mark.parametrize("kinds, index", chunks(("multibody", "caspr")))
def test_multibody_files_and_caspr_folders(kinds, index, tmp_path):
    bad = judge_chunk(kinds, index, tmp_path)
    assert not bad, "\n".join(bad)
