"""The whole NGC network: shapes, gradients, teacher forcing, loss branches."""
import pytest
import torch
from model_helpers import chain_edges, small_config

from ngc_ros.model.config import NGCConfig
from ngc_ros.model.losses import LossConfig
from ngc_ros.model.motion_decoder import motion_statistics, teacher_forcing_probability
from ngc_ros.model.ngc import NGCNet


@pytest.mark.parametrize('num_joints', [17, 25, 32])
@pytest.mark.parametrize('tau', [10, 50])
@pytest.mark.parametrize('horizon', [10, 25])
def test_output_shapes(num_joints, tau, horizon):
    torch.manual_seed(0)
    config = NGCConfig(num_joints=num_joints, tau=tau, horizon=horizon, num_classes=7,
                       edges=chain_edges(num_joints))
    model = NGCNet(config).eval()
    with torch.no_grad():
        out = model(torch.randn(2, tau, num_joints, 3))
    assert out.future.shape == (2, horizon, num_joints, 3)
    assert out.emissions.shape == (2, tau, 7)
    assert out.attention.shape == (2, tau, tau)
    assert torch.allclose(out.attention.sum(-1), torch.ones(2, tau))
    assert torch.isfinite(out.future).all() and torch.isfinite(out.emissions).all()


def test_paper_dimensions_of_the_default_config():
    config = NGCConfig(num_joints=25, edges=chain_edges(25))
    model = NGCNet(config)
    lstm = model.encoder.lstm
    assert (lstm.num_layers, lstm.hidden_size, lstm.bidirectional) == (4, 200, True)
    nl = model.nonlocal_gcn
    assert nl.query_gcn.first.gcn.weight.shape == (8, 4)
    assert nl.query_gcn.second.gcn.weight.shape == (4, 3)
    assert nl.value_gcn.first.gcn.weight.shape == (16, 8)
    assert nl.value_gcn.second.gcn.weight.shape == (8, 3)
    assert (nl.query_tc.expand.in_channels, nl.query_tc.expand.out_channels) == (10, 64)
    assert nl.query_tc.expand.kernel_size == (1,)
    assert model.motion_decoder.cell.hidden_size == 200
    convs = [m for m in model.action_decoder.convs if isinstance(m, torch.nn.Conv1d)]
    assert [(c.in_channels, c.out_channels) for c in convs] == [(75, 200), (200, 400)]


@pytest.mark.parametrize('ablation', [{}, {'bidirectional': False},
                                      {'nonlocal_attention': False}])
def test_forward_backward_on_a_batch_of_16_reaches_every_parameter(ablation):
    torch.manual_seed(1)
    config = NGCConfig(num_joints=25, tau=10, horizon=10, num_classes=5,
                       edges=chain_edges(25), adjacency='learnable', **ablation)
    model = NGCNet(config).train()
    observed, future = torch.randn(16, 10, 25, 3), torch.randn(16, 10, 25, 3)
    labels = torch.randint(0, 5, (16, 10))
    terms = model.loss(observed, future, labels, LossConfig(), teacher_forcing=0.5)
    terms.total.backward()
    assert torch.isfinite(terms.total)
    missing = [n for n, p in model.named_parameters()
               if p.grad is None or not torch.any(p.grad != 0)]
    assert missing == []


@pytest.mark.parametrize('lam,dead_branch', [(1.0, 'action_decoder'), (0.0, 'motion_decoder')])
def test_lambda_zero_or_one_trains_only_one_branch(lam, dead_branch):
    torch.manual_seed(2)
    model = NGCNet(small_config()).train()
    terms = model.loss(torch.randn(4, 6, 5, 3), torch.randn(4, 4, 5, 3),
                       torch.randint(0, 3, (4, 6)), LossConfig(loss_lambda=lam))
    terms.total.backward()
    dead = [p.grad for n, p in model.named_parameters() if n.startswith(dead_branch)]
    assert dead and all(g is None for g in dead)
    live = 'motion_decoder' if dead_branch == 'action_decoder' else 'action_decoder'
    assert all(p.grad is not None for n, p in model.named_parameters() if n.startswith(live))
    assert (terms.recognition is None) == (lam == 1.0)
    assert (terms.prediction is None) == (lam == 0.0)


