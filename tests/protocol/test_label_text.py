"""label_text: every dtype a label column comes in reads as the same strings, a missing value as ""."""

import numpy as np
import pandas as pd
import pytest

from glove_estimators.protocol._labels import label_text, select, with_categorical_labels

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


def test_categorical_labels_select_the_same_rows():
    y = pd.DataFrame({"motion": ["flat", "wedge_both", None, "fist"], "pair": ["", "ring_pinky", "", None],
                      "repetition": [0, 0, 1, 1]})
    categorical = with_categorical_labels(y)
    assert all(isinstance(categorical[c].dtype, pd.CategoricalDtype) for c in ("motion", "pair"))
    assert categorical["repetition"].dtype == y["repetition"].dtype
    for motion, pair in (("flat", None), (("wedge_both", "fist"), None), ("wedge_both", "ring_pinky"), ("", ""),
                         (("flat", "fist"), "")):
        np.testing.assert_array_equal(select(categorical, motion, pair=pair), select(y, motion, pair=pair))
    assert label_text(categorical["pair"]).tolist() == label_text(y["pair"]).tolist() == ["", "ring_pinky", "", ""]
