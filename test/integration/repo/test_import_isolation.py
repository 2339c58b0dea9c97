"""Importing msg_adapters in a fresh interpreter loads neither torch nor ngc_ros; the
device and precision names and the replay and evaluate tools load no torch."""
import subprocess
import sys

import pytest


@pytest.mark.parametrize(('package', 'modules', 'forbidden'), [
    ('msg_adapters',
     'action, body_tracking, cdr, diagnostics, markers, skeleton, stamps, topics, trajectory, xyz',
     ('torch', 'ngc_ros')),
    # Names are checked before any model loads; live playback and argument errors
    # must not wait for torch.
    ('ngc_ros.model', 'device_names, precision_names', ('torch',)),
    ('ngc_ros.cli', 'replay, evaluate', ('torch',)),
])
def test_layering(package, modules, forbidden):
    """msg_adapters never loads torch or the model; the name modules and the replay and
    evaluate tools load no torch until a model is asked for."""
    code = (f'import sys; from {package} import {modules}; '
            f'print([m for m in {forbidden!r} if m in sys.modules])')
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            check=True)
    assert result.stdout.strip() == '[]'

