"""The CRF against brute-force enumeration of every label path (float64)."""
import math

import pytest
import torch
from crf_helpers import all_path_scores, random_crf

from ngc_ros.model.crf import LinearChainCRF


@pytest.mark.parametrize('num_classes,length,seed', [(2, 1, 0), (3, 4, 1), (4, 5, 2), (3, 6, 3)])
def test_log_partition_viterbi_and_marginal_match_enumeration(num_classes, length, seed):
    crf = random_crf(num_classes, seed)
    emissions = torch.randn(1, length, num_classes, dtype=torch.float64) * 2
    scores = all_path_scores(crf, emissions)
    values = torch.tensor(list(scores.values()), dtype=torch.float64)

    assert float(crf.log_partition(emissions)[0]) == pytest.approx(
        float(torch.logsumexp(values, 0)), abs=1e-10)

    best_path = max(scores, key=scores.get)
    path, best = crf.viterbi(emissions)
    assert tuple(path[0].tolist()) == best_path
    assert float(best[0]) == pytest.approx(scores[best_path], abs=1e-10)

    log_z = float(torch.logsumexp(values, 0))
    marginals = crf.last_frame_marginals(emissions)[0]
    for c in range(num_classes):
        brute = sum(math.exp(s - log_z) for p, s in scores.items() if p[-1] == c)
        assert float(marginals[c]) == pytest.approx(brute, abs=1e-10)


def test_negative_log_likelihood_is_log_z_minus_path_score_per_frame():
    crf = random_crf(3, 7)
    emissions = torch.randn(2, 4, 3, dtype=torch.float64)
    labels = torch.tensor([[0, 1, 1, 2], [2, 2, 0, 1]])
    expected = []
    for b in range(2):
        scores = all_path_scores(crf, emissions[b:b + 1])
        log_z = torch.logsumexp(torch.tensor(list(scores.values()), dtype=torch.float64), 0)
        expected.append(float(log_z) - scores[tuple(labels[b].tolist())])
    # Eq. 17 averages over frames: the sequence NLL divided by its 4 frames.
    assert float(crf.negative_log_likelihood(emissions, labels)) == pytest.approx(
        sum(expected) / 2 / 4, abs=1e-10)


def test_recognition_loss_scale_does_not_grow_with_the_window_length():
    """A CRF that knows nothing (zero emissions and weights) costs log C per frame at any tau.

    With the old per-sequence sum the loss was tau log C, so lambda = 0.4 of
    eq. 18 weighed recognition ~tau times more than Table IV means.
    """
    crf = LinearChainCRF(5)
    for frames in (2, 10, 50):
        emissions = torch.zeros(3, frames, 5, dtype=torch.float64)
        labels = torch.zeros(3, frames, dtype=torch.long)
        with torch.no_grad():
            loss = float(crf.negative_log_likelihood(emissions, labels))
        assert loss == pytest.approx(math.log(5), rel=1e-12)


def test_batched_viterbi_equals_per_sequence_viterbi():
    crf = random_crf(5, 11)
    emissions = torch.randn(6, 7, 5, dtype=torch.float64)
    batch_paths, _ = crf.viterbi(emissions)
    for b in range(6):
        single, _ = crf.viterbi(emissions[b:b + 1])
        assert torch.equal(single[0], batch_paths[b])


def test_wrong_emission_shape_is_refused():
    with pytest.raises(ValueError, match=r'\(B, T, 3\)'):
        LinearChainCRF(3).log_partition(torch.zeros(1, 4, 2))
