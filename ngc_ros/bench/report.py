"""The bench's one markdown table: measurement | configuration | result."""
from __future__ import annotations

import numpy as np

from ngc_ros.bags.replay_summary import STAGES
from ngc_ros.bench.bound_cost import BoundCost
from ngc_ros.bench.comparison import PredictorRow
from ngc_ros.bench.core_ticks import TickResult
from ngc_ros.bench.dds_latency import DdsResult
from ngc_ros.bench.precision_comparison import PrecisionRow
from ngc_ros.bench.replay_throughput import ReplayResult
from ngc_ros.bench.roofline import Floor, Peak
from ngc_ros.bench.training_throughput import TrainingResult
from ngc_ros.pipeline.diagnostics import Percentiles

Row = tuple[str, str, str]
STREAM_HZ = 30.0


def _latency(p: Percentiles) -> str:
    return f'p50 {p.p50_ms:.2f} / p99 {p.p99_ms:.2f} / max {p.max_ms:.2f} ms'


def _vs_floor(p: Percentiles, floor: Floor | None) -> str:
    """p50 and p99 as multiples of the batch-1 floor of the same model."""
    if floor is None:
        return ''
    return (f' · p50 {p.p50_ms / floor.ms:.2f}x / p99 {p.p99_ms / floor.ms:.2f}x floor '
            f'({floor.ms:.2f} ms)')


def _throughput_vs_floor(seconds_per_window: float, floor: Floor | None) -> str:
    """Time per window as a multiple of the floor's time per window."""
    if floor is None:
        return ''
    return (f' = {seconds_per_window * 1e3 / floor.ms_per_window:.2f}x floor '
            f'({floor.windows_per_s:.0f} windows/s at batch {floor.batch})')


def roofline_rows(peak: Peak, floors: list[Floor]) -> list[Row]:
    """The machine's peak product rate and the network's floor at each batch size."""
    libraries = ' · '.join(f'{lib} {rate:.1f}' for lib, rate in peak.gflops.items())
    rows = [('roofline: peak float32 product rate',
             f'{peak.size}³ product, 1 thread, the faster library',
             f'{peak.best:.1f} GFLOP/s ({libraries} GFLOP/s)')]
    for f in floors:
        c = f.config
        stages = ' · '.join(f'{name} {seconds * 1e3:.3f} ms'
                            for name, seconds in f.stage_seconds.items())
        rows.append((
            "roofline: floor = the network's own products back to back (1 thread)",
            f'N {c.num_joints}, τ {c.tau}, H {c.horizon}, batch {f.batch}',
            f'{f.ms:.3f} ms per call = {f.ms_per_window:.3f} ms per window '
            f'({f.windows_per_s:.0f} windows/s) · {f.flops / f.batch / 1e6:.1f} MFLOP per '
            f'window at {f.gflops:.1f} GFLOP/s = {100 * f.gflops / peak.best:.0f} % of '
            f'peak · {stages} · torch faster for {f.torch_products} of {f.products} products'))
    return rows


def machine_table_rows(rows: list[tuple[str, str]]) -> list[Row]:
    """The run's machine, versions and command line."""
    return [('machine', name, f'`{value}`' if name == 'command' else value)
            for name, value in rows]


def tick_rows(results: list[TickResult], floors: list[Floor | None] | None = None
              ) -> list[Row]:
    """Core tick latency per shape (each beside the batch-1 floor of its shape)."""
    rows = []
    for r, floor in zip(results, floors or [None] * len(results), strict=True):
        s = r.shape
        rows.append(('core tick (push + step), batch 1',
                     f'N {s.num_joints}, τ {s.tau}, H {s.horizon}, {_threads(s.threads)}, {s.path}',
                     f'{_latency(r.wall)}{_vs_floor(r.wall, floor)} · CPU p50 '
                     f'{r.cpu_p50_ms:.2f} ms · {r.wall.count} ticks{_stage_times(r)}'))
    return rows


def _stage_times(result: TickResult) -> str:
    """' · by stage, p50: push 0.11 · prepare 0.21 · network 3.57 · finish 0.92 ms'."""
    if not result.stage_p50_ms:
        return ''
    parts = ' · '.join(f'{name} {ms:.2f}' for name, ms in result.stage_p50_ms.items())
    return f' · by stage, p50: {parts} ms'