def test_combined_loss_is_the_lambda_weighted_sum():
    torch.manual_seed(3)
    model = NGCNet(small_config()).eval()
    args = (torch.randn(3, 6, 5, 3), torch.randn(3, 4, 5, 3), torch.randint(0, 3, (3, 6)))
    with torch.no_grad():
        terms = model.loss(*args, LossConfig(loss_lambda=0.4))
    assert float(terms.total) == pytest.approx(
        0.4 * float(terms.prediction) + 0.6 * float(terms.recognition), rel=1e-6)


def test_teacher_forcing_schedule_values():
    assert teacher_forcing_probability(0) == 1.0
    assert teacher_forcing_probability(1) == pytest.approx(0.995)
    assert teacher_forcing_probability(100) == pytest.approx(0.995 ** 100)
    assert teacher_forcing_probability(10, decay=0.5) == pytest.approx(2 ** -10)
    with pytest.raises(ValueError):
        teacher_forcing_probability(-1)


def test_teacher_forcing_feeds_ground_truth_and_inference_feeds_predictions():
    torch.manual_seed(4)
    model = NGCNet(small_config()).eval()
    observed = torch.randn(2, 6, 5, 3)
    future = torch.randn(2, 4, 5, 3)
    changed = future.clone()
    changed[:, 1] += 1.0   # ground truth of step 2 changes
    with torch.no_grad():
        forced = model(observed, future, teacher_forcing=1.0).future
        forced_changed = model(observed, changed, teacher_forcing=1.0).future
        free = model(observed, future, teacher_forcing=0.0).future
        free_changed = model(observed, changed, teacher_forcing=0.0).future
        plain = model(observed).future
    # Steps 1-2 never see truth[1]; step 3 is built on it under full teacher forcing.
    assert torch.equal(forced[:, :2], forced_changed[:, :2])
    assert not torch.allclose(forced[:, 2], forced_changed[:, 2])
    # Under forcing, step 3 = truth[1] + decoded displacement, so the shift carries over.
    assert torch.allclose(forced_changed[:, 2] - forced[:, 2], torch.full((2, 5, 3), 1.0),
                          atol=0.5)
    # Without forcing the ground truth is ignored entirely.
    assert torch.equal(free, free_changed) and torch.equal(free, plain)


def test_a_silent_decoder_holds_the_last_pose():
    """Eq. 14: the decoded displacement is the output layer's alone, so with that layer
    at zero (the trainer's zero-velocity start) every step repeats the last pose."""
    torch.manual_seed(5)
    model = NGCNet(small_config(displacement_scale=0.3)).eval()
    observed = torch.randn(1, 6, 5, 3)
    with torch.no_grad():
        model.motion_decoder.output.weight.zero_()
        model.motion_decoder.output.bias.zero_()
        future = model(observed).future
    expected = observed[:, -1:].expand(1, 4, 5, 3)
    assert torch.allclose(future, expected, atol=1e-5)


def test_the_linear_skip_adds_its_filter_of_the_window_and_starts_at_zero():
    """x_k = decoder_k + sum_t W[k, t] (x_t - x_tau), checked against a loop over k, t."""
    torch.manual_seed(6)
    model = NGCNet(small_config(linear_skip=True)).eval()
    observed = torch.randn(2, 6, 5, 3)
    skip = model.motion_decoder.skip
    with torch.no_grad():
        assert skip.shape == (4, 6) and not skip.any()   # untrained: the plain decoder
        model.motion_decoder.output.weight.zero_()
        model.motion_decoder.output.bias.zero_()
        skip.copy_(torch.randn(4, 6))
        future = model(observed).future
    last = observed[:, -1]
    for k in range(4):
        expected = last + sum(skip[k, t] * (observed[:, t] - last) for t in range(6))
        assert torch.allclose(future[:, k], expected, atol=1e-5)
    # Constant velocity is one setting of W: W[k, tau-2] = -(k+1).
    with torch.no_grad():
        skip.zero_()
        skip[:, -2] = -torch.arange(1.0, 5.0)
        future = model(observed).future
    velocity = observed[:, -1] - observed[:, -2]
    steps = torch.arange(1, 5, dtype=torch.float32).reshape(1, 4, 1, 1)
    assert torch.allclose(future, last[:, None] + steps * velocity[:, None], atol=1e-5)


