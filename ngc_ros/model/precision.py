"""Inference precisions, made by ONNX Runtime's own tools from the exported float32 graph.

* ``float32``: the exported graph as it is;
* ``int8``: ONNX Runtime's dynamic quantisation (``quantize_dynamic``) of the encoder's
  LSTM layers (:data:`INT8_OPS`), which hold most of its products: int8 weights per
  tensor, activations quantised per call, products in int32; everything else float32.
  Quantising the matrix products and convolutions too changed 4.3 % of the held-out
  CMU labels of the default model of then (LSTM only: 1.2 %; per-channel weights: 42 %;
  all 255 windows in one call)
  for no lower error (docs/benchmark.md). ONNX Runtime runs it on any x86-64 or ARM CPU.

``bfloat16`` is refused (:data:`ngc_ros.model.precision_names.REFUSED`): ONNX's LSTM
operator has no bfloat16 type (ONNX Runtime refuses such a graph as invalid) and the CPU
provider has no bfloat16 MatMul kernel, so it would take casts around every node, in
float32 between them: nothing to gain on any CPU, and none on this AVX2-only one.
"""
from __future__ import annotations

import logging
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import onnx
from onnx import numpy_helper

from ngc_ros.model.precision_names import PRECISIONS, REFUSED

#: The node types that int8 quantises.
INT8_OPS = ('LSTM',)


class PrecisionUnsupported(ValueError):
    """This precision is unknown or not offered (the message says why)."""


def check_precision(precision: str) -> None:
    """Raise PrecisionUnsupported (one line) unless ``precision`` is offered."""
    if precision in REFUSED:
        raise PrecisionUnsupported(f'precision {precision} is not offered: {REFUSED[precision]} '
                                   '(use float32 or int8)')
    if precision not in PRECISIONS:
        raise PrecisionUnsupported(f'precision must be one of {", ".join(PRECISIONS)} '
                                   f'(got {precision!r})')


def graph_at(graph: bytes, precision: str) -> bytes:
    """The serialised float32 ``graph`` at ``precision`` (the same bytes for float32)."""
    check_precision(precision)
    if precision == 'float32':
        return graph
    return _quantised_int8(_untied_gemm_weights(graph))


def _untied_gemm_weights(graph: bytes) -> bytes:
    """``graph`` with each Gemm that reads its weight transposed reading a transposed copy.

    The decoder's roll-out is unrolled: its cell's weights feed one Gemm per step.
    quantize_dynamic rewrites each Gemm to a MatMul by transposing its weight in place,
    once per node, so a weight shared by ten steps ends up transposed ten times. With
    transB already applied (one transposed copy per weight, shared) it has nothing to
    transpose. The arithmetic is the same.
    """
    model = onnx.load_from_string(graph)
    initializers = {i.name: i for i in model.graph.initializer}
    transposed: dict[str, str] = {}
    for node in model.graph.node:
        if node.op_type != 'Gemm' or node.input[1] not in initializers:
            continue
        trans_b = next((a for a in node.attribute if a.name == 'transB'), None)
        if trans_b is None or trans_b.i == 0:
            continue
        name = node.input[1]
        if name not in transposed:
            weight = numpy_helper.to_array(initializers[name])
            transposed[name] = f'{name}_transposed'
            model.graph.initializer.append(
                numpy_helper.from_array(np.ascontiguousarray(weight.T), transposed[name]))
        node.input[1] = transposed[name]
        trans_b.i = 0
    return model.SerializeToString()


def _quantised_int8(graph: bytes) -> bytes:
    """quantize_dynamic of ``graph``'s :data:`INT8_OPS` (int8 weights, per tensor)."""
    from onnxruntime.quantization import QuantType, quantize_dynamic

    with _root_logger_quiet(), tempfile.TemporaryDirectory(prefix='ngc_int8_') as folder:
        source, target = Path(folder) / 'float32.onnx', Path(folder) / 'int8.onnx'
        source.write_bytes(graph)
        quantize_dynamic(source, target, weight_type=QuantType.QInt8,
                         op_types_to_quantize=list(INT8_OPS),
                         extra_options={'DefaultTensorType': onnx.TensorProto.FLOAT})
        return target.read_bytes()


@contextmanager
def _root_logger_quiet() -> Iterator[None]:
    """No warnings through the root logger during the block, and no handler left on it.

    quantize_dynamic advises pre-processing through ``logging.warning``, which would also
    give the root logger a stderr handler for good (``basicConfig``) in a process that
    configured none; a NullHandler for the block keeps both from happening.
    """
    root = logging.getLogger()
    handler, level = logging.NullHandler(), root.level
    root.addHandler(handler)
    root.setLevel(logging.ERROR)
    try:
        yield
    finally:
        root.setLevel(level)
        root.removeHandler(handler)
