"""Optional reduced-precision inference: the fused path with a bfloat16 or int8 Bi-LSTM.

``precision`` is one of :data:`PRECISIONS`:

* ``float32`` (the default): the fused path as it is, the same object, bit for bit;
* ``bfloat16``: the encoder's Bi-LSTM (79 % of the network's FLOPs, 12.8 of its 17 MB
  of float32 weights) keeps its weights rounded to bfloat16. Its products run on
  bfloat16 operands through torch (oneDNN: AMX or AVX512-BF16), which accumulates in
  float32 and rounds the result to bfloat16, wherever a product has at least
  :data:`MIN_ROWS` rows: the input projections always (tau x batch rows), the
  recurrent steps from batch 8 on. Smaller recurrent steps (batch 1 to 7: one row per
  direction, where oneDNN's fixed cost per call is 3x numpy's whole product) multiply
  the float32 hidden state by the rounded weights in numpy. Needs a CPU with
  AVX512-BF16 or AMX-BF16;
* ``int8``: dynamic quantisation, as ``torch.ao.quantization.quantize_dynamic`` does it
  to an LSTM: weights int8 per output channel (symmetric), activations quantised per
  call (fbgemm's ``linear_dynamic``: one scale per product, 8 bits on CPUs with VNNI,
  7 without, as quantize_dynamic does), products in int32,
  float32 out. The same row rule: the recurrent steps below batch 8 multiply float32
  states by the dequantised int8 weights in numpy. Needs a CPU with AVX2 (fbgemm).

Everything else (graph convolutions, non-local block, both decoders, the CRF) stays
float32, as do the LSTM's gates, cell state and biases. A CPU without the feature is
refused with one line naming it (:func:`check_precision`; ``flags`` stands in for
/proc/cpuinfo in tests).
"""
from __future__ import annotations

import copy
import warnings
from pathlib import Path

import numpy as np
import torch
from torch.nn import functional

from ngc_ros.model.fast_inference import FusedNGC
from ngc_ros.model.numpy_lstm import NumpyLSTM
from ngc_ros.model.precision_names import PRECISIONS

#: Rows from which a product runs in the reduced-precision kernel (below: numpy float32
#: on the rounded or dequantised weights).
MIN_ROWS = 8
#: CPUs whose int8 dot products accumulate straight into int32 (no 16-bit saturation
#: of AVX2's u8 x s8 pair sums): activations get all 8 bits there, 7 elsewhere (as
#: quantize_dynamic's Linear does on fbgemm).
VNNI_FLAGS = ('avx512_vnni', 'avx_vnni')
#: Per precision: the /proc/cpuinfo flags of which one suffices, and their names.
REQUIRED_FLAGS = {
    'bfloat16': (('avx512_bf16', 'amx_bf16'), 'AVX512-BF16 or AMX-BF16'),
    'int8': (('avx2',), 'AVX2 (for fbgemm\'s int8 kernels)'),
}


class PrecisionUnsupported(ValueError):
    """This precision is unknown or needs a CPU feature that this CPU lacks."""


def cpu_flags(cpuinfo: Path = Path('/proc/cpuinfo')) -> frozenset[str]:
    """The CPU's feature flags (empty where /proc/cpuinfo has none)."""
    if not cpuinfo.is_file():
        return frozenset()
    for line in cpuinfo.read_text().splitlines():
        if line.startswith('flags'):
            return frozenset(line.split(':', 1)[1].split())
    return frozenset()


def check_precision(precision: str, flags: frozenset[str] | None = None) -> None:
    """Raise PrecisionUnsupported (one line) unless ``precision`` can run on this CPU.

    ``flags``: the CPU's feature flags (default: this CPU's, from /proc/cpuinfo).
    """
    if precision not in PRECISIONS:
        raise PrecisionUnsupported(f'precision must be one of {", ".join(PRECISIONS)} '
                                   f'(got {precision!r})')
    if precision not in REQUIRED_FLAGS:
        return
    needed, name = REQUIRED_FLAGS[precision]
    flags = cpu_flags() if flags is None else flags
    if not flags & set(needed):
        raise PrecisionUnsupported(
            f'precision {precision} needs a CPU with {name}: this CPU has none of the flags '
            f'{", ".join(needed)} (use precision float32)')
    if precision == 'int8' and 'fbgemm' not in torch.backends.quantized.supported_engines:
        raise PrecisionUnsupported('precision int8 needs torch built with fbgemm (this '
                                   'torch has none; use precision float32)')


def supported_precisions(flags: frozenset[str] | None = None) -> list[str]:
    """The precisions this CPU (or ``flags``) can run, float32 first."""
    supported = []
    for precision in PRECISIONS:
        try:
            check_precision(precision, flags)
        except PrecisionUnsupported:
            continue
        supported.append(precision)
    return supported


