"""The machine's own limit for this network: its peak product rate and the network's floor.

Absolute targets mean nothing across CPUs (the same tick differs by more than half
between two 2-core machines: docs/benchmark.md), so the bench measures, in the same run
as everything else:

* the **peak**: GFLOP/s of one large float32 product (1024^3, 1 thread), with numpy's
  BLAS and with torch's, the faster counting;
* the **floor**: the time of exactly the network's own matrix products, at batch 1 and
  at the replay batch size: every product of the ONNX graph that the runner runs, with
  its shapes and call counts read from the graph (:func:`network_products`), executed
  back to back with preallocated operands and nothing else (no point-wise work, no
  Python bookkeeping), each with the faster of the two libraries for its shape.

Every latency and throughput row of the bench then prints its ratio to the floor of the
same work (``x floor``): 1.0 would be a forward made of nothing but its products.
The FLOPs are 2 per multiply-add, as BLAS benchmarks count them.
"""
from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import onnx
import torch

from ngc_ros.core.thread_pools import compute_threads
from ngc_ros.model.config import NGCConfig
from ngc_ros.model.ngc import NGCNet
from ngc_ros.model.onnx_graph import export_graph

PEAK_SIZE = 1024


@dataclass(frozen=True)
class Product:
    """``calls`` products of ``groups`` stacked (m, k) x (k, n) matrices."""

    stage: str
    name: str
    groups: int
    m: int
    k: int
    n: int
    calls: int = 1

    @property
    def flops(self) -> int:
        """2 per multiply-add, all calls."""
        return 2 * self.groups * self.m * self.k * self.n * self.calls


def network_products(config: NGCConfig, batch: int) -> list[Product]:
    """Every matrix product of one forward of ``batch`` windows, in execution order.

    Read from the ONNX graph the runner runs (:func:`ngc_ros.model.onnx_graph.export_graph`
    of a random-init network of ``config``, the batch fixed so that every shape is
    known), so nothing here restates the network: ``MatMul`` and ``Gemm`` nodes are one
    product each, an ``LSTM`` node its input projection and one product per step and
    direction, a ``Conv`` node its im2col product. Nodes of constants only (the action
    decoder's frame-index map, which ONNX Runtime folds), point-wise nodes, the small
    ``Einsum`` of the motion decoder's gate and the CRF's recursions (additions) are
    left out. The stage is the network's top-level module that the node belongs to.
    """
    graph = onnx.load_from_string(export_graph(NGCNet(config).eval(), (0.0,) * 3, (1.0,) * 3,
                                               batch=batch))
    shapes = _tensor_shapes(graph)
    constant = {i.name for i in graph.graph.initializer}
    products = []
    for node in graph.graph.node:
        if all(name in constant for name in node.input if name):
            constant.update(node.output)  # ONNX Runtime folds it when the session opens
            continue
        counted = _PRODUCT_NODES.get(node.op_type)
        if counted is not None:
            stage = _stage(node.name)
            products += [Product(stage, node.name, *dims)
                         for dims in counted(node, [shapes[name] for name in node.input
                                                    if name], _attributes(node))]
    return products


def _tensor_shapes(graph: onnx.ModelProto) -> dict[str, tuple[int, ...]]:
    """The static shape of every tensor of ``graph`` (onnx's shape inference)."""
    inferred = onnx.shape_inference.infer_shapes(graph, data_prop=True).graph
    shapes = {i.name: tuple(i.dims) for i in inferred.initializer}
    for info in (*inferred.input, *inferred.value_info, *inferred.output):
        dims = info.type.tensor_type.shape.dim
        if all(d.HasField('dim_value') for d in dims):
            shapes[info.name] = tuple(d.dim_value for d in dims)
    return shapes


def _attributes(node: onnx.NodeProto) -> dict[str, object]:
    return {a.name: onnx.helper.get_attribute_value(a) for a in node.attribute}


