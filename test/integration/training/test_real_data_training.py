"""A short run of the Table III recipe on the real CMU files must learn, not diverge.

This is the check that the defaults of an earlier version failed: with the
velocity residual and the unit penalty the free-running decoder exploded
(validation error 21.4 against 0.3 for zero velocity at 1000 ms).
"""

import numpy as np
import pytest
from bag_helpers import CMU_LI, REPO

from ngc_ros.cli.train import main
from ngc_ros.model.runner import ModelRunner
from ngc_ros.training.data_sources import cmu_li_data

#: Real trainings: run again on a second float path by scripts/test.sh (pytest.ini).
pytestmark = pytest.mark.trains

RECIPE = REPO / 'params' / 'train_cmu_table3.yaml'
ACTIONS = 'basketball,jumping,walking'


def angle_error(predicted: np.ndarray, future: np.ndarray) -> np.ndarray:
    """Mean exp-map triple error per horizon, global triples left out as the benchmark does."""
    return np.linalg.norm(predicted[:, :, 2:] - future[:, :, 2:], axis=-1).mean(axis=(0, 2))


@pytest.mark.slow
@pytest.mark.skipif(not CMU_LI.is_dir(), reason='needs ../shared/data/cmu_li')
def test_a_few_epochs_beat_zero_velocity_at_80_ms_on_held_out_real_files(tmp_path):
    out = tmp_path / 'run'
    assert main(['--config', str(RECIPE), '--data-dir', str(CMU_LI), '--out', str(out),
                 '--actions', ACTIONS, '--horizon', '10', '--epochs', '3',
                 '--window-stride', '3', '--torch-threads', '2']) == 0
    runner = ModelRunner.from_checkpoint(out / 'model.pt')
    val = cmu_li_data(CMU_LI, 10, 10, tuple(ACTIONS.split(','))).val
    predicted = np.concatenate([runner.predict(val.observed[i:i + 256])
                                for i in range(0, len(val), 256)])
    assert np.isfinite(predicted).all()
    model = angle_error(predicted, val.future)
    zero = angle_error(np.repeat(val.observed[:, -1:], 10, axis=1), val.future)
    assert model[1] < zero[1], (model, zero)
    assert model.max() < 2 * zero.max(), (model, zero)       # no divergence at any step
