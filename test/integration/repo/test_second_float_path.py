"""The second float path of ``scripts/test.sh``: torch really runs its portable kernels.

The suite's real trainings (marker ``trains``) run again with ``ATEN_CPU_CAPABILITY``
set to ``default``; that pass only means something if torch honours the variable (it is
read once, at the first kernel dispatch) instead of keeping this CPU's AVX2/AVX-512 code.
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]
INTEGRATION = REPO / 'test' / 'integration'
PROBE = 'import torch; torch.ones(3).sum(); print(torch.backends.cpu.get_cpu_capability())'


def _capability(**env: str) -> str:
    result = subprocess.run([sys.executable, '-c', PROBE], capture_output=True, text=True,
                            check=True, env={**os.environ, **env}, timeout=120)
    return result.stdout.strip()


def test_the_portable_kernels_are_what_the_second_pass_runs():
    assert _capability(ATEN_CPU_CAPABILITY='default') == 'DEFAULT'


def test_the_test_script_runs_the_trainings_again_on_them():
    script = (REPO / 'scripts' / 'test.sh').read_text()
    assert 'ATEN_CPU_CAPABILITY=default .venv/bin/python -m pytest -q -m trains' in script
    marked = [path.name for path in INTEGRATION.rglob('test_*.py')
              if 'pytestmark = pytest.mark.trains' in path.read_text()]
    assert set(marked) >= {'test_training.py', 'test_train_datasets.py'}


@pytest.mark.parametrize('name', ['test_training.py', 'test_train_datasets.py',
                                  'test_real_data_training.py', 'test_training_ddp.py'])
def test_every_file_that_trains_is_marked(name):
    [path] = INTEGRATION.rglob(name)
    assert 'pytestmark = pytest.mark.trains' in path.read_text()
