"""The machine's own limit for this network: its peak product rate and the network's floor.

Absolute targets mean nothing across CPUs (the same tick differs by more than half
between two 2-core machines: docs/benchmark.md), so the bench measures, in the same run
as everything else:

* the **peak**: GFLOP/s of one large float32 product (1024^3, 1 thread), with numpy's
  BLAS and with torch's, the faster counting;
* the **floor**: the time of exactly the network's own matrix products, at batch 1 and
  at the replay batch size: every product the fused inference path
  (:mod:`ngc_ros.model.fast_inference`) runs, with its shapes and call counts counted
  from the model's config (:func:`network_products`), executed back to back with
  preallocated operands and nothing else (no point-wise work, no Python bookkeeping),
  each with the faster of the two libraries for its shape.

Every latency and throughput row of the bench then prints its ratio to the floor of the
same work (``x floor``): 1.0 would be a forward made of nothing but its products.
The FLOPs are 2 per multiply-add, as BLAS benchmarks count them.
"""
from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import torch

from ngc_ros.core.thread_pools import compute_threads
from ngc_ros.model.config import NGCConfig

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


def network_products(c: NGCConfig, batch: int) -> list[Product]:
    """Every matrix product of one fused forward of ``batch`` windows, in execution order.

    Mirrors :class:`ngc_ros.model.fast_inference.FusedNGC` (which folds the embedding and
    the graph convolutions into dense matrices, steps both LSTM directions as one stacked
    product and skips the first step's product with the zero state); the CRF's Viterbi
    and forward recursions are additions, not products, and are left out.
    """
    b, t, n3, joints = batch, c.tau, c.pose_size, c.num_joints
    d, hidden = c.directions, c.encoder_hidden
    products = [Product('embedding + GCN', 'embedding and graph convolution', 1, b * t, n3, n3)]
    for layer in range(c.lstm_layers):
        features = n3 if layer == 0 else d * hidden
        products.append(Product('Bi-LSTM', f'layer {layer + 1} input projection', 1, b * t,
                                features, d * 4 * hidden))
        products.append(Product('Bi-LSTM', f'layer {layer + 1} recurrent steps', d, b, hidden,
                                4 * hidden, calls=t - 1))
    value_mid, value_out = (joints * v for v in c.value_gcn_dims)
    qk_mid, qk_out = (joints * v for v in c.qk_gcn_dims)
    attend = c.nonlocal_attention
    first = value_mid + (2 * qk_mid if attend else 0)
    second = value_out + (2 * qk_out if attend else 0)
    products += [Product('non-local block', 'first Res-GCN blocks (V, Q, K)', 1, b * t,
                         d * hidden, first),
                 Product('non-local block', 'second Res-GCN blocks (block-diagonal)', 1,
                         b * t, first, second)]
    if attend:
        products += [
            Product('non-local block', 'temporal convolutions, expand', 2, c.tc_channels, t,
                    b * qk_out),
            Product('non-local block', 'temporal convolutions, contract', 2, t, c.tc_channels,
                    b * qk_out),
            Product('non-local block', 'Q K^T', b, t, qk_out, t),
            Product('non-local block', 'attention x V', b, t, t, value_out)]
    dec = joints * c.decoder_hidden_per_joint
    products += [Product('motion decoder', 'context (initial state)', 1, b, t * n3, 2 * dec),
                 Product('motion decoder', 'Delta P share of the gates', 1, b, n3, 4 * dec),
                 Product('motion decoder', 'cell steps [u, h]', 1, b, n3 + dec, 4 * dec,
                         calls=c.horizon),
                 Product('motion decoder', 'readout steps', 1, b, dec, n3, calls=c.horizon)]
    channels = [n3] + [joints * a for a in c.action_dims_per_joint]
    for i, (cin, cout) in enumerate(zip(channels[:-1], channels[1:], strict=True)):
        products.append(Product('action decoder', f'temporal convolution {i + 1} (im2col)', 1,
                                b * t, cin * c.action_kernel, cout))
    products.append(Product('action decoder', 'classifier', 1, b * t, channels[-1],
                            c.num_classes))
    return products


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
