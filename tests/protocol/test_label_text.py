"""label_text: every dtype a label column comes in reads as the same strings, a missing value as ""."""

import numpy as np
import pandas as pd
import pytest

from glove_estimators.protocol._labels import label_text, select

VALUES = ["flat", None, "wedge_both", "flat"]


@pytest.mark.parametrize("dtype", ["str", "string", "object", "category"])
def test_every_dtype_reads_as_the_same_strings(dtype):
    column = pd.Series(VALUES, dtype=dtype)
    text = label_text(column)
    assert text.tolist() == ["flat", "", "wedge_both", "flat"]
    assert not text.isna().any()


@pytest.mark.parametrize("dtype", ["str", "string", "object", "category"])
def test_select_finds_the_missing_label_by_the_empty_string(dtype):
    y = pd.DataFrame({"motion": pd.Series(VALUES, dtype=dtype)})
    np.testing.assert_array_equal(select(y, ""), [False, True, False, False])
    np.testing.assert_array_equal(select(y, ("flat", "wedge_both")), [True, False, True, True])
