"""Per-reason warning throttling, on a clock the tests set (no ROS)."""

from ngc_ros.pipeline.throttled_log import WarningThrottle

PERIOD_S = 2.0


def test_a_flood_of_one_reason_hides_no_other():
    throttle = WarningThrottle(PERIOD_S)
    logged = [throttle.admit('rejected_non_finite', 'nan', t / 10) for t in range(10)]
    assert logged == ['nan'] + [None] * 9
    assert throttle.admit('resets_gap', 'gap', 0.95) == 'gap'
    assert throttle.admit('rejected_joint_count', 'joints', 0.99) == 'joints'


def test_the_next_logged_warning_counts_the_suppressed_ones():
    throttle = WarningThrottle(PERIOD_S)
    assert throttle.admit('rejected_non_finite', 'nan', 10.0) == 'nan'
    for t in (10.5, 11.0, 11.99):
        assert throttle.admit('rejected_non_finite', 'nan', t) is None
    assert throttle.admit('rejected_non_finite', 'nan', 12.0) == 'nan (3 similar suppressed)'
    assert throttle.admit('rejected_non_finite', 'nan', 12.1) is None
    # The period runs from the last logged warning; nothing held back says nothing.
    assert throttle.admit('rejected_non_finite', 'nan', 14.0) == 'nan (1 similar suppressed)'
    assert throttle.admit('rejected_non_finite', 'nan', 20.0) == 'nan'


def test_each_reason_keeps_its_own_period_and_count():
    throttle = WarningThrottle(PERIOD_S)
    assert throttle.admit('a', 'first a', 0.0) == 'first a'
    assert throttle.admit('b', 'first b', 1.5) == 'first b'
    assert throttle.admit('a', 'a', 1.0) is None
    assert throttle.admit('b', 'b', 2.5) is None
    assert throttle.admit('a', 'a', 2.5) == 'a (1 similar suppressed)'
    assert throttle.admit('b', 'b', 3.4) is None
    assert throttle.admit('b', 'b', 3.5) == 'b (2 similar suppressed)'
