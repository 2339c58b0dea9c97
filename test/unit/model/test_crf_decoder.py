"""The numpy decoder of the runner against brute-force enumeration of every label path."""
import math

import numpy as np
import pytest
import torch
from crf_helpers import all_path_scores, random_crf

from ngc_ros.model.crf_decoder import CRFDecoder


@pytest.mark.parametrize('num_classes,length,seed', [(2, 1, 0), (3, 4, 1), (4, 5, 2), (5, 6, 3)])
def test_path_and_newest_marginals_match_enumeration(num_classes, length, seed):
    """Per window of a batch: the Viterbi path is the best-scoring path, the marginals of
    the newest frame the enumerated ones (the potentials rounded to float32 first, as
    the decoder keeps them)."""
    crf = random_crf(num_classes, seed).float().double()       # float32-exact potentials
    decoder = CRFDecoder(crf)
    rng = np.random.default_rng(seed)
    emissions = (rng.normal(size=(3, length, num_classes)) * 2).astype(np.float32)
    paths, marginals = decoder.decode(emissions)
    assert paths.shape == (3, length) and marginals.shape == (3, num_classes)
    for b in range(3):
        scores = all_path_scores(crf, torch.from_numpy(emissions[b:b + 1]).double())
        assert tuple(paths[b].tolist()) == max(scores, key=scores.get)
        log_z = math.log(sum(math.exp(s) for s in scores.values()))
        brute = [sum(math.exp(s - log_z) for p, s in scores.items() if p[-1] == c)
                 for c in range(num_classes)]
        np.testing.assert_allclose(marginals[b], brute, rtol=0, atol=1e-6)


def test_a_forbidden_transition_is_never_taken_and_large_emissions_stay_finite():
    crf = random_crf(3, 9).float()
    with torch.no_grad():
        crf.transitions[:, 1] = -1e4                  # nothing may move into class 1
    emissions = np.zeros((1, 4, 3), np.float32)
    emissions[0, :, 1] = 50.0                           # ... however strongly it is seen
    emissions[0, 0, 1] = 900.0                          # a huge first score
    paths, marginals = CRFDecoder(crf).decode(emissions)
    assert 1 not in paths[0, 1:].tolist() and np.isfinite(marginals).all()
    assert marginals[0].sum() == pytest.approx(1.0) and marginals[0, 1] < 1e-9