def _stage(node_name: str) -> str:
    """'/model/encoder/lstm/LSTM' -> 'encoder' (the NGCNet module the node is in)."""
    parts = [p for p in node_name.split('/') if p]
    return parts[1].replace('_', ' ') if len(parts) > 2 and parts[0] == 'model' else 'other'


def _matmul(node, shapes, attributes) -> list[tuple[int, ...]]:
    a, b = shapes[:2]
    if len(b) == 2:
        return [(1, math.prod(a[:-1]), a[-1], b[-1])]
    groups = math.prod(np.broadcast_shapes(a[:-2], b[:-2]))
    return [(groups, a[-2], a[-1], b[-1])]


def _gemm(node, shapes, attributes) -> list[tuple[int, ...]]:
    a, b = shapes[:2]
    m, k = reversed(a) if attributes.get('transA') else a
    n = b[0] if attributes.get('transB') else b[1]
    return [(1, m, k, n)]


def _lstm(node, shapes, attributes) -> list[tuple[int, ...]]:
    """The input projection of all steps at once, then (B, H) x (H, 4H) per step."""
    (steps, batch, features), (directions, gates, hidden) = shapes[0], shapes[2]
    return [(1, steps * batch, features, directions * gates),
            (directions, batch, hidden, gates, steps)]


