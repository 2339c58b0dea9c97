"""The default model's training data built from the real CMU files: held-out files, still class."""

import numpy as np
import pytest
from bag_helpers import CMU_LI

from ngc_ros.data.tracker_views import STILL
from ngc_ros.training.cmu_positions import cmu_li_positions_data


@pytest.mark.skipif(not CMU_LI.is_dir(), reason='needs ../shared/data/cmu_li')
def test_default_model_data_hold_out_training_files_and_add_a_still_class():
    data = cmu_li_positions_data(CMU_LI, tau=10, horizon=10, stride=8)
    assert data.class_names[-1] == STILL and 'washwindow' not in data.class_names
    assert 'washwindow' in data.description and 'walking_5' in data.description
    assert data.layout == 'ntu-25' and data.representation == 'positions'
    assert set(np.unique(data.train.labels)) == set(range(len(data.class_names)))
    # Body frame: the newest observed root sits at the origin.
    np.testing.assert_allclose(data.train.observed[:, -1, 0], 0.0, atol=1e-9)

