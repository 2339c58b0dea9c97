"""The bench's one markdown table: measurement | configuration | result."""
from __future__ import annotations

from ngc_ros.bench.comparison import PredictorRow
from ngc_ros.bench.core_ticks import TickResult
from ngc_ros.bench.dds_latency import DdsResult
from ngc_ros.bench.replay_throughput import ReplayResult
from ngc_ros.bench.stats import Percentiles
from ngc_ros.bench.training_throughput import TrainingResult

Row = tuple[str, str, str]
STREAM_HZ = 30.0


def _latency(p: Percentiles) -> str:
    return f'p50 {p.p50_ms:.2f} / p99 {p.p99_ms:.2f} / max {p.max_ms:.2f} ms'


def machine_table_rows(rows: list[tuple[str, str]]) -> list[Row]:
    """The run's machine, versions and command line."""
    return [('machine', name, f'`{value}`' if name == 'command' else value)
            for name, value in rows]


def tick_rows(results: list[TickResult]) -> list[Row]:
    """Core tick latency per shape."""
    rows = []
    for r in results:
        s = r.shape
        rows.append(('core tick (push + step), batch 1',
                     f'N {s.num_joints}, τ {s.tau}, H {s.horizon}, {_threads(s.threads)}, {s.path}',
                     f'{_latency(r.wall)} · CPU p50 {r.cpu_p50_ms:.2f} ms · '
                     f'{r.wall.count} ticks'))
    return rows


def dds_rows(results: list[DdsResult]) -> list[Row]:
    """End-to-end latency over DDS per input rate."""
    return [('DDS end to end (publisher → predictor process → subscriber)',
             f'{r.rate_hz:g} Hz input for {r.duration_s:g} s',
             f'{_latency(r.latency)} · {r.received} of {r.sent} frames answered · node CPU '
             f'{r.cpu_start_pct:.0f} % → {r.cpu_end_pct:.0f} % of a core, RSS '
             f'{r.rss_start_mb:.0f} → {r.rss_end_mb:.0f} MB') for r in results]


def replay_rows(results: list[ReplayResult], batched_windows_per_s: float) -> list[Row]:
    """Offline replay throughput, and the network's own batched throughput beside it."""
    rows = []
    for r in results:
        bag = r.bag.rstrip('/').rsplit('/', 1)[-1]
        batching = ('1 tick per network call (= live node, bit for bit)' if r.batch_size == 1
                    else f'{r.batch_size} ticks per network call')
        rows.append((f'offline replay (run_offline_replay, {_threads(r.threads)})',
                     f'{bag}: {r.frames} frames, {r.bag_s:.1f} s; {batching}',
                     f'{r.frames_per_s:.0f} frames/s = {r.realtime_factor:.1f}x real time '
                     f'({r.wall_s:.2f} s); message loop alone {r.loop_frames_per_s:.0f} '
                     f'frames/s = {r.bag_s / r.loop_s:.1f}x real time'))
    rows.append(('network alone, 64 windows per call (1 thread)', 'same model',
                 f'{batched_windows_per_s:.0f} windows/s = '
                 f'{batched_windows_per_s / STREAM_HZ:.0f}x a {STREAM_HZ:g} Hz stream'))
    return rows


def _threads(count: int) -> str:
    return f'{count} thread' + ('s' if count > 1 else '')


def training_rows(result: TrainingResult) -> list[Row]:
    """Trainer throughput."""
    r = result
    return [('training (Trainer, one epoch after a warm-up epoch)',
             f'N {r.num_joints}, τ {r.tau}, H {r.horizon}, batch {r.batch_size}, '
             f'{r.threads} threads, {r.windows} windows',
             f'{r.sequences_per_s:.1f} sequences/s')]


def comparison_rows(rows: list[PredictorRow], period_s: float, notes: dict[str, str]
                    ) -> list[Row]:
    """Latency and held-out error of each predictor; ``notes`` extend the configuration."""
    horizons = '/'.join(str(int(round((k + 1) * period_s * 1000)))
                        for k in range(len(rows[0].errors_m)))
    out = []
    for r in rows:
        size = f'{r.parameters / 1e6:.2f} M parameters' if r.parameters else 'no parameters'
        note = f'; {notes[r.name]}' if r.name in notes else ''
        errors = ' · '.join(f'{e * 1000:.1f}' for e in r.errors_m)
        out.append(('held-out CMU clips: batch-1 latency, mean joint error (mm) at '
                    f'{horizons} ms', f'{r.name} ({size}{note})',
                    f'{_latency(r.latency)} · {errors}'))
    return out


def markdown_table(rows: list[Row]) -> str:
    """The rows as one markdown table."""
    lines = ['| measurement | configuration | result |', '|---|---|---|']
    lines += [f'| {a} | {b} | {c} |' for a, b, c in rows]
    return '\n'.join(lines)