def _conv(node, shapes, attributes) -> list[tuple[int, ...]]:
    """im2col: (B x output positions, C_in / g x kernel) x (C_in / g x kernel, C_out / g)."""
    (batch, _, *positions), (out_channels, group_in, *kernel) = shapes[:2]
    groups = attributes.get('group', 1)
    strides = attributes.get('strides', [1] * len(positions))
    pads = attributes.get('pads', [0] * 2 * len(positions))
    out = [(size + pads[i] + pads[i + len(positions)] - kernel[i]) // strides[i] + 1
           for i, size in enumerate(positions)]
    return [(groups, batch * math.prod(out), group_in * math.prod(kernel),
             out_channels // groups)]


#: How each product node of the graph counts (node, input shapes, attributes -> Products'
#: (groups, m, k, n[, calls])).
_PRODUCT_NODES = {'MatMul': _matmul, 'Gemm': _gemm, 'LSTM': _lstm, 'Conv': _conv}


def flops_by_stage(products: list[Product]) -> dict[str, int]:
    """Total FLOPs per stage, in execution order."""
    stages: dict[str, int] = {}
    for p in products:
        stages[p.stage] = stages.get(p.stage, 0) + p.flops
    return stages


#: The two float32 GEMM libraries in the process: numpy's (OpenBLAS) and torch's (MKL on
#: x86 builds). Which is faster depends on the CPU and the shape (docs/benchmark.md has
#: the measurements), so the peak and each product's floor take the faster of the two.
LIBRARIES = ('numpy', 'torch')


def _operands(p: Product, rng: np.random.Generator) -> tuple[np.ndarray, ...]:
    shape = (p.groups,) if p.groups > 1 else ()
    a = rng.standard_normal((*shape, p.m, p.k), dtype=np.float32)
    w = rng.standard_normal((*shape, p.k, p.n), dtype=np.float32)
    return a, w, np.empty((*shape, p.m, p.n), np.float32)


def _product_call(library: str, a: np.ndarray, w: np.ndarray, out: np.ndarray
                  ) -> Callable[[], object]:
    """One product into a preallocated ``out`` with ``library``'s GEMM."""
    if library == 'numpy':
        return lambda: np.matmul(a, w, out=out)
    ta, tw, tout = (torch.from_numpy(x) for x in (a, w, out))
    if a.ndim == 3:
        return lambda: torch.bmm(ta, tw, out=tout)
    return lambda: torch.mm(ta, tw, out=tout)


def _best_time(run: Callable[[], object], repeats: int, min_time_s: float) -> float:
    """Fewest seconds of ``run()`` in ``repeats`` calls (more while under ``min_time_s``).

    The least, not the median: a floor is what the machine can do, and on shared cores
    the other processes only ever add time.
    """
    run()
    times: list[float] = []
    begin = time.perf_counter()
    while len(times) < repeats or time.perf_counter() - begin < min_time_s:
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return float(np.min(times))


@dataclass(frozen=True)
class Peak:
    """GFLOP/s of one large float32 product per library, 1 thread."""

    size: int
    gflops: dict[str, float]

    @property
    def best(self) -> float:
        """The faster library's rate: the machine's peak as this process can use it."""
        return max(self.gflops.values())


def peak_gflops(size: int = PEAK_SIZE, repeats: int = 5) -> Peak:
    """GFLOP/s of a (size, size) x (size, size) float32 product, each library, 1 thread."""
    rng = np.random.default_rng(0)
    a, w, out = (rng.standard_normal((size, size), dtype=np.float32) for _ in range(3))
    with compute_threads(1):
        return Peak(size, {lib: 2 * size ** 3 / _best_time(_product_call(lib, a, w, out),
                                                             repeats, 0.0) / 1e9
                           for lib in LIBRARIES})


@dataclass(frozen=True)
class Floor:
    """The time of one forward's products at ``batch`` windows per call."""

    config: NGCConfig
    batch: int
    seconds: float
    flops: int
    stage_seconds: dict[str, float]
    #: Products (of all) for which torch's GEMM was the faster library.
    torch_products: int = 0
    products: int = 0

    @property
    def ms(self) -> float:
        """Milliseconds per call."""
        return self.seconds * 1e3

    @property
    def ms_per_window(self) -> float:
        """Milliseconds per window."""
        return self.ms / self.batch

    @property
    def windows_per_s(self) -> float:
        """Windows per second the products alone allow."""
        return self.batch / self.seconds

    @property
    def gflops(self) -> float:
        """The rate the products run at."""
        return self.flops / self.seconds / 1e9


def measure_floor(config: NGCConfig, batch: int, repeats: int = 50,
                  min_time_s: float = 0.3) -> Floor:
    """Run exactly the network's products (:func:`network_products`) back to back, 1 thread.

    Each product runs with the faster of numpy's and torch's GEMM for its shape (timed
    here first). The stage times are the best passes of each stage's products alone;
    the floor is the best of whole passes, so the stages need not add up to it exactly.
    """
    products = network_products(config, batch)
    rng = np.random.default_rng(0)
    chosen = []
    with compute_threads(1):
        for p in products:
            operands = _operands(p, rng)
            calls = {lib: _product_call(lib, *operands) for lib in LIBRARIES}
            times = {lib: _best_time(call, max(5, repeats // 2), 0.0)
                     for lib, call in calls.items()}
            best = min(times, key=times.__getitem__)
            chosen.append((p, best, calls[best]))

        def run(selected):
            for p, _, call in selected:
                for _ in range(p.calls):
                    call()

        seconds = _best_time(lambda: run(chosen), repeats, min_time_s)
        stages = {stage: _best_time(
            lambda stage=stage: run([c for c in chosen if c[0].stage == stage]),
            max(5, repeats // 5), 0.0) for stage in flops_by_stage(products)}
    return Floor(config, batch, seconds, sum(p.flops for p in products), stages,
                 sum(lib == 'torch' for _, lib, _ in chosen), len(chosen))


class Floors:
    """Floors measured once per list of products in a run, for the rows that need them.

    Configs that differ only in what does not shape a product (the edges, the scales)
    share one floor.
    """

    def __init__(self, repeats: int = 50, min_time_s: float = 0.3) -> None:
        self.repeats, self.min_time_s = repeats, min_time_s
        self._measured: dict[tuple[Product, ...], Floor] = {}

    def get(self, config: NGCConfig, batch: int) -> Floor:
        """The floor of ``config`` at ``batch`` windows per call (measured on first use)."""
        key = tuple(network_products(config, batch))
        if key not in self._measured:
            self._measured[key] = measure_floor(config, batch, self.repeats, self.min_time_s)
        return self._measured[key]
