"""The CyberGlove III layout: the CyberGlove II's 22 sensors in 12-bit counts, and how a glove is told from it."""

import pytest

import glove_estimators
from glove_estimators.hand import (
    CYBERGLOVE3_22, CYBERGLOVE_22, CYBERGLOVE_DEFAULT_GAIN, LAYOUTS, get_layout, layout_for_columns,
    layout_for_width,
)


def test_the_layout_is_the_cyberglove_22_in_twelve_bit_counts():
    assert CYBERGLOVE3_22.name == "cyberglove3_22"
    assert CYBERGLOVE3_22.model == "CyberGlove III, 22 sensors"
    assert CYBERGLOVE3_22.count_range == (1, 4095)
    # Names, order, kinds, joints, directions, neighbours and pairs: every field of every sensor.
    assert CYBERGLOVE3_22.sensors == CYBERGLOVE_22.sensors
    assert CYBERGLOVE3_22.handedness == "right"


def test_it_is_listed_right_after_the_cyberglove_22_and_found_by_name():
    names = list(LAYOUTS)
    assert names[names.index("cyberglove_22") + 1] == "cyberglove3_22"
    assert get_layout("cyberglove3_22") is CYBERGLOVE3_22
    assert get_layout("cyberglove3_22", "left").handedness == "left"
    assert glove_estimators.CYBERGLOVE3_22 is CYBERGLOVE3_22
    assert "CYBERGLOVE3_22" in dir(glove_estimators)


def test_its_resolution_is_sixteen_eight_bit_steps():
    assert CYBERGLOVE3_22.count_scale == 16.0
    assert CYBERGLOVE3_22.count_unit == 16.0
    for kind, gain in CYBERGLOVE_DEFAULT_GAIN:
        sensor = next(s.name for s in CYBERGLOVE3_22.sensors if s.kind == kind)
        assert CYBERGLOVE3_22.default_gain_of(sensor) == 16 * gain


def test_names_alone_give_the_first_layout_and_the_counts_choose_when_they_leave_its_range():
    assert layout_for_columns(CYBERGLOVE_22.names) is CYBERGLOVE_22
    assert layout_for_width(22) is CYBERGLOVE_22
    eight_bit, twelve_bit = [40.0, 130.0, 254.0], [700.0, 1900.0, 4000.0]
    cases = [
        (eight_bit, CYBERGLOVE_22),
        (twelve_bit, CYBERGLOVE3_22),
        (eight_bit + [300.0], CYBERGLOVE_22),  # a spike of an 8-bit glove stays outside its range
        (twelve_bit + [1e6], CYBERGLOVE3_22),  # and a spike of a 12-bit glove outside its own
        ([1e6, 2e6], CYBERGLOVE_22),  # no range holds the median: the first, whose check refuses them
        ([float("nan")] + twelve_bit, CYBERGLOVE_22),  # NaN is refused by the finiteness checks of the first
        ([], CYBERGLOVE_22),
    ]
    for counts, expected in cases:
        assert layout_for_columns(CYBERGLOVE_22.names, counts=counts) is expected, counts
        assert layout_for_width(22, counts=counts) is expected, counts


def test_counts_choose_among_the_layouts_holding_a_subset_of_names():
    subset = ["index_mpj", "middle_mpj", "middle_index_abduction"]
    assert layout_for_columns(subset).name == "cyberglove_18"
    assert layout_for_columns(subset, counts=[150.0, 90.0]).name == "cyberglove_18"
    assert layout_for_columns(subset, counts=[2000.0, 1500.0]) is CYBERGLOVE3_22
    # An exact match wins over a superset whatever the counts: a full 5DT frame stays a 5DT frame.
    dg5 = get_layout("5dt_16")
    assert layout_for_columns(dg5.names, counts=[0.0, 100.0]) is dg5
    assert layout_for_columns(dg5.names, counts=[0.0, 3000.0]) is dg5


@pytest.mark.parametrize("layout", list(LAYOUTS.values()), ids=lambda lay: lay.name)
def test_every_layout_is_found_from_its_names_and_counts_over_its_range(layout):
    low, high = layout.count_range
    assert layout_for_columns(layout.names, counts=[low, (low + high) / 2, high]) is layout
    if layout.n_sensors == 22:
        assert layout_for_width(22, counts=[low, (low + high) / 2, high]) is layout