def bound_rows(cost: BoundCost) -> list[Row]:
    """What the prediction bounds add to a tick (beside the core tick rows)."""
    return [('prediction bounds, added to the tick',
             f'N 25, H 10, 30 Hz, bounds on against off, {cost.ticks} ticks',
             f'core +{cost.core_us:.0f} µs p50 (per-body forecast update '
             f'{cost.update_without_us:.0f} → {cost.update_with_us:.0f} µs: scoring, blend, '
             f'bounds) · bounds message {cost.message_us:.0f} µs · spheres in the markers '
             f'+{cost.spheres_us:.0f} µs')]


def dds_rows(results: list[DdsResult], floor: Floor | None = None) -> list[Row]:
    """End-to-end latency over DDS per input rate."""
    return [('DDS end to end (publisher → predictor process → subscriber)',
             f'{r.rate_hz:g} Hz input for {r.duration_s:g} s',
             f'{_latency(r.latency)}{_vs_floor(r.latency, floor)} · {r.received} of '
             f'{r.sent} frames answered · node CPU '
             f'{r.cpu_start_pct:.0f} % → {r.cpu_end_pct:.0f} % of a core, RSS '
             f'{r.rss_start_mb:.0f} → {r.rss_end_mb:.0f} MB{_node_tick(r)}') for r in results]


def _node_tick(result: DdsResult) -> str:
    """The node's own tick latency beside the end-to-end figure, if it reported one."""
    if result.node_tick_ms is None:
        return ''
    p50, p99 = result.node_tick_ms
    return (f' · of it, the node\'s own tick (its /diagnostics, last ticks) p50 {p50:.2f} / '
            f'p99 {p99:.2f} ms')


def replay_rows(results: list[ReplayResult], batched_windows_per_s: float,
                batch: int, floors: dict[int, Floor] | None = None) -> list[Row]:
    """Offline replay throughput, and the network's own batched throughput beside it.

    ``floors`` by batch size: each replay is set against ticks x the floor per window at
    its batch size (one tick per call: batch 1), the network alone against ``batch``'s.
    The floors are the CPU's: a replay whose network ran on a GPU gets none.
    """
    floors = floors or {}
    device = results[0].device if results else 'cpu'
    rows = []
    for r in results:
        floor = floors.get(r.batch_size) if r.device == 'cpu' else None
        vs = ''
        if floor is not None:
            floor_s = r.ticks * floor.ms_per_window / 1e3
            vs = (f' · {r.wall_s / floor_s:.2f}x floor, loop {r.loop_s / floor_s:.2f}x '
                  f'({r.ticks} ticks x {floor.ms_per_window:.3f} ms)')
        bag = r.bag.rstrip('/').rsplit('/', 1)[-1]
        batching = ('1 tick per network call (= live node, bit for bit)' if r.batch_size == 1
                    else f'{r.batch_size} ticks per network call')
        workers = '' if not r.workers else \
            f', network in {r.workers} worker process{"es" if r.workers > 1 else ""}'
        network = 'network' if not r.workers else 'waiting for the workers'
        where = _where(r.threads, r.device)
        rows.append((f'offline replay (run_offline_replay, {where}{workers})',
                     f'{bag}: {r.frames} frames, {r.bag_s:.1f} s; {batching}',
                     f'{r.frames_per_s:.0f} frames/s = {r.realtime_factor:.1f}x real time '
                     f'({r.wall_s:.2f} s); message loop alone {r.loop_frames_per_s:.0f} '
                     f'frames/s = {r.bag_s / r.loop_s:.1f}x real time{vs}; of the loop, '
                     f'{network} {1e3 * r.network_s:.0f} ms, messages (decode, resample, '
                     f'encode, write) {1e3 * (r.loop_s - r.network_s):.0f} ms = '
                     f'{r.message_frames_per_s:.0f} frames/s{_stages(r)}'))
    rows.append((f'network alone, {batch} windows per call ({_where(1, device)})',
                 'same model',
                 f'{batched_windows_per_s:.0f} windows/s = '
                 f'{batched_windows_per_s / STREAM_HZ:.0f}x a {STREAM_HZ:g} Hz stream'
                 + (_throughput_vs_floor(1 / batched_windows_per_s, floors.get(batch))
                    if device == 'cpu' else '')))
    return rows


def _stages(result: ReplayResult) -> str:
    """' (µs per frame: decode 31, push and prepare 135, ...)', the stages of the message
    work in the order a message meets them; empty when the replay timed none."""
    if not result.stage_s or not result.frames:
        return ''
    parts = ', '.join(f'{stage} {1e6 * result.stage_s[stage] / result.frames:.0f}'
                      for stage in STAGES if stage in result.stage_s)
    return f' (µs per frame: {parts})'


def _threads(count: int) -> str:
    return f'{count} thread' + ('s' if count > 1 else '')


