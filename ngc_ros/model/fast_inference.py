"""Fused eval-mode inference for NGCNet: the plain forward's outputs from far fewer calls.

At batch 1 on a CPU the plain forward spends about half its time outside the Bi-LSTM,
almost all of it in the fixed cost of some 250 small torch calls (graph convolutions,
batch norms, 1x1 convolutions, the decoder's per-step bookkeeping, the CRF's per-frame
loops). Everything that is affine in eval mode folds, once per model, into a few dense
matrices, and the rest runs as fewer, larger calls:

* input embedding and encoder graph convolution: one ``(N3, N3)`` product;
* each Res-GCN block (graph convolution, then batch norm with its running statistics)
  is one dense matrix (``kron(A^T, W)`` scaled per feature). The first blocks of the
  value, query and key GCNs read the LSTM output directly (the direction average H and
  the per-joint layout of O are row operations), so they share one product; the second
  blocks are one block-diagonal product;
* the query and key temporal convolutions run as one batched product;
* the action decoder's temporal semantics map does not depend on the input: a constant;
  its convolutions run as im2col products;
* the encoder's LSTM and the motion decoder's cell run in numpy
  (:mod:`ngc_ros.model.numpy_lstm`: both directions per step, one product per step);
  the decoder's input [u, Delta P] splits into the part that changes per step (u, read
  together with h as one product) and Delta P's constant contribution, taken once; the
  poses are summed from all displacements at once; the teacher-forcing branch is left out.

The ablations (unidirectional LSTM, no non-local attention, no velocity residual) fold
the same way. The CRF (:class:`CRFDecoder`) decodes the Viterbi path and the newest
frame's marginals in one numpy pass. The outputs equal the plain path's to float32
rounding, the Viterbi paths exactly (test/unit/test_fast_inference.py). The folded matrices
are a snapshot of the weights: build the fused model after training, not before.
"""
from __future__ import annotations

import numpy as np
import torch
from torch import nn
from torch.nn import functional

from ngc_ros.model.config import NGCConfig
from ngc_ros.model.crf import LinearChainCRF
from ngc_ros.model.graph import GCNBlock, GraphConv, ResGCN
from ngc_ros.model.motion_decoder import GATE_EPS, GATE_GAIN
from ngc_ros.model.ngc import NGCNet
from ngc_ros.model.numpy_lstm import CellBuffers, NumpyLSTM, cell_weights
from ngc_ros.model.temporal import TemporalConv


def graph_conv_matrix(conv: GraphConv) -> tuple[torch.Tensor, torch.Tensor]:
    """The GCN layer A X W + b as one product on flattened nodes: (N F_in, N F_out), (N F_out,).

    out[n, f] = sum_(m, j) A[n, m] x[m, j] W[j, f], so the matrix is kron(A^T, W).
    """
    nodes = conv.adjacency.shape[0]
    return torch.kron(conv.adjacency.t().contiguous(), conv.weight), conv.bias.repeat(nodes)


def gcn_block_matrix(block: GCNBlock) -> tuple[torch.Tensor, torch.Tensor]:
    """A GCN block with its eval-mode batch norm folded in (the ReLU stays outside)."""
    weight, bias = graph_conv_matrix(block.gcn)
    norm = block.norm
    scale = norm.weight / torch.sqrt(norm.running_var + norm.eps)
    return weight * scale, (bias - norm.running_mean) * scale + norm.bias


def conv1d_matrix(conv: nn.Conv1d) -> tuple[torch.Tensor, torch.Tensor]:
    """A Conv1d as an im2col product: weight (C_in k, C_out) in unfold's (C_in, k) order, bias."""
    return conv.weight.permute(1, 2, 0).reshape(-1, conv.out_channels), conv.bias


