"""Eval-mode LSTMs in numpy: torch's LSTM outputs at a fraction of its per-step cost.

At batch 1 a 4-layer Bi-LSTM of hidden size 200 is 80 recurrent steps of a small
matrix-vector product and a handful of point-wise operations; torch's fixed cost per
call, not the arithmetic, decides its speed (5.5 ms for the paper's encoder on one
core here). This module runs the same recurrences as fewer, cheaper calls:

* both directions of a layer step together, as one batched product per time step, and
  the input projections of all time steps and both directions are one product per layer;
* the gates are reordered (i, f, o, g), so that g's ``tanh`` is one slice and one
  ``sigmoid`` call over the contiguous gates (torch's: twice as fast as numpy's here)
  covers i, f and o;
* every buffer is written in place (``out=``), and the first step skips the product
  with the zero initial state;
* the input projections run in torch's GEMM (with the bias as one ``addmm``) where that
  is MKL on an Intel CPU (:func:`input_projection_library`): at batch 1 their (10 x 400)
  by (400 x 1600) product took 138 us there against OpenBLAS's 442 us, while the
  recurrent steps, (1 x 200) by (200 x 800), are as fast or faster in numpy. Elsewhere
  (OpenBLAS was ~25 % faster than torch's GEMM on an AMD Zen 1) numpy does them all.

The outputs equal torch's to float32 rounding (test/unit/test_numpy_lstm.py): the sums are
reassociated and numpy's tanh is not torch's, which moves the last bits only.
"""
from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import torch
from torch import nn

LIBRARIES = ('numpy', 'torch')


@functools.cache
def input_projection_library() -> str:
    """'torch' where torch's GEMM is MKL and the CPU an Intel one, else 'numpy'.

    A fixed rule, not a timing: the same machine always takes the same path, so a node
    and an offline replay of its input compute the same bits.
    """
    cpuinfo = Path('/proc/cpuinfo')
    vendor = ''
    if cpuinfo.is_file():
        for line in cpuinfo.read_text().splitlines():
            if line.startswith('vendor_id'):
                vendor = line.split(':', 1)[1].strip()
                break
    return 'torch' if vendor == 'GenuineIntel' and torch.backends.mkl.is_available() \
        else 'numpy'