def _where(threads: int, device: str) -> str:
    """'N threads' on the CPU, 'on cuda:0' on a GPU (whose floors are not the CPU's)."""
    return _threads(threads) if device == 'cpu' else f'on {device}'


def training_rows(result: TrainingResult, floor: Floor | None = None) -> list[Row]:
    """Trainer throughput; its floor is 3x the forward products at the training batch.

    (A backward pass costs about twice the forward's products; the floor is measured on
    one thread while training runs on ``threads``.)
    """
    r = result
    vs = ''
    if floor is not None and r.device == 'cpu':
        per_window_ms = 3 * floor.ms_per_window
        vs = (f' = {1e3 / r.sequences_per_s / per_window_ms:.2f}x floor (3 x the forward '
              f'products at batch {floor.batch}, 1 thread: {per_window_ms:.3f} ms per window)')
    return [('training (Trainer, one epoch after a warm-up epoch)',
             f'N {r.num_joints}, τ {r.tau}, H {r.horizon}, batch {r.batch_size}, '
             f'{_where(r.threads, r.device)}, '
             f'{r.windows} windows',
             f'{r.sequences_per_s:.1f} sequences/s{vs}')]


def comparison_rows(rows: list[PredictorRow], period_s: float, notes: dict[str, str],
                    floor: Floor | None = None) -> list[Row]:
    """Latency and held-out error of each predictor; ``notes`` extend the configuration.

    Every latency is set against NGC's batch-1 floor (the same unit for every row,
    also for the predictors that are not NGC).
    """
    horizons = '/'.join(str(int(round((k + 1) * period_s * 1000)))
                        for k in range(len(rows[0].errors_m)))
    out = []
    for r in rows:
        size = f'{r.parameters / 1e6:.2f} M parameters' if r.parameters else 'no parameters'
        note = f'; {notes[r.name]}' if r.name in notes else ''
        errors = ' · '.join(f'{e * 1000:.1f}' for e in r.errors_m)
        out.append(('held-out CMU clips: batch-1 latency, mean joint error (mm) at '
                    f'{horizons} ms', f'{r.name} ({size}{note})',
                    f'{_latency(r.latency)}{_vs_floor(r.latency, floor)} · {errors}'))
    return out


def precision_rows(rows: list[PrecisionRow], replays: dict[str, ReplayResult],
                   period_s: float, windows: int, floors: dict[int, Floor]) -> list[Row]:
    """Each precision's speed (and speed-up) and accuracy against float32's, side by side.

    The ratios are to the float32 floors: the reduced precisions can go below 1.
    """
    base = rows[0]
    horizons = '/'.join(str(int(round((k + 1) * period_s * 1000)))
                        for k in range(len(base.errors_m)))
    out = []
    for r in rows:
        single, batched = floors.get(1), floors.get(r.batch)
        errors = ' · '.join(f'{e * 1000:.1f}' for e in r.errors_m)
        change = 100 * (r.errors_m / base.errors_m - 1)
        worst = float(change[np.argmax(np.abs(change))])
        per_window = r.batched_s / r.batch
        replay = replays.get(r.precision)
        replay_cell = '' if replay is None else (
            f' · replay of {replay.bag.rstrip("/").rsplit("/", 1)[-1]} ({replay.batch_size} '
            f'ticks per call): {replay.realtime_factor:.1f}x real time, message loop '
            f'{replay.bag_s / replay.loop_s:.1f}x')
        out.append((
            f'precision on {windows} held-out CMU windows: batch-1 latency, batch-{r.batch} '
            f'throughput, mean joint error (mm) at {horizons} ms',
            r.precision,
            f'{_latency(r.latency)}{_vs_floor(r.latency, single)} · speed-up '
            f'{base.latency.p50_ms / r.latency.p50_ms:.2f}x (p50) · batch {r.batch}: '
            f'{1 / per_window:.0f} windows/s{_throughput_vs_floor(per_window, batched)}, '
            f'speed-up {base.batched_s / r.batched_s:.2f}x · {errors} · change against '
            f'float32 at most {worst:+.2f} % · labels identical to float32 '
            f'{100 * r.same_labels:.1f} % (newest frame {100 * r.same_newest:.1f} %) · '
            f'largest coordinate difference {1000 * r.max_difference_m:.2f} mm{replay_cell}'))
    return out


def markdown_table(rows: list[Row]) -> str:
    """The rows as one markdown table."""
    lines = ['| measurement | configuration | result |', '|---|---|---|']
    lines += [f'| {a} | {b} | {c} |' for a, b, c in rows]
    return '\n'.join(lines)