def conv_relu_pool_layers(layers: nn.Sequential) -> list[tuple]:
    """(im2col weight, bias, kernel, padding, pool) per Conv1d, ReLU, MaxPool1d triple."""
    modules = list(layers)
    kinds = [type(m) for m in modules]
    if kinds != [nn.Conv1d, nn.ReLU, nn.MaxPool1d] * (len(modules) // 3):
        raise ValueError(f'expected Conv1d, ReLU, MaxPool1d triples, got {kinds}')
    return [(*conv1d_matrix(conv), conv.kernel_size[0], conv.padding[0], pool)
            for conv, pool in zip(modules[0::3], modules[2::3], strict=True)]


def _res_gcn_matrices(gcn: ResGCN) -> tuple[tuple[torch.Tensor, torch.Tensor], ...]:
    return gcn_block_matrix(gcn.first), gcn_block_matrix(gcn.second)


def _stacked_temporal_convs(convs: tuple[TemporalConv, ...]) -> tuple[torch.Tensor, ...]:
    """(expand W, expand b, contract W, contract b), each stacked over ``convs`` for bmm."""
    return (torch.stack([c.expand.weight[..., 0] for c in convs]),
            torch.stack([c.expand.bias[:, None] for c in convs]),
            torch.stack([c.contract.weight[..., 0] for c in convs]),
            torch.stack([c.contract.bias[:, None] for c in convs]))


#: Largest difference from the plain forward accepted at construction, relative to the
#: outputs' magnitude (float32 rounding after reassociation is ~1e-6).
CHECK_TOLERANCE = 1e-4


class FusedNGC:
    """Eval-mode NGCNet forward: normalised windows (B, tau, N, 3) -> (future, emissions)."""

    @torch.no_grad()
    def __init__(self, model: NGCNet) -> None:
        if model.training:
            raise ValueError('FusedNGC folds batch norm running statistics: call model.eval()')
        c = model.config
        self.config = c
        encoder, nonlocal_gcn = model.encoder, model.nonlocal_gcn
        # Encoder: embedding then the graph convolution, both affine.
        gcn_weight, gcn_bias = graph_conv_matrix(encoder.gcn)
        self.embed_weight = encoder.embedding.weight.t() @ gcn_weight
        self.embed_bias = encoder.embedding.bias @ gcn_weight + gcn_bias
        self.lstm = NumpyLSTM(encoder.lstm)
        # Non-local GCN: the value (then query and key) first blocks read the LSTM output
        # as it lies; H is the mean of the directions, O's per-joint view a row permutation.
        value = _res_gcn_matrices(nonlocal_gcn.value_gcn)
        blocks = [(value[0][0][self._joint_layout_rows(c)], value[0][1])]
        seconds = [value[1]]
        self.value_features = value[1][0].shape[1]
        self.tc = None
        if c.nonlocal_attention:
            from_h = torch.cat([torch.eye(c.encoder_hidden)] * c.directions) / c.directions
            for gcn in (nonlocal_gcn.query_gcn, nonlocal_gcn.key_gcn):
                first, second = _res_gcn_matrices(gcn)
                blocks.append((from_h @ first[0], first[1]))
                seconds.append(second)
            self.tc = _stacked_temporal_convs((nonlocal_gcn.query_tc, nonlocal_gcn.key_tc))
        self.first_weight = torch.cat([w for w, _ in blocks], dim=1)
        self.first_bias = torch.cat([b for _, b in blocks])
        self.second_weight = torch.block_diag(*[w for w, _ in seconds])
        self.second_bias = torch.cat([b for _, b in seconds])
        self.attention_scale = nonlocal_gcn.scale
        # Motion decoder: the cell reads [u, h] as one product, Delta P's share of the
        # gates is added once per roll-out; the poses are summed at the end.
        decoder = model.motion_decoder
        cell, out = decoder.cell, decoder.output
        self.context = (decoder.context.weight.t(), decoder.context.bias)
        self.decoder_hidden = decoder.hidden
        self.displacement_scale = decoder.scale
        self.velocity_residual = decoder.velocity_residual
        self.skip = None if decoder.skip is None else decoder.skip.detach().numpy().copy()
        self.acceleration = decoder.acceleration
        self.gate = (None if decoder.gate is None else
                     (decoder.gate.detach().numpy().copy(),
                      decoder.gate_bias.detach().numpy().copy()))
        input_weight, recurrent, self.cell_bias = cell_weights(
            cell.weight_ih, cell.weight_hh, cell.bias_ih, cell.bias_hh)
        n3 = c.pose_size
        self.step_weight = np.concatenate((input_weight[:n3], recurrent))
        self.delta_p_weight = np.ascontiguousarray(input_weight[n3:])
        self.readout = (out.weight.detach().t().numpy().copy(), out.bias.detach().numpy().copy())
        # Action decoder: the temporal semantics map is a constant; convolutions as im2col.
        action = model.action_decoder
        self.semantics = action.semantics(1)
        self.action_layers = conv_relu_pool_layers(action.convs)
        self.classifier = action.classifier
        self.crf = CRFDecoder(action.crf)
        self._check_against(model)

    def _check_against(self, model: NGCNet) -> None:
        """Compare with the plain forward on a random window; raise ValueError if they differ.

        Guards against a model change that this module does not mirror (cost: one
        forward pass at construction).
        """
        c = self.config
        observed = torch.randn(2, c.tau, c.num_joints, 3,
                               generator=torch.Generator().manual_seed(0))
        with torch.inference_mode():
            plain = model(observed)
            fused = self(observed)
        for name, got, want in zip(('future', 'emissions'), fused,
                                   (plain.future, plain.emissions), strict=True):
            error = float((got - want).abs().max())
            if not error <= CHECK_TOLERANCE * max(1.0, float(want.abs().max())):
                raise ValueError(f'fused inference differs from the plain forward in {name} '
                                 f'by {error:.3g}: fast_inference does not mirror this model')

    @staticmethod
    def _joint_layout_rows(c: NGCConfig) -> torch.Tensor:
        """For each LSTM output feature, the row of the per-joint O view (n, direction, d)."""
        d_h, n = c.hidden_per_joint, c.num_joints
        joint = torch.arange(n)[:, None]
        feature = torch.arange(c.directions * d_h)[None, :]
        direction = feature // d_h
        lstm_index = direction * n * d_h + joint * d_h + feature % d_h
        return torch.argsort(lstm_index.reshape(-1))

    @torch.inference_mode()
    def __call__(self, observed: torch.Tensor, recognise: bool = True
                 ) -> tuple[torch.Tensor, torch.Tensor | None]:
        """future (B, H, N, 3) and emissions (B, tau, C) (None unless ``recognise``)."""
        c = self.config
        b, t = observed.shape[:2]
        g = torch.relu(torch.addmm(self.embed_bias, observed.reshape(b * t, -1),
                                   self.embed_weight))
        o = self.lstm(g.numpy().reshape(b, t, -1).transpose(1, 0, 2))
        o = torch.from_numpy(np.ascontiguousarray(o.transpose(1, 0, 2)))
        p = self._attention_map(o.reshape(b * t, -1), b, t)
        future = self._motion(p, observed)
        if not recognise:
            return future, None
        augmented = (p + self.semantics).view(b, t, c.num_joints, 3).permute(0, 3, 1, 2)
        pooled = torch.max_pool2d(augmented, 3, stride=1, padding=1)
        features = self._temporal_features(pooled.permute(0, 2, 3, 1).reshape(b, t, -1))
        return future, self.classifier(features)

    def _temporal_features(self, x: torch.Tensor) -> torch.Tensor:
        """The action decoder's convolution stack on (B, T, F) frames, as im2col products."""
        for weight, bias, kernel, padding, pool in self.action_layers:
            b, _, f = x.shape
            columns = functional.pad(x, (0, 0, padding, padding)).unfold(1, kernel, 1)
            y = torch.relu(torch.addmm(bias, columns.reshape(-1, f * kernel), weight))
            x = pool(y.view(b, columns.shape[1], -1).transpose(1, 2)).transpose(1, 2)
        return x

    def _attention_map(self, o: torch.Tensor, b: int, t: int) -> torch.Tensor:
        """P (B, tau, N 3) from the LSTM output O (B tau, directions N D_h)."""
        first = torch.relu(torch.addmm(self.first_bias, o, self.first_weight))
        second = torch.relu(torch.addmm(self.second_bias, first, self.second_weight)).view(b, t, -1)
        v = second[..., :self.value_features]
        if self.tc is None:  # the "without NGC" ablation: P = f_RG(O)
            return v
        f = (second.shape[-1] - self.value_features) // 2
        qk = second[..., self.value_features:].reshape(b, t, 2, f).permute(2, 1, 0, 3)
        expand_w, expand_b, contract_w, contract_b = self.tc
        qk = torch.relu(torch.baddbmm(expand_b, expand_w, qk.reshape(2, t, b * f)))
        qk = torch.relu(torch.baddbmm(contract_b, contract_w, qk)).view(2, t, b, f)
        q, k = qk[0].transpose(0, 1), qk[1].permute(1, 2, 0)
        attention = torch.softmax(torch.bmm(q, k) * self.attention_scale, dim=-1)
        return torch.bmm(attention, v)

    def _motion(self, p: torch.Tensor, observed: torch.Tensor) -> torch.Tensor:
        """The decoder roll-out without teacher forcing: (B, H, N, 3).

        The loop carries u = displacement / s, the cell's input; each step adds FC(h) to
        it (the velocity residual) or replaces it, and the poses are summed at the end.
        """
        b, _, n, _ = observed.shape
        n3 = n * 3
        state = torch.tanh(torch.addmm(self.context[1], p.reshape(b, -1), self.context[0]))
        p, observed, state = p.numpy(), observed.numpy().reshape(b, -1, n3), state.numpy()
        cell = CellBuffers((b,), self.decoder_hidden)
        cell.cell[:] = state[:, self.decoder_hidden:]
        constant = (p[:, -1] - p[:, -2]) @ self.delta_p_weight
        constant += self.cell_bias
        last = observed[:, -1]
        inputs = np.empty((b, n3 + self.decoder_hidden), np.float32)  # [u, h]
        u, h = inputs[:, :n3], inputs[:, n3:]
        np.subtract(last, observed[:, -2], out=u)
        u /= self.displacement_scale
        h[:] = state[:, :self.decoder_hidden]
        horizon = self.config.horizon
        steps = np.empty((horizon + 1, b, n3), np.float32)
        readout_weight, readout_bias = self.readout
        for k in range(1, horizon + 1):
            np.matmul(inputs, self.step_weight, out=cell.gates)
            np.add(cell.gates, constant, out=cell.gates)
            cell.update(h)
            np.matmul(h, readout_weight, out=steps[k])
            np.add(steps[k], readout_bias, out=steps[k])
            if self.velocity_residual:
                np.add(steps[k], u, out=steps[k])
            u[:] = steps[k]
        steps[1:] *= self.displacement_scale
        steps[0] = last
        poses = np.cumsum(steps, axis=0)[1:]
        if self.gate is not None:
            poses = self._gated(poses, observed)
        elif self.skip is not None:
            poses += self._linear(observed)
        return torch.from_numpy(np.ascontiguousarray(poses.transpose(1, 0, 2))).view(
            b, horizon, n, 3)

    def _gated(self, poses: np.ndarray, observed: np.ndarray) -> np.ndarray:
        """The mixture of :func:`motion_decoder.gated_baselines` on (H, B, F) poses."""
        gate, bias = self.gate
        first = np.diff(observed, axis=1) / np.float32(self.displacement_scale)
        second = np.diff(first, axis=1)
        stats = np.log(np.stack((np.square(first).mean(axis=(1, 2)),
                                 np.square(second).mean(axis=(1, 2))), axis=-1) + GATE_EPS)
        logits = GATE_GAIN * (np.einsum('kef,bf->kbe', gate, stats) + bias[:, None])
        logits -= logits.max(axis=-1, keepdims=True)
        weights = np.exp(logits)
        weights /= weights.sum(axis=-1, keepdims=True)
        last = observed[:, -1]
        steps = np.arange(1, len(poses) + 1, dtype=np.float32)[:, None, None]
        constant_velocity = last + steps * (last - observed[:, -2])
        held = observed.mean(axis=1)
        mixed = (weights[..., 0:1] * poses + weights[..., 1:2] * held
                 + weights[..., 2:3] * constant_velocity)
        if self.skip is not None:
            mixed += weights[..., 3:4] * (last + self._linear(observed))
        if self.acceleration:
            accel = last - 2 * observed[:, -2] + observed[:, -3]
            mixed += weights[..., -1:] * (constant_velocity + steps * (steps + 1) / 2 * accel)
        return mixed.astype(np.float32, copy=False)

    def _linear(self, observed: np.ndarray) -> np.ndarray:
        """sum_t W[k, t] (x_t - x_tau) of (B, tau, F) windows: (H, B, F)."""
        return np.einsum('kt,btf->kbf', self.skip, observed - observed[:, -1:])


class CRFDecoder:
    """Viterbi path and newest-frame marginals of a LinearChainCRF in one numpy pass.

    The Viterbi recursion repeats the torch CRF's float32 sums and first-index argmax,
    so the paths are the same, ties included; the forward recursion runs in float64
    (log space), so the marginals are the exact ones to float64 rounding.
    """

    def __init__(self, crf: LinearChainCRF) -> None:
        self.transitions = crf.transitions.detach().numpy().copy()
        self.start = crf.start.detach().numpy().copy()
        self._transitions64 = self.transitions.astype(np.float64)
        self._start64 = self.start.astype(np.float64)

    def decode(self, emissions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """emissions (B, T, C) float32 -> path (B, T) int64, marginals (B, C) float64."""
        b, t, _ = emissions.shape
        score = self.start + emissions[:, 0]
        alpha = self._start64 + emissions[:, 0]
        backpointers = []
        for i in range(1, t):
            candidates = score[:, :, None] + self.transitions
            backpointers.append(candidates.argmax(axis=1))
            score = candidates.max(axis=1) + emissions[:, i]
            alpha = np.logaddexp.reduce(alpha[:, :, None] + self._transitions64, axis=1) \
                + emissions[:, i]
        path = np.empty((b, t), np.int64)
        path[:, -1] = score.argmax(axis=-1)
        rows = np.arange(b)
        for i in range(t - 2, -1, -1):
            path[:, i] = backpointers[i][rows, path[:, i + 1]]
        weights = np.exp(alpha - alpha.max(axis=-1, keepdims=True))
        return path, weights / weights.sum(axis=-1, keepdims=True)
