"""The GCN layer and adjacency normalisation against their equations."""
import math

import torch

from ngc_ros.model.graph import GraphConv, normalized_adjacency


def test_normalized_adjacency_of_a_three_node_chain_by_hand():
    # 0 - 1 - 2 with self-loops: degrees 2, 3, 2.
    a = normalized_adjacency(3, [(1, 0), (2, 1)])
    s6 = 1 / math.sqrt(6)
    expected = torch.tensor([[1 / 2, s6, 0.0],
                             [s6, 1 / 3, s6],
                             [0.0, s6, 1 / 2]])
    assert torch.allclose(a, expected, atol=1e-7)


def test_fully_connected_adjacency_averages_all_nodes():
    a = normalized_adjacency(4, [], fully_connected=True)
    assert torch.allclose(a, torch.full((4, 4), 0.25))


def test_graph_conv_equals_a_hat_x_w_plus_b_on_three_nodes():
    adjacency = normalized_adjacency(3, [(1, 0), (2, 1)])
    layer = GraphConv(2, 2, adjacency)
    with torch.no_grad():
        layer.weight.copy_(torch.tensor([[1.0, 2.0], [0.0, -1.0]]))
        layer.bias.copy_(torch.tensor([0.5, 0.0]))
    x = torch.tensor([[1.0, 0.0], [0.0, 1.0], [2.0, 2.0]])
    # X W by hand: rows (1, 2), (0, -1), (2, 2).
    xw = torch.tensor([[1.0, 2.0], [0.0, -1.0], [2.0, 2.0]])
    s6 = 1 / math.sqrt(6)
    expected = torch.stack([
        0.5 * xw[0] + s6 * xw[1],
        s6 * xw[0] + xw[1] / 3 + s6 * xw[2],
        s6 * xw[1] + 0.5 * xw[2],
    ]) + torch.tensor([0.5, 0.0])
    assert torch.allclose(layer(x), expected, atol=1e-6)
    # Batched over leading axes too.
    assert torch.allclose(layer(x.expand(4, 5, 3, 2))[3, 2], expected, atol=1e-6)


def test_learnable_adjacency_is_a_parameter_and_fixed_is_not():
    adjacency = normalized_adjacency(3, [(1, 0)])
    learnable = GraphConv(2, 2, adjacency, learnable=True)
    fixed = GraphConv(2, 2, adjacency)
    assert 'adjacency' in dict(learnable.named_parameters())
    assert 'adjacency' not in dict(fixed.named_parameters())
    assert 'adjacency' in dict(fixed.named_buffers())
