"""The CRF decoding inside the ONNX graph against brute-force enumeration of every label
path of the graph's own emissions."""
import copy
import math

import numpy as np
import pytest
import torch
from crf_helpers import all_path_scores
from model_helpers import make_meta, small_config

from ngc_ros.model.ngc import NGCNet
from ngc_ros.model.runner import ModelRunner


def graph_runner(num_classes: int, tau: int, seed: int) -> ModelRunner:
    """An ONNX runner of a small random model whose CRF potentials are random too."""
    torch.manual_seed(seed)
    config = small_config(num_classes=num_classes, tau=tau)
    model = NGCNet(config).eval()
    crf = model.action_decoder.crf
    with torch.no_grad():
        crf.transitions.normal_()
        crf.start.normal_()
        model.action_decoder.classifier.weight.mul_(20.0)   # emissions of a few units
    return ModelRunner(model, make_meta(config), 'onnx', threads=1)


@pytest.mark.parametrize('num_classes,tau,seed', [(2, 2, 0), (3, 4, 1), (4, 5, 2), (3, 6, 3)])
def test_path_and_newest_marginals_match_enumeration(num_classes, tau, seed):
    """Per window of a batch: the graph's Viterbi path is the best-scoring path of its
    emissions and its marginals the enumerated ones (float32 sums: 1e-5)."""
    runner = graph_runner(num_classes, tau, seed)
    crf = copy.deepcopy(runner.model.action_decoder.crf).double()
    windows = np.random.default_rng(seed).normal(scale=0.3, size=(3, tau, 5, 3))
    out = runner.network(windows.astype(np.float32))
    assert out.label_path.shape == (3, tau) and out.scores.shape == (3, num_classes)
    assert np.ptp(out.emissions) > 1.0                 # not a trivially flat problem
    for b in range(3):
        scores = all_path_scores(crf, torch.from_numpy(out.emissions[b:b + 1]).double())
        assert tuple(out.label_path[b].tolist()) == max(scores, key=scores.get)
        log_z = math.log(sum(math.exp(s) for s in scores.values()))
        brute = [sum(math.exp(s - log_z) for p, s in scores.items() if p[-1] == c)
                 for c in range(num_classes)]
        np.testing.assert_allclose(out.scores[b], brute, rtol=0, atol=1e-5)
    ours = runner.infer(windows)
    theirs = ModelRunner(runner.model, runner.meta, 'torch').infer(windows)
    np.testing.assert_array_equal(ours.label_path, theirs.label_path)
    np.testing.assert_allclose(ours.scores, theirs.scores, rtol=0, atol=1e-5)


def test_a_forbidden_transition_is_never_taken_and_huge_emissions_stay_finite():
    """Class 1 seen with a score of ~900 at every frame, but nothing may move into it: the
    path never enters it after the first frame, and the marginals stay finite (the
    graph's log-sum-exp subtracts its maximum)."""
    torch.manual_seed(9)
    config = small_config(num_classes=3)
    model = NGCNet(config).eval()
    with torch.no_grad():
        model.action_decoder.crf.transitions[:, 1] = -1e4
        model.action_decoder.classifier.bias[1] = 900.0
    runner = ModelRunner(model, make_meta(config), 'onnx', threads=1)
    out = runner.network(np.zeros((2, config.tau, 5, 3), np.float32))
    assert out.emissions[:, :, 1].min() > 800
    assert 1 not in out.label_path[:, 1:].ravel().tolist()
    assert np.isfinite(out.scores).all()
    np.testing.assert_allclose(out.scores.sum(axis=1), 1.0, rtol=0, atol=1e-5)
    assert out.scores[:, 1].max() < 1e-6