def test_the_baseline_gate_mixes_decoder_mean_and_constant_velocity_by_the_window():
    """x_k = w0 decoder_k + w1 mean(X) + w2 (x_tau + k v), w = softmax(10 (G[k] f + b[k]))."""
    torch.manual_seed(7)
    plain = NGCNet(small_config(displacement_scale=0.5)).eval()
    model = NGCNet(small_config(baseline_gate=True, displacement_scale=0.5)).eval()
    model.load_state_dict(plain.state_dict(), strict=False)
    decoder = model.motion_decoder
    observed = torch.randn(3, 6, 5, 3)
    last, velocity = observed[:, -1], observed[:, -1] - observed[:, -2]
    with torch.no_grad():
        decoded = plain(observed).future
        # Untrained: the same weights (1/3) for every window.
        assert torch.allclose(model(observed).future,
                              (decoded + observed.mean(1, keepdim=True)
                               + last[:, None] + torch.arange(1.0, 5.0)[None, :, None, None]
                               * velocity[:, None]) / 3, atol=1e-5)
        decoder.gate.copy_(0.1 * torch.randn(4, 3, 2))
        decoder.gate_bias.copy_(0.1 * torch.randn(4, 3))
        future = model(observed).future
    first = (observed[:, 1:] - observed[:, :-1]) / 0.5
    second = first[:, 1:] - first[:, :-1]
    for b in range(3):
        f = torch.stack((torch.log((first[b] ** 2).mean()), torch.log((second[b] ** 2).mean())))
        for k in range(4):
            w = torch.softmax(10 * (decoder.gate[k] @ f + decoder.gate_bias[k]), dim=0)
            expected = (w[0] * decoded[b, k] + w[1] * observed[b].mean(0)
                        + w[2] * (last[b] + (k + 1) * velocity[b]))
            assert torch.allclose(future[b, k], expected, atol=1e-4)


def test_with_the_linear_skip_the_gate_mixes_in_the_filter_as_a_fourth_prediction():
    """x_k = w0 decoder_k + w1 mean + w2 cv_k + w3 (x_tau + sum_t W[k, t] (x_t - x_tau))."""
    torch.manual_seed(9)
    plain = NGCNet(small_config()).eval()
    model = NGCNet(small_config(baseline_gate=True, linear_skip=True)).eval()
    model.load_state_dict(plain.state_dict(), strict=False)
    decoder = model.motion_decoder
    assert decoder.gate.shape == (4, 4, 2)
    observed = torch.randn(2, 6, 5, 3)
    last, velocity = observed[:, -1], observed[:, -1] - observed[:, -2]
    with torch.no_grad():
        decoder.gate_bias.copy_(torch.tensor([0.0, -10.0, -10.0, 10.0]).expand(4, 4))
        decoder.skip.copy_(torch.randn(4, 6))
        future = model(observed).future   # the gate picks the filter alone
        decoded = plain(observed).future
        decoder.gate_bias.copy_(torch.tensor([10.0, -10.0, -10.0, -10.0]).expand(4, 4))
        decoder_only = model(observed).future
    for k in range(4):
        expected = last + sum(decoder.skip[k, t] * (observed[:, t] - last) for t in range(6))
        assert torch.allclose(future[:, k], expected, atol=1e-4)
    # The filter is not added to the decoder's own prediction when it is gated.
    assert torch.allclose(decoder_only, decoded, atol=1e-4)
    assert not torch.allclose(future, last[:, None] + velocity[:, None])


