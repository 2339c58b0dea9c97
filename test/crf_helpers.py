"""CRF test helpers: a random linear-chain CRF and the score of every label path."""
import itertools

import torch

from ngc_ros.model.crf import LinearChainCRF


def random_crf(num_classes: int, seed: int) -> LinearChainCRF:
    torch.manual_seed(seed)
    crf = LinearChainCRF(num_classes).double()
    with torch.no_grad():
        crf.transitions.normal_()
        crf.start.normal_()
    return crf.requires_grad_(False)


def all_path_scores(crf: LinearChainCRF, emissions: torch.Tensor) -> dict[tuple, float]:
    """Score of every label path of the single sequence in ``emissions`` (1, T, C)."""
    t, c = emissions.shape[1:]
    start, trans, emit = (v.detach().tolist() for v in (crf.start, crf.transitions, emissions[0]))
    scores = {}
    for path in itertools.product(range(c), repeat=t):
        s = start[path[0]] + sum(emit[i][path[i]] for i in range(t))
        scores[path] = s + sum(trans[path[i - 1]][path[i]] for i in range(1, t))
    return scores
