"""What the shipped graph's many small nodes cost on ONNX Runtime (issue 25, session 23).

    .venv/bin/python docs/runs/ort_node_overhead.py > docs/runs/ort_node_overhead.txt

The default model's graph has ~650 kernels per run once ONNX Runtime has optimised it
(the decoder's 10 unrolled LSTM cells, the non-local block's graph convolutions, the
CRF's unrolled recursions), most of them on tiny tensors. Two measurements, one thread:
the kernels per run and their time by op from ONNX Runtime's own profiler (which
inflates each kernel by its bookkeeping: read the shares, not the sums), and the time of
a bare chain of 1 / 100 / 600 Tanh-Sigmoid nodes on 256 floats, which bounds what a
node costs beyond its arithmetic.
"""
from __future__ import annotations

import collections
import json
import tempfile
import time
from pathlib import Path

import numpy as np
import onnxruntime as ort
from onnx import TensorProto, helper

from ngc_ros.model.onnx_graph import INPUT, OUTPUTS
from ngc_ros.model.runner import ModelRunner

RUNS = 300


def options(profile_prefix: str | None = None) -> ort.SessionOptions:
    """The runner's session settings: one thread, sequential, every optimisation."""
    o = ort.SessionOptions()
    o.intra_op_num_threads = o.inter_op_num_threads = 1
    o.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
    o.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_ALL
    if profile_prefix is not None:
        o.enable_profiling, o.profile_file_prefix = True, profile_prefix
    return o


def median_us(session: ort.InferenceSession, feed: dict) -> float:
    for _ in range(50):
        session.run(None, feed)
    times = []
    for _ in range(RUNS):
        start = time.perf_counter()
        session.run(None, feed)
        times.append(time.perf_counter() - start)
    return 1e6 * float(np.median(times))


def chain(count: int) -> bytes:
    """A graph of ``count`` elementwise nodes in a row on a (1, 256) tensor."""
    nodes, previous = [], 'x'
    for i in range(count):
        nodes.append(helper.make_node('Sigmoid' if i % 2 else 'Tanh', [previous], [f'y{i}']))
        previous = f'y{i}'
    value = helper.make_tensor_value_info
    graph = helper.make_graph(nodes, 'chain', [value('x', TensorProto.FLOAT, [1, 256])],
                              [value(previous, TensorProto.FLOAT, [1, 256])])
    return helper.make_model(graph, opset_imports=[helper.make_opsetid('', 17)],
                             ir_version=8).SerializeToString()


def main() -> None:
    graph = ModelRunner.from_checkpoint(None, 'float32', threads=1).network.graph
    window = {INPUT: (0.2 * np.random.default_rng(0).normal(size=(1, 10, 25, 3))
                      ).astype(np.float32)}
    plain = ort.InferenceSession(graph, options(), providers=['CPUExecutionProvider'])
    print(f'default model graph, batch 1: {median_us(plain, window):.0f} µs per run '
          f'(median of {RUNS}, no profiling)')
    with tempfile.TemporaryDirectory() as tmp:
        profiled = ort.InferenceSession(graph, options(f'{tmp}/profile'),
                                        providers=['CPUExecutionProvider'])
        for _ in range(RUNS):
            profiled.run(list(OUTPUTS), window)
        events = json.loads(Path(profiled.end_profiling()).read_text())
    kernels = [e for e in events
               if e.get('cat') == 'Node' and e['name'].endswith('_kernel_time')]
    by_op: dict[str, float] = collections.defaultdict(float)
    for event in kernels:
        by_op[event['args']['op_name']] += event['dur']
    total = sum(by_op.values())
    print(f'kernels per run: {len(kernels) / RUNS:.0f}; share of kernel time by op '
          '(profiled):')
    for op, dur in sorted(by_op.items(), key=lambda kv: -kv[1])[:12]:
        print(f'  {op:20s} {100 * dur / total:5.1f} %')
    for count in (1, 100, 600):
        session = ort.InferenceSession(chain(count), options(),
                                       providers=['CPUExecutionProvider'])
        x = {'x': np.zeros((1, 256), np.float32)}
        print(f'a chain of {count:3d} Tanh/Sigmoid nodes on 256 floats: '
              f'{median_us(session, x):.1f} µs per run')


if __name__ == '__main__':
    main()