def test_the_acceleration_expert_is_the_last_prediction_of_the_mixture():
    """x_k = ... + w_last (x_tau + k v + k(k+1)/2 a), a = x_tau - 2 x_(tau-1) + x_(tau-2)."""
    torch.manual_seed(11)
    model = NGCNet(small_config(baseline_gate=True, linear_skip=True,
                                acceleration_expert=True)).eval()
    decoder = model.motion_decoder
    assert decoder.gate.shape == (4, 5, 2)
    observed = torch.randn(2, 6, 5, 3)
    last, previous, before = observed[:, -1], observed[:, -2], observed[:, -3]
    with torch.no_grad():
        decoder.gate.zero_()  # the bias alone picks the predictions
        decoder.gate_bias.copy_(torch.tensor([-10.0, -10.0, -10.0, -10.0, 10.0]).expand(4, 5))
        future = model(observed).future   # the gate picks constant acceleration alone
        decoder.gate_bias.copy_(torch.tensor([-10.0, -10.0, 10.0, -10.0, 10.0]).expand(4, 5))
        halfway = model(observed).future  # half constant velocity: half the acceleration
    for k in range(1, 5):
        velocity_part = last + k * (last - previous)
        accel_part = k * (k + 1) / 2 * (last - 2 * previous + before)
        assert torch.allclose(future[:, k - 1], velocity_part + accel_part, atol=1e-4)
        assert torch.allclose(halfway[:, k - 1], velocity_part + accel_part / 2, atol=1e-4)


def test_constant_acceleration_without_the_gate_is_refused():
    with pytest.raises(ValueError, match='acceleration_expert .* set baseline_gate too'):
        small_config(acceleration_expert=True)


def test_the_gate_statistics_tell_a_still_noisy_pose_from_smooth_motion():
    """White noise: mean d2x^2 / mean dx^2 = 3; smooth motion: far below 1."""
    generator = torch.Generator().manual_seed(8)
    still = torch.randn(1, 2000, 5, 3, generator=generator) * 0.01
    t = torch.linspace(0, 1, 2000)[None, :, None, None]
    moving = torch.sin(6 * t) * torch.ones(1, 2000, 5, 3)
    noise_ratio = motion_statistics(still)[0, 1] - motion_statistics(still)[0, 0]
    motion_ratio = motion_statistics(moving)[0, 1] - motion_statistics(moving)[0, 0]
    assert abs(float(noise_ratio.exp()) - 3.0) < 0.2
    assert float(motion_ratio.exp()) < 0.01
    with pytest.raises(ValueError, match='baseline_gate needs tau >= 3'):
        small_config(baseline_gate=True, tau=2)


def test_bad_input_shape_and_bad_config_are_refused():
    model = NGCNet(small_config())
    with pytest.raises(ValueError, match=r'\(B, 6, 5, 3\)'):
        model(torch.zeros(1, 7, 5, 3))
    with pytest.raises(ValueError, match='adjacency'):
        small_config(adjacency='bogus')
    with pytest.raises(ValueError, match='edge'):
        small_config(edges=((9, 0),))


def test_the_ablations_remove_what_table_v_removes():
    unidirectional = NGCNet(small_config(bidirectional=False))
    assert not unidirectional.encoder.lstm.bidirectional
    assert unidirectional.nonlocal_gcn.value_gcn.first.gcn.weight.shape[0] == 8
    plain = NGCNet(small_config(nonlocal_attention=False)).eval()
    assert not hasattr(plain.nonlocal_gcn, 'query_gcn')
    with torch.no_grad():
        out = plain(torch.randn(2, 6, 5, 3))
    assert torch.equal(out.attention, torch.eye(6).expand(2, 6, 6))


@pytest.mark.parametrize('adjacency, trained', [('skeleton', False), ('full', True),
                                                ('learnable', True)])
def test_the_full_graph_is_a_dense_trainable_matrix(adjacency, trained):
    torch.manual_seed(0)
    model = NGCNet(small_config(adjacency=adjacency)).train()
    graphs = [m.adjacency for m in model.modules() if hasattr(m, 'adjacency')]
    assert graphs and all(isinstance(a, torch.nn.Parameter) == trained for a in graphs)
    if adjacency == 'full':
        assert torch.allclose(graphs[0], torch.full((5, 5), 0.2))   # starts as the mean
    terms = model.loss(torch.randn(4, 6, 5, 3), torch.randn(4, 4, 5, 3),
                       torch.randint(0, 3, (4, 6)), LossConfig())
    terms.total.backward()
    if trained:
        assert all(a.grad is not None and float(a.grad.abs().sum()) > 0 for a in graphs)
