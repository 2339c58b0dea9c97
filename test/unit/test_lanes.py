"""The two test lanes: every test file is in one, and the unit lane's rule holds."""
import subprocess
from pathlib import Path

import pytest
import rclpy

TEST_ROOT = Path(__file__).resolve().parents[1]


def test_every_test_file_lives_in_a_lane():
    assert sorted(p.name for p in TEST_ROOT.glob('test_*.py')) == []
    for lane in ('unit', 'integration'):
        assert len(list((TEST_ROOT / lane).glob('test_*.py'))) > 10, lane


def test_a_unit_test_cannot_start_a_process():
    with pytest.raises(AssertionError, match='started a process: move it to test/integration'):
        subprocess.run(['true'], check=True)


def test_a_unit_test_cannot_join_dds():
    with pytest.raises(AssertionError, match='initialised rclpy'):
        rclpy.init()


def test_this_test_carries_the_unit_marker(request):
    assert request.node.get_closest_marker('unit') is not None
    assert request.node.get_closest_marker('integration') is None
