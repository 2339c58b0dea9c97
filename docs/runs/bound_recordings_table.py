"""The per-recording coverage table of ``docs/bounds.md`` from an ``evaluate --json`` record.

    .venv/bin/python docs/runs/bound_recordings_table.py docs/runs/default_bounds.json

Reads the ``bounds`` part of the record (``evaluate --dataset h36m-cmu-positions ...
--json``, or ``docs/runs/default_bounds.json``, which is that part alone) and prints, per
recording after its warm-up, the ticks scored, the offline coverage (mean over steps),
the online coverage (min-max over steps) and whether the online coverage is within 0.03
of the target at every step. The H3.6M S5 takes are one row per condition (their range),
as in ``docs/bounds.md``.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

TOLERANCE = 0.03


def row(name: str, records: list[dict], joints: int = 25) -> str:
    """One markdown row over ``records`` (each a recording's ``after_warmup`` with its
    target)."""
    ticks = [r['after_warmup']['scored'][0] // joints for r in records]
    # (a step no tick of a short recording reached is NaN: left out)
    offline = np.mean([np.nanmean(r['after_warmup']['offline_coverage']) for r in records])
    online = np.concatenate([r['after_warmup']['online_coverage'] for r in records]
                            ).astype(float)
    within = all(np.all(np.abs(np.asarray(r['after_warmup']['online_coverage'], dtype=float)
                               - r['target']) <= TOLERANCE) for r in records)
    span = f'{min(ticks)}-{max(ticks)}' if len(records) > 1 else str(ticks[0])
    return (f'| {name} | {span} | {offline:.3f} | '
            f'{np.nanmin(online):.3f}-{np.nanmax(online):.3f} | '
            f'{"all" if within and len(records) > 1 else "yes" if within else "**no**"} |')


def main() -> None:
    record = json.loads(Path(sys.argv[1]).read_text())
    print('| recording | ticks after warm-up | offline coverage (mean over steps) | '
          'online coverage, min-max over steps | within ±0.03 at every step |')
    print('|---|---:|---:|---:|---|')
    for data in record['bounds']:
        recordings = data['recordings']
        if data['name'].startswith('H3.6M S5'):
            print(row(f'{data["name"]}: {len(recordings)} takes', list(recordings.values())))
            continue
        for name, recording in recordings.items():
            print(row(name, [recording]))


if __name__ == '__main__':
    main()
