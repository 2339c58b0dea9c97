"""Online bounds on short recordings: the per-joint quantile tracker against one that
also pools each step's misses over the joints (issue 29).

    python docs/runs/bound_pooling_study.py DATA_DIR STREAMS.npz [--collect]

``--collect`` streams, through a fresh core each with the default model, the 30 H3.6M
S11 takes (held out from training: the data to choose on; the first 40 s of each through
a Kinect-like tracker, seed 777 + take) and the 8 real recordings of
``DATA_DIR/real_sensors`` as is and with their noise doubled, and stores per tick the
published future, the joint speeds the scale is computed from, where the recording had
the joints at the future instants, and the tick that scores each step (the first whose
newest frame reaches the instant, as :mod:`ngc_ros.core.pending_futures` scores). The
futures do not depend on the bounds, so every tracker below is then replayed in numpy on
the same streams, each recording (and each 6-s segment of seconds 10-40 of the S11
takes, started afresh) from the checkpoint's offline multipliers at 0.9:

* the shipped tracker, ``log q[k, j] += r / sqrt(k) * (miss - 0.1)``;
* ``pooled``: ``log q[k, j] = log g[k] + log h[k, j]``, the step's factor ``g``
  following the share of the step's joints that missed, ``log g[k] += p / sqrt(k) *
  (mean_j miss - 0.1)`` (``|log g|`` at most a bound), and the joint's ``h`` following
  its own misses as the shipped tracker does, at rate ``r / sqrt(k)``.

``--current`` replays instead the shipped pair of rates with each update's miss judged
against the multiplier current when the step is scored rather than the one published with
the prediction (what a tracker without the delay's overshoot would do; coverage is still
that of the published radii).

``--converged`` replays only the shipped tracker on the S11 segments, started afresh on
each and running through the whole take, and prints how many segments each keeps within
0.03 at every step: how much of a short recording's miss is its start, how much the
sampling noise of a few seconds' estimate; and fixed multipliers chosen in hindsight per
take (each take covered at 0.9 exactly), what a bound without adaptation could at best
give.

Printed per tracker: the share of S11 (segment, step) cells and of real recordings whose
coverage after a 1-s warm-up is within 0.03 of 0.9 at every step, the mean radius at 40
and 400 ms, and the 400 ms coverage of the joints moving faster than 0.5 m/s.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from ngc_ros.core.online_bounds import spread_scale
from ngc_ros.core.predictor_core import CoreConfig, PredictorCore
from ngc_ros.data.real_sensors import load_real_sensors
from ngc_ros.data.sensor_noise import kinect_like_stream
from ngc_ros.evaluation.bound_benchmark import with_doubled_noise
from ngc_ros.evaluation.checkpoint import load_runner
from ngc_ros.evaluation.people_benchmark import subject_clips
from ngc_ros.evaluation.stream_scoring import START_NS, prediction_target, stream_predictions

TARGET, WARMUP_S, MOVING_M_S, SEGMENT_S = 0.9, 1.0, 0.5, 6.0
#: (joint rate, pooled rate, bound of |log g|) replayed; pooled 0: the shipped tracker.
TRACKERS = ((0.3, 0.0, 0.0), (0.1, 0.0, 0.0),
            *((r, p, np.inf) for r in (0.1, 0.05) for p in (0.3, 1.0, 3.0)),
            *((0.0, p, np.inf) for p in (1.0, 3.0)),
            *((r, p, np.log(c)) for r in (0.3, 0.1) for p in (0.3, 1.0) for c in (2.0, 3.0)))
#: The tracker the node ships (``BoundSettings``' defaults, ``POOLED_BOUND``).
SHIPPED = (0.1, 0.3, np.log(2.0))
#: Replayed with ``--current``: the shipped pair, a fast shared factor, the old tracker.
CURRENT_TRACKERS = (SHIPPED, (0.1, 1.0, np.log(2.0)), (0.3, 0.0, 0.0))


def _collect_one(runner, name, stamps, frames, layout, up_axis='z') -> dict:
    core = PredictorCore(runner, CoreConfig(max_gap_s=0.5, input_layout=layout,
                                            up_axis=up_axis))
    stamps = np.asarray(stamps, dtype=np.float64)
    predictions = stream_predictions(core, stamps, frames)
    truth = core.model_joints(frames)
    tick_s = np.array([(p.stamp_ns - START_NS) * 1e-9 for p in predictions])
    futures, targets, oks, speeds, scored_at = [], [], [], [], []
    for p in predictions:
        target, ok = prediction_target(p, stamps, truth)
        futures.append(p.future), targets.append(target), oks.append(ok)
        speeds.append(np.linalg.norm(p.observed[-1] - p.observed[-2], axis=-1) / p.dt_s)
        due = (p.future_stamps_ns - START_NS) * 1e-9
        scored_at.append(np.searchsorted(tick_s, due - 1e-9, side='left'))
    errors = np.linalg.norm(np.array(futures) - np.array(targets), axis=-1)
    return {'name': name, 'tick_s': tick_s - tick_s[0], 'errors': errors,
            'ok': np.array(oks), 'speeds': np.array(speeds),
            'scored_at': np.array(scored_at)}


def collect(data_dir: Path, out: Path) -> None:
    """Stream every recording once and store what the trackers are replayed on."""
    runner = load_runner(None)
    streams = []
    for i, clip in enumerate(subject_clips(data_dir / 'h36m', 11)):
        end = min(len(clip.positions), int(40 * clip.fps))
        times, frames = kinect_like_stream(clip.positions[:end], clip.fps, 777 + i)
        streams.append(('s11', _collect_one(runner, clip.name, times, frames, 'ntu-25')))
        print(clip.name, len(streams[-1][1]['tick_s']), flush=True)
    for recording in load_real_sensors(data_dir / 'real_sensors'):
        for r in (recording, with_doubled_noise(recording)):
            streams.append(('real', _collect_one(runner, r.name, r.stamps_s, r.positions,
                                                 r.layout, r.up_axis)))
            print(r.name, len(streams[-1][1]['tick_s']), flush=True)
    arrays = {f'{k}_{i}': v for i, (kind, s) in enumerate(streams)
              for k, v in {**s, 'kind': kind}.items()}
    np.savez_compressed(out, count=len(streams), **arrays)


def load(path: Path) -> list[tuple[str, dict]]:
    data = np.load(path, allow_pickle=False)
    keys = ('name', 'tick_s', 'errors', 'ok', 'speeds', 'scored_at')
    return [(str(data[f'kind_{i}']), {k: data[f'{k}_{i}'] for k in keys})
            for i in range(int(data['count']))]


def replay(stream: dict, start: int, end: int, offline: np.ndarray, spread, rate: float,
           pooled: float, clip: float, current: bool = False) -> dict:
    """Ticks ``start:end`` of a stream from the offline multipliers; per step coverage and
    radius sums after the warm-up, and the moving joints' coverage at the last step.
    ``current``: a miss is judged against the multiplier at scoring time."""
    horizon, joints = offline.shape
    sqrt_k = np.sqrt(np.arange(1, horizon + 1))[:, None]
    alpha = 1 - TARGET
    log_h = np.log(offline).copy()
    log_g = np.zeros((horizon, 1))
    pending: dict[int, list[tuple[int, int]]] = {}
    radii_of, scale_of = {}, {}
    hits = np.zeros(horizon)
    scored = np.zeros(horizon)
    radius = np.zeros(horizon)
    tick_hits = np.zeros((end - start, horizon))
    tick_ok = np.zeros((end - start, horizon))
    moving_hits = moving_scored = 0.0
    t0 = stream['tick_s'][start]
    for t in range(start, end):
        for (u, k) in pending.pop(t, []):            # publication order, then step
            judged = (np.exp(log_h[k] + log_g[k]) * scale_of[u][k] if current
                      else radii_of[u][k])
            miss = stream['errors'][u, k] > judged
            log_h[k] += rate / sqrt_k[k] * (miss - alpha)
            log_g[k] = np.clip(log_g[k] + pooled / sqrt_k[k] * (miss.mean() - alpha),
                               -clip, clip)
        np.maximum(log_h, np.log(1e-3), out=log_h)
        scale = spread_scale(stream['speeds'][t], spread)
        radii = np.exp(log_h + log_g) * scale
        radii_of[t], scale_of[t] = radii, scale
        for k in range(horizon):
            at = int(stream['scored_at'][t, k])
            if stream['ok'][t, k] and at < end:
                pending.setdefault(max(at, t + 1), []).append((t, k))
        ok = stream['ok'][t]
        covered = stream['errors'][t] <= radii
        tick_hits[t - start], tick_ok[t - start] = ok * covered.mean(axis=1), ok
        if stream['tick_s'][t] - t0 >= WARMUP_S:
            hits += ok * covered.mean(axis=1)
            scored += ok
            radius += ok * radii.mean(axis=1)
            moving = stream['speeds'][t] > MOVING_M_S
            if ok[-1] and moving.any():
                moving_hits += covered[-1, moving].sum()
                moving_scored += moving.sum()
    with np.errstate(invalid='ignore'):
        return {'coverage': hits / scored, 'radius': radius / scored, 'scored': scored,
                'hits': hits, 'radius_sum': radius, 'moving': (moving_hits, moving_scored),
                'tick_hits': tick_hits, 'tick_ok': tick_ok}


def segments(stream: dict) -> list[tuple[int, int]]:
    """Seconds 10-40 of an S11 stream cut into 6-s (start, end) tick ranges."""
    t = stream['tick_s']
    edges = np.arange(10.0, min(40.0, t[-1]) - SEGMENT_S + 1e-9, SEGMENT_S)
    return [(int(np.searchsorted(t, a)), int(np.searchsorted(t, a + SEGMENT_S)))
            for a in edges]


def summary(results: list[dict]) -> tuple[float, np.ndarray, float]:
    within = [bool(np.all(np.abs(r['coverage'] - TARGET) <= 0.03)) for r in results]
    radius = sum(r['radius_sum'] for r in results) / sum(r['scored'] for r in results)
    moving = sum(r['moving'][0] for r in results) / max(sum(r['moving'][1] for r in results), 1)
    return float(np.mean(within)), radius, moving


def study(path: Path, current: bool = False) -> None:
    runner = load_runner(None)
    meta = runner.meta
    levels = list(meta.bound_levels)
    offline = np.asarray(meta.bound_radii)[levels.index(TARGET)]
    spread = meta.bound_spread
    streams = load(path)
    trackers = CURRENT_TRACKERS if current else TRACKERS
    print('rate pooled clip | S11 6-s cells within | real within | mean r 40/400 mm (S11) '
          '| real r 40/400 | moving cov 400 S11 / real')
    for rate, pooled, clip in trackers:
        cells, real = [], []
        for kind, s in streams:
            if kind == 's11':
                cells += [replay(s, a, b, offline, spread, rate, pooled, clip, current)
                          for a, b in segments(s)]
            else:
                real.append(replay(s, 0, len(s['tick_s']), offline, spread, rate, pooled,
                                   clip, current))
        cell_share = np.mean([np.abs(c['coverage'] - TARGET) <= 0.03 for c in cells])
        _, r_s11, m_s11 = summary(cells)
        within, r_real, m_real = summary(real)
        print(f'{rate:g} {pooled:g} {np.exp(clip):.3g}x | {100 * cell_share:.0f} % | '
              f'{round(within * len(real))}/{len(real)} | {1e3 * r_s11[0]:.0f}/'
              f'{1e3 * r_s11[-1]:.0f} | {1e3 * r_real[0]:.0f}/{1e3 * r_real[-1]:.0f} | '
              f'{m_s11:.3f} / {m_real:.3f}', flush=True)
        for s, r in zip([s for k, s in streams if k == 'real'], real, strict=True):
            print(f'    {s["name"]}: {r["coverage"].min():.3f}-{r["coverage"].max():.3f}')


def converged(path: Path) -> None:
    """The shipped tracker on the S11 segments two ways: started afresh on each (1-s
    warm-up, as the recordings are scored) and running through the whole take, the
    segment's coverage read off the ticks it holds (the tracker has already seen the
    take's first seconds). What the second misses of +-0.03 is the sampling noise of a
    6-s estimate, not the start. Then :func:`hindsight` on the same streams."""
    meta = load_runner(None).meta
    offline = np.asarray(meta.bound_radii)[list(meta.bound_levels).index(TARGET)]
    rate, pooled, clip = SHIPPED
    takes = [s for kind, s in load(path) if kind == 's11']
    afresh, through = [], []
    for s in takes:
        whole = replay(s, 0, len(s['tick_s']), offline, meta.bound_spread, rate, pooled, clip)
        for a, b in segments(s):
            afresh.append(replay(s, a, b, offline, meta.bound_spread, rate, pooled,
                                 clip)['coverage'])
            through.append(whole['tick_hits'][a:b].sum(0) / whole['tick_ok'][a:b].sum(0))
    print(f'shipped tracker {rate:g} / {pooled:g} / {np.exp(clip):.3g}x, {len(afresh)} S11 '
          f'segments of {SEGMENT_S:g} s | cells within 0.03 | segments within at every step')
    for label, cover in (('started afresh, 1-s warm-up', afresh),
                         ('running through the take', through)):
        within = np.abs(np.array(cover) - TARGET) <= 0.03
        print(f'{label} | {100 * within.mean():.0f} % | {100 * within.all(axis=1).mean():.0f} %'
              f' | coverage per segment, min-max over steps and segments '
              f'{np.min(cover):.3f}-{np.max(cover):.3f}')
    hindsight(takes, meta.bound_spread)


def hindsight(takes: list[dict], spread) -> None:
    """The best fixed multipliers in hindsight: per S11 take, step and joint the 0.9
    quantile of the take's own scores, so each take is covered at 0.9 exactly; printed,
    how many of its 6-s segments that keeps within 0.03 (what no adaptation gives)."""
    cover = []
    for s in takes:
        score = s['errors'] / spread_scale(s['speeds'], spread)          # (T, H, N)
        ok = s['ok']
        multipliers = np.stack([np.quantile(score[ok[:, k], k], TARGET, axis=0)
                                for k in range(score.shape[1])])
        covered = (score <= multipliers).mean(axis=2) * ok
        cover += [covered[a:b].sum(0) / ok[a:b].sum(0) for a, b in segments(s)]
    within = np.abs(np.array(cover) - TARGET) <= 0.03
    print(f'fixed multipliers in hindsight (each S11 take at 0.9), {len(cover)} segments of '
          f'{SEGMENT_S:g} s | {100 * within.mean():.0f} % of cells | '
          f'{100 * within.all(axis=1).mean():.0f} % of segments within 0.03 at every step | '
          f'coverage {np.min(cover):.3f}-{np.max(cover):.3f}')


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('data_dir', type=Path)
    parser.add_argument('streams', type=Path)
    parser.add_argument('--collect', action='store_true')
    parser.add_argument('--current', action='store_true')
    parser.add_argument('--converged', action='store_true')
    args = parser.parse_args()
    if args.collect:
        collect(args.data_dir, args.streams)
    if args.converged:
        converged(args.streams)
    else:
        study(args.streams, args.current)


if __name__ == '__main__':
    main()
