"""The loaded torch network as an ONNX graph: exported at load time, never stored.

The torch modules stay the only description of the network: the runner exports the
model it has just loaded (:func:`export_graph`) and ONNX Runtime runs that graph. A
graph stored beside the checkpoint could drift from the weights it was made from and
would be a second artefact to ship and check; exporting takes about a second.

The graph takes the observed windows in the caller's units (B, tau, N, 3) float32 and
returns the future in the caller's units (B, H, N, 3), the CRF emissions (B, tau, C), and
the CRF's Viterbi path (B, tau) and newest-frame marginals (B, C): the checkpoint's
coordinate normalisation and the torch CRF's own decoding (its recursions unrolled over
the tau frames) are part of it, so a tick is one runtime call and no second copy of the
CRF's recursions exists. The batch axis is dynamic. The export is the TorchScript-based one
(``dynamo=False``): it writes one ONNX ``LSTM`` node per LSTM layer, and it is
deterministic (the same model gives the same bytes; test/unit/model/test_onnx_runner.py).
"""
from __future__ import annotations

import io
import warnings
from collections.abc import Sequence

import torch
from torch import nn

from ngc_ros.model.ngc import NGCNet

#: The ONNX opset the graph is written in (ONNX Runtime 1.30 runs up to 23).
OPSET = 17
INPUT = 'observed'
OUTPUTS = ('future', 'emissions', 'label_path', 'scores')


class GraphError(ValueError):
    """The network could not be exported to ONNX or loaded by ONNX Runtime."""


class _InCallerUnits(nn.Module):
    """NGCNet between the checkpoint's normalisation and its inverse, with its CRF's
    decoding, eval mode."""

    def __init__(self, model: NGCNet, mean: Sequence[float], std: Sequence[float]) -> None:
        super().__init__()
        self.model = model
        shape = (-1, 3) if len(mean) == model.config.pose_size else (3,)
        self.register_buffer('mean', torch.tensor(mean, dtype=torch.float32).reshape(shape))
        self.register_buffer('std', torch.tensor(std, dtype=torch.float32).reshape(shape))

    def forward(self, observed: torch.Tensor
                ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
        """(B, tau, N, 3) -> future (B, H, N, 3), emissions (B, tau, C), Viterbi path
        (B, tau), newest-frame marginals (B, C)."""
        out = self.model((observed - self.mean) / self.std)
        crf = self.model.action_decoder.crf
        path, _ = crf.viterbi(out.emissions)
        return (out.future * self.std + self.mean, out.emissions, path,
                crf.last_frame_marginals(out.emissions))


def export_graph(model: NGCNet, mean: Sequence[float], std: Sequence[float],
                 batch: int | None = None) -> bytes:
    """The serialised ONNX graph of ``model`` (on the CPU, eval mode) between the
    checkpoint's normalisation ``mean`` and ``std`` (per coordinate, 3 values, or per
    joint coordinate) and its inverse; ``batch`` None leaves the batch axis dynamic, a
    number fixes it (the bench counts the products of fixed shapes).

    Raises GraphError (one line) when the exporter cannot trace the model.
    """
    if next(model.parameters()).device.type != 'cpu':
        raise GraphError('export_graph needs the model on the CPU')
    c = model.config
    example = torch.zeros(batch or 2, c.tau, c.num_joints, 3)
    dynamic = None if batch else {name: {0: 'batch'} for name in (INPUT, *OUTPUTS)}
    buffer = io.BytesIO()
    wrapper = _InCallerUnits(model, mean, std).eval()
    try:
        with warnings.catch_warnings(), torch.no_grad():
            # The tracer warns about the forward's shape checks, constant in a graph.
            warnings.simplefilter('ignore')
            torch.onnx.export(wrapper, (example,), buffer, dynamo=False, opset_version=OPSET,
                              input_names=[INPUT], output_names=list(OUTPUTS),
                              dynamic_axes=dynamic, do_constant_folding=True)
    except Exception as error:  # noqa: BLE001 - the exporter raises many kinds
        raise GraphError(f'the ONNX export failed: {first_line(error)}') from None
    return buffer.getvalue()


def first_line(error: BaseException) -> str:
    """The first non-empty line of an error's text (its type's name if it has none)."""
    lines = [line.strip() for line in str(error).splitlines() if line.strip()]
    return lines[0] if lines else type(error).__name__
