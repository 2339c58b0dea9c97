"""The two test lanes: every test file is in one, in its layer's folder, and the unit
lane's rule holds."""
import re
import subprocess
from pathlib import Path

import pytest
import rclpy

from ngc_ros.layering import LAYERS

TEST_ROOT = Path(__file__).resolve().parents[2]
#: The folders of a lane: one per layer of the package, and ``repo`` for the tests of the
#: repository as a whole (layer rules, lanes, packaging, scripts).
FOLDERS = (*LAYERS, 'repo')


def test_every_test_file_lives_in_a_lane_and_a_layer():
    misplaced = [str(p.relative_to(TEST_ROOT)) for p in TEST_ROOT.rglob('test_*.py')
                 if len(p.relative_to(TEST_ROOT).parts) != 3
                 or p.relative_to(TEST_ROOT).parts[0] not in ('unit', 'integration')
                 or p.parent.name not in FOLDERS]
    assert misplaced == []
    for lane in ('unit', 'integration'):
        assert len(list((TEST_ROOT / lane).rglob('test_*.py'))) > 10, lane


def test_every_test_folder_is_a_package():
    """Same file names in two folders import apart (``unit.bags.test_x``), and no test
    module imports another: shared code lives in the helper modules of ``test/``."""
    for folder in [*TEST_ROOT.glob('unit/*/'), *TEST_ROOT.glob('integration/*/'),
                   TEST_ROOT / 'unit', TEST_ROOT / 'integration']:
        if folder.name != '__pycache__':
            assert (folder / '__init__.py').is_file(), folder
    test_import = re.compile(r'\s*(from|import)\s+(\.|test_|unit\b|integration\b)')
    for path in TEST_ROOT.rglob('test_*.py'):
        for line in path.read_text().splitlines():
            assert not test_import.match(line), (path, line)


def test_a_unit_test_cannot_start_a_process():
    with pytest.raises(AssertionError, match='started a process: move it to test/integration'):
        subprocess.run(['true'], check=True)


def test_a_unit_test_cannot_join_dds():
    with pytest.raises(AssertionError, match='initialised rclpy'):
        rclpy.init()


def test_this_test_carries_the_unit_marker(request):
    assert request.node.get_closest_marker('unit') is not None
    assert request.node.get_closest_marker('integration') is None
