"""rzdg.structures.lanes: which lanes a zone's lateral span takes, and the WZDx impact."""
import pytest

from rzdg.structures.lanes import lane_centres_m, lane_statuses, vehicle_impact

W = 3.5     # two lanes in the direction of travel: centres at d = -1.75 and -5.25


def test_lane_centres_are_left_most_first_right_of_the_centre_line():
    assert lane_centres_m(2, W).tolist() == [-1.75, -5.25]


@pytest.mark.parametrize('span, statuses, impact', [
    ((-6.9, -3.8), ['open', 'closed'], 'some-lanes-closed-merge-left'),     # right lane
    ((-3.2, -0.3), ['closed', 'open'], 'some-lanes-closed-merge-right'),    # left lane
    ((-8.0, -6.9), ['open', 'open'], 'all-lanes-open'),                     # shoulder
    ((-7.3, -1.0), ['shift-left', 'shift-left'], 'all-lanes-open-shift-left'),
    ((-6.0, 2.0), ['shift-right', 'shift-right'], 'all-lanes-open-shift-right'),
    ((-5.25, -5.25), ['open', 'closed'], 'some-lanes-closed-merge-left'),   # centre included
])
def test_a_span_closes_the_lanes_whose_centres_it_covers(span, statuses, impact):
    assert lane_statuses(2, W, span) == statuses
    assert lane_statuses(2, W, span[::-1]) == statuses
    assert vehicle_impact(statuses) == impact


def test_impacts_of_three_lanes():
    assert vehicle_impact(['open', 'closed', 'open']) == 'some-lanes-closed'
    assert vehicle_impact(['closed', 'closed', 'closed']) == 'all-lanes-closed'
    assert vehicle_impact([]) == 'unknown'
