"""Seed-to-seed spread of Table III cells, from one `evaluate --json` record of several runs.

    python docs/runs/cmu_refit/seed_spread.py RECORD.json [MODEL ...]

Prints, per action (and the average over actions) and horizon, the mean over the
named runs (all of them if none is named) and their range, as a Markdown table: how
far the same recipe moves a cell when only the seed changes, the yardstick for any
difference between recipes on the same eight test sequences per action.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np


def spread_table(record: dict, models: list[str]) -> str:
    """Markdown rows ``action | mean (min–max)`` per horizon over the chosen runs."""
    runs = [r for r in record['runs'] if not models or r['model'] in models]
    if len(runs) < 2:
        raise SystemExit(f'need two or more runs, found {[r["model"] for r in runs]}')
    horizons = [str(ms) for ms in runs[0]['horizons_ms']]
    rows = {action: [[r['results'][action][ms] for ms in horizons] for r in runs]
            for action in runs[0]['results']}
    rows['average'] = [[r['average'][ms] for ms in horizons] for r in runs]
    lines = [f'{len(runs)} runs: {", ".join(r["model"] for r in runs)}', '',
             '| action | ' + ' | '.join(f'{ms} ms' for ms in horizons) + ' |',
             '|---|' + '---:|' * len(horizons)]
    for action, values in rows.items():
        v = np.asarray(values)
        cells = [f'{m:.2f} ({lo:.2f}–{hi:.2f})'
                 for m, lo, hi in zip(v.mean(0), v.min(0), v.max(0), strict=True)]
        lines.append(f'| {action} | ' + ' | '.join(cells) + ' |')
    return '\n'.join(lines)


if __name__ == '__main__':
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    print(spread_table(json.loads(Path(sys.argv[1]).read_text()), sys.argv[2:]))