def _round_to_bfloat16(weights: np.ndarray) -> np.ndarray:
    """float32 weights rounded to the nearest bfloat16 (still stored as float32)."""
    return torch.from_numpy(weights).bfloat16().float().numpy()


class Bfloat16LSTM(NumpyLSTM):
    """A NumpyLSTM whose products run on bfloat16 weights (see the module's docstring)."""

    def __init__(self, source: NumpyLSTM) -> None:  # noqa: D107 - built from the fused one
        self.__dict__.update(source.__dict__)
        #: Per layer: input weights (D 4H, F_in) and recurrent (D, 4H, H) in bfloat16,
        #: as oneDNN's linear reads them; the bias in bfloat16; the recurrent weights
        #: rounded but float32 (D, H, 4H) for numpy's small products.
        self.reduced = []
        for input_weight, bias, recurrent in source.layers:
            self.reduced.append((
                torch.from_numpy(input_weight).t().contiguous().bfloat16(),
                torch.from_numpy(bias).bfloat16(),
                torch.from_numpy(recurrent).bfloat16(),
                _round_to_bfloat16(recurrent)))

    def _input_projection(self, x: np.ndarray, index: int) -> np.ndarray:
        weight, bias, _, _ = self.reduced[index]
        return functional.linear(torch.from_numpy(x).bfloat16(), weight, bias).float().numpy()

    def _recurrent_product(self, h: np.ndarray, index: int, out: np.ndarray) -> None:
        _, _, weight, rounded = self.reduced[index]
        if h.shape[1] < MIN_ROWS:
            np.matmul(h, rounded, out=out)
            return
        product = torch.bmm(torch.from_numpy(h).bfloat16(), weight)
        torch.from_numpy(out).copy_(product)


def _quantised(weight_t: torch.Tensor, bias: torch.Tensor | None) -> tuple:
    """(fbgemm's packed int8 weight, the dequantised weight transposed, float32 numpy).

    ``weight_t`` is (out, in): symmetric int8 per output channel, as quantize_dynamic does.
    """
    scale = (weight_t.abs().amax(dim=1) / 127.0).clamp(min=1e-12).double()
    zero = torch.zeros(weight_t.shape[0], dtype=torch.long)
    with warnings.catch_warnings():  # torch 2.13 flags its quantised tensors as deprecated
        warnings.simplefilter('ignore', UserWarning)
        quantised = torch.quantize_per_channel(weight_t.contiguous(), scale, zero, 0,
                                               torch.qint8)
    packed = torch.ops.quantized.linear_prepack(quantised, bias)
    return packed, quantised.dequantize().t().contiguous().numpy()


class Int8LSTM(NumpyLSTM):
    """A NumpyLSTM with int8 dynamically quantised products (see the module's docstring)."""

    def __init__(self, source: NumpyLSTM, reduce_range: bool) -> None:  # noqa: D107
        self.__dict__.update(source.__dict__)
        self.reduce_range = reduce_range
        #: Per layer: the packed input weights with the bias, and per direction the packed
        #: recurrent weights and their dequantised float32 copies (D, H, 4H).
        self.reduced = []
        for input_weight, bias, recurrent in source.layers:
            packed_input, _ = _quantised(torch.from_numpy(input_weight).t(),
                                         torch.from_numpy(bias).clone())
            directions = [_quantised(torch.from_numpy(recurrent[d]).t(), None)
                          for d in range(self.directions)]
            self.reduced.append((packed_input, [p for p, _ in directions],
                                 np.stack([w for _, w in directions])))

    def _input_projection(self, x: np.ndarray, index: int) -> np.ndarray:
        return torch.ops.quantized.linear_dynamic(torch.from_numpy(x), self.reduced[index][0],
                                                  reduce_range=self.reduce_range).numpy()

    def _recurrent_product(self, h: np.ndarray, index: int, out: np.ndarray) -> None:
        _, packed, dequantised = self.reduced[index]
        if h.shape[1] < MIN_ROWS:
            np.matmul(h, dequantised, out=out)
            return
        for d, weights in enumerate(packed):
            out[d] = torch.ops.quantized.linear_dynamic(torch.from_numpy(h[d]), weights,
                                                        reduce_range=self.reduce_range).numpy()


def reduced_precision(fused: FusedNGC, precision: str,
                      flags: frozenset[str] | None = None) -> FusedNGC:
    """The fused model at ``precision``: ``fused`` itself for float32, else a copy of it
    whose Bi-LSTM runs in bfloat16 or int8 (the other weights are shared, not copied).

    Raises PrecisionUnsupported where this CPU (or ``flags``) cannot run it.
    """
    flags = cpu_flags() if flags is None else flags
    check_precision(precision, flags)
    if precision == 'float32':
        return fused
    reduced = copy.copy(fused)
    reduced.lstm = (Bfloat16LSTM(fused.lstm) if precision == 'bfloat16' else
                    Int8LSTM(fused.lstm, reduce_range=not flags & set(VNNI_FLAGS)))
    return reduced