def cell_weights(weight_ih: torch.Tensor, weight_hh: torch.Tensor, bias_ih: torch.Tensor,
                 bias_hh: torch.Tensor) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One LSTM cell's (W_ih^T, W_hh^T, b) with the gates in the order (i, f, o, g).

    torch keeps the gates as (i, f, g, o) rows; the columns returned here feed
    :class:`CellBuffers`.
    """
    hidden = weight_hh.shape[1]
    order = torch.cat((torch.arange(2 * hidden), torch.arange(3 * hidden, 4 * hidden),
                       torch.arange(2 * hidden, 3 * hidden)))

    def prepared(rows: torch.Tensor) -> np.ndarray:
        return rows.detach()[order].float().t().numpy().copy()

    bias = (bias_ih.detach() + bias_hh.detach())[order]
    return prepared(weight_ih), prepared(weight_hh), bias.float().numpy().copy()


class CellBuffers:
    """Preallocated state of one LSTM step for a (..., 4H) gate layout, with its views.

    The views of the gates (i, f, o and g, laid out by :func:`cell_weights`) are taken
    once: slicing on every step costs as much as the arithmetic at batch 1.
    """

    def __init__(self, shape: tuple[int, ...], hidden: int) -> None:
        self.gates = np.empty((*shape, 4 * hidden), np.float32)
        self.gates_tensor = torch.from_numpy(self.gates)
        self.i, self.f, self.o, self.g = (self.gates[..., k * hidden:(k + 1) * hidden]
                                          for k in range(4))
        self.cell = np.zeros((*shape, hidden), np.float32)
        self.scratch = np.empty((*shape, hidden), np.float32)

    def update(self, hidden_out: np.ndarray) -> None:
        """One step from the pre-activations in ``gates`` (overwritten), in place.

        ``cell`` becomes c' = f c + i g and ``hidden_out`` receives h' = o tanh(c').
        """
        scratch, cell = self.scratch, self.cell
        np.tanh(self.g, out=scratch)
        torch.sigmoid(self.gates_tensor, out=self.gates_tensor)  # g's slot is not read again
        np.multiply(cell, self.f, out=cell)
        np.multiply(self.i, scratch, out=scratch)
        np.add(cell, scratch, out=cell)
        np.tanh(cell, out=scratch)
        np.multiply(self.o, scratch, out=hidden_out)


class NumpyLSTM:
    """A multi-layer, optionally bidirectional ``nn.LSTM`` (zero initial state) in numpy.

    It always takes time-major input, whatever the module's ``batch_first`` (which
    changes only the module's interface, not its weights).
    """

    def __init__(self, lstm: nn.LSTM, library: str | None = None) -> None:
        if lstm.proj_size or not lstm.bias:
            raise ValueError('NumpyLSTM mirrors LSTMs with biases and no projection')
        #: Whose GEMM runs the input projections (None: :func:`input_projection_library`).
        self.library = library or input_projection_library()
        if self.library not in LIBRARIES:
            raise ValueError(f'library must be one of {LIBRARIES} (got {self.library!r})')
        self.hidden = lstm.hidden_size
        self.directions = 2 if lstm.bidirectional else 1
        suffixes = ('', '_reverse')[:self.directions]
        #: Per layer: input weights of all directions side by side (F_in, D 4H), their
        #: biases (D 4H) and the recurrent weights stacked per direction (D, H, 4H).
        self.layers = []
        for layer in range(lstm.num_layers):
            cells = [cell_weights(*(getattr(lstm, f'{name}_l{layer}{suffix}')
                                    for name in ('weight_ih', 'weight_hh', 'bias_ih', 'bias_hh')))
                     for suffix in suffixes]
            self.layers.append((np.concatenate([w for w, _, _ in cells], axis=1),
                                np.concatenate([b for _, _, b in cells]),
                                np.stack([w for _, w, _ in cells])))

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """x (T, B, F) float32 -> the last layer's outputs (T, B, D H), time-major.

        Direction d's features are ``[..., d H:(d + 1) H]``, as torch concatenates them.
        """
        for index in range(len(self.layers)):
            x = self._layer(x, index)
        return x

    def _input_projection(self, x: np.ndarray, index: int) -> np.ndarray:
        """Layer ``index``'s input projection of all steps and directions, bias included.

        x (T B, F_in) -> (T B, D 4H) float32. The product a reduced-precision LSTM
        (:mod:`ngc_ros.model.precision`) replaces.
        """
        input_weight, bias, _ = self.layers[index]
        if self.library == 'torch':  # shares the arrays' memory: no copies
            return torch.addmm(torch.from_numpy(bias), torch.from_numpy(x),
                               torch.from_numpy(input_weight)).numpy()
        projected = x @ input_weight
        projected += bias
        return projected

    def _recurrent_product(self, h: np.ndarray, index: int, out: np.ndarray) -> None:
        """out (D, B, 4H) = h (D, B, H) times layer ``index``'s recurrent weights, per direction."""
        np.matmul(h, self.layers[index][2], out=out)

    def _layer(self, x: np.ndarray, index: int) -> np.ndarray:
        t, b, _ = x.shape
        d, h = self.directions, self.hidden
        projected = self._input_projection(x.reshape(t * b, -1), index).reshape(t, b, d, 4 * h)
        # Step s of direction d reads time s (forward) or t - 1 - s (backward).
        steps = np.empty((t, d, b, 4 * h), np.float32)
        steps[:, 0] = projected[:, :, 0]
        if d == 2:
            steps[:, 1] = projected[::-1, :, 1]
        outputs = np.empty((t, d, b, h), np.float32)
        cell = CellBuffers((d, b), h)
        gates = cell.gates
        for s in range(t):
            if s:
                self._recurrent_product(outputs[s - 1], index, gates)
                np.add(gates, steps[s], out=gates)
            else:
                np.copyto(gates, steps[0])
            cell.update(outputs[s])
        if d == 1:
            return outputs[:, 0]
        return np.concatenate((outputs[:, 0], outputs[::-1, 1]), axis=-1)
