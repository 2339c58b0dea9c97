"""Packaging: a real colcon build installs what `ros2 run` and ament_index need."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from bag_helpers import REPO

EXECUTABLES = ('predictor', 'managed_predictor', 'replay', 'record', 'convert', 'train',
               'evaluate', 'bench', 'demo')
VENV_BIN = Path(sys.executable).parent


@pytest.fixture(scope='module')
def colcon_install(tmp_path_factory):
    """Build the package with colcon (ament_python) into a temporary workspace."""
    colcon = shutil.which('colcon', path=str(VENV_BIN)) or shutil.which('colcon')
    if colcon is None:
        pytest.fail('colcon is not installed (it is in requirements-dev.txt)')
    work = tmp_path_factory.mktemp('colcon')
    src = work / 'src'
    src.mkdir()
    # colcon builds in place from the package folder; copy the tracked sources only.
    shutil.copytree(REPO, src / 'ngc_ros', ignore=shutil.ignore_patterns(
        '.venv', '.git', 'build', 'install', 'log', '__pycache__', '*.egg-info', 'runs'))
    env = {**os.environ, 'PATH': f'{VENV_BIN}:{os.environ["PATH"]}'}
    result = subprocess.run(
        [colcon, 'build', '--base-paths', str(src), '--build-base', str(work / 'build'),
         '--install-base', str(work / 'install'), '--event-handlers', 'console_direct-'],
        cwd=work, env=env, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    return work / 'install' / 'ngc_ros'


def test_colcon_installs_executables_under_lib_ngc_ros(colcon_install):
    for name in EXECUTABLES:
        path = colcon_install / 'lib' / 'ngc_ros' / name
        assert path.is_file() and os.access(path, os.X_OK), name


def test_colcon_installs_the_ament_marker_params_and_model(colcon_install):
    marker = colcon_install / 'share' / 'ament_index' / 'resource_index' / 'packages' / 'ngc_ros'
    assert marker.is_file()
    assert (colcon_install / 'share' / 'ngc_ros' / 'package.xml').is_file()
    assert (colcon_install / 'share' / 'ngc_ros' / 'params' / 'predictor.yaml').is_file()
    assert (colcon_install / 'share' / 'ngc_ros' / 'models' / 'default_model.pt').is_file()


@pytest.mark.parametrize('name', EXECUTABLES)
def test_each_venv_executable_prints_a_useful_help(name):
    result = subprocess.run([str(VENV_BIN / name), '--help'], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    assert 'usage' in result.stdout.lower() and len(result.stdout) > 200
