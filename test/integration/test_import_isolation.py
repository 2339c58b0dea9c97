"""Importing msg_adapters in a fresh interpreter loads neither torch nor ngc_ros."""
import subprocess
import sys

import pytest


@pytest.mark.parametrize(('modules', 'forbidden'), [
    ('action, body_tracking, cdr, diagnostics, markers, skeleton, stamps, topics, trajectory, xyz',
     ('torch', 'ngc_ros')),
])
def test_layering(modules, forbidden):
    """msg_adapters never loads torch or the model."""
    code = (f'import sys; from msg_adapters import {modules}; '
            f'print([m for m in {forbidden!r} if m in sys.modules])')
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            check=True)
    assert result.stdout.strip() == '[]'

