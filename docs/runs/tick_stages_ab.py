"""Session 23's A/B of the work around the network in a core tick: before and after the
frame buffer and the pending predictions kept their rows stacked (``core/stacked_rows.py``).

    .venv/bin/python docs/runs/tick_stages_ab.py [BEFORE] > docs/runs/tick_stages_ab.txt

BEFORE (default a31e7ef, the last commit before) is unpacked from git into a temporary
folder; each round runs one process per checkout and input rate, alternating, each
timing the shipped default model's core ticks with that checkout's own ``measure_ticks``
(push, prepare, network, finish; one thread, 300 ticks after 300 of warm-up). This
machine's speed drifts by up to 1.5x between processes (the network itself, the same
code in both, is seen at 2.4-3.8 ms), so each stage is compared as a multiple of the
network's time in the same process, where the drift cancels.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tarfile
import tempfile
from io import BytesIO
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
RATES_HZ = (30.0, 500.0)
ROUNDS, WARMUP, TICKS = 4, 300, 300
AROUND = ('push', 'prepare', 'finish')


def measure(rate_hz: float) -> dict[str, float]:
    """Stage medians (ms) of this process's checkout (run in a child process)."""
    from ngc_ros.bench.core_ticks import measure_ticks
    from ngc_ros.bench.shapes import skeleton_motion
    from ngc_ros.core.predictor_core import PredictorCore
    from ngc_ros.core.thread_pools import compute_threads
    from ngc_ros.model.runner import ModelRunner
    core = PredictorCore(ModelRunner.from_checkpoint(None, 'float32', threads=1))
    with compute_threads(1):
        times = measure_ticks(core, skeleton_motion(25, rate_hz), TICKS, WARMUP, 600.0,
                              rate_hz)
    return {**times.stage_p50_ms, 'tick': times.wall.p50_ms}


def child(tree: Path, rate_hz: float) -> dict[str, float]:
    """``measure`` in a fresh process importing ``tree``'s package."""
    env = {**os.environ, 'PYTHONPATH': str(tree), 'OMP_NUM_THREADS': '1'}
    out = subprocess.run([sys.executable, __file__, '--measure', str(rate_hz)], env=env,
                         cwd=tree, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def unpack(revision: str, into: Path) -> Path:
    """The tracked files of ``revision`` under ``into``."""
    archive = subprocess.run(['git', '-C', str(REPO), 'archive', revision], check=True,
                             capture_output=True).stdout
    with tarfile.open(fileobj=BytesIO(archive)) as tar:
        tar.extractall(into, filter='data')
    return into


def main() -> None:
    before_rev = sys.argv[1] if len(sys.argv) > 1 else 'a31e7ef'
    head = subprocess.run(['git', '-C', str(REPO), 'rev-parse', '--short', 'HEAD'],
                          check=True, capture_output=True, text=True).stdout.strip()
    with tempfile.TemporaryDirectory() as tmp:
        trees = {before_rev: unpack(before_rev, Path(tmp)), head: REPO}
        rows = {(name, rate): [] for name in trees for rate in RATES_HZ}
        print(f'# {" ".join(sys.argv)}; before {before_rev}, after {head} (HEAD); '
              f'{os.uname().nodename}, {os.cpu_count()} cores')
        print('# round | checkout | rate (Hz) | push / prepare / network / finish / tick '
              'p50 (ms) | push+prepare+finish over network')
        for round_ in range(ROUNDS):
            for name, tree in trees.items():
                for rate in RATES_HZ:
                    stages = child(tree, rate)
                    around = sum(stages[k] for k in AROUND) / stages['network']
                    rows[(name, rate)].append({**stages, 'around': around})
                    cells = ' / '.join(f'{stages[k]:.3f}' for k in
                                       ('push', 'prepare', 'network', 'finish', 'tick'))
                    print(f'{round_} | {name} | {rate:.0f} | {cells} | {around:.3f}',
                          flush=True)
    print('\n| rate | checkout | push / network | prepare / network | finish / network | '
          'all three / network (median of rounds) |')
    print('|---:|---|---:|---:|---:|---:|')
    for rate in RATES_HZ:
        for name in trees:
            runs = rows[(name, rate)]
            ratios = [np.median([r[k] / r['network'] for r in runs]) for k in AROUND]
            around = np.median([r['around'] for r in runs])
            print(f'| {rate:.0f} Hz | {name} | ' + ' | '.join(f'{x:.3f}' for x in ratios)
                  + f' | {around:.3f} |')


if __name__ == '__main__':
    if sys.argv[1:2] == ['--measure']:
        print(json.dumps(measure(float(sys.argv[2]))))
    else:
        main()
