"""Text tables in the paper's layout and the JSON records of evaluation runs.

Motion tables follow Tables I-II of the paper: actions as column groups,
horizons (ms) as sub-columns, one row per model; wide tables are split into
blocks of a few actions, with the average over actions as the last group.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from ngc_ros.evaluation.motion import ErrorTable, MotionResults, mean_over_actions
from ngc_ros.evaluation.published import AVERAGE

_CELL = 7


def _block(title: str, rows: Sequence[tuple[str, ErrorTable]], groups: Sequence[str],
           horizons_ms: Sequence[int]) -> list[str]:
    """Lines of one table block: a header with group names, one with horizons, the rows."""
    width = max(len(title), len('Milliseconds'), *(len(name) for name, _ in rows))
    group_width = _CELL * len(horizons_ms)
    header = [f'{title:<{width}}'] + [f'{group:^{group_width}.{group_width}}' for group in groups]
    sub = [f'{"Milliseconds":<{width}}'] + [
        ''.join(f'{ms:>{_CELL}}' for ms in horizons_ms) for _ in groups]
    lines = [' | '.join(header), ' | '.join(sub)]
    lines.append('-' * len(lines[-1]))
    for name, table in rows:
        cells = [''.join(f'{table[group][ms]:>{_CELL}.3f}' for ms in horizons_ms)
                 for group in groups]
        lines.append(' | '.join([f'{name:<{width}}', *cells]))
    return [line.rstrip() for line in lines]


def format_motion_table(rows: Sequence[tuple[str, ErrorTable]], horizons_ms: Sequence[int],
                        actions_per_block: int = 4) -> str:
    """The paper-style table of per-action errors, one row per ``(model name, errors)``."""
    actions = list(rows[0][1])
    rows = [(name, {**table, AVERAGE: mean_over_actions(table, horizons_ms)})
            for name, table in rows]
    blocks = [actions[i:i + actions_per_block] for i in range(0, len(actions), actions_per_block)]
    blocks[-1].append(AVERAGE)
    return '\n\n'.join('\n'.join(_block('Motion', rows, groups, horizons_ms))
                       for groups in blocks)


def format_accuracy_table(rows: Sequence[tuple[str, Mapping[str, float]]]) -> str:
    """Recognition accuracy per protocol (percent), one row per ``(model name, accuracies)``."""
    protocols = list(rows[0][1])
    width = max(len('Model'), *(len(name) for name, _ in rows))
    lines = [' | '.join([f'{"Model":<{width}}', *(f'{p:>8}' for p in protocols)])]
    lines.append('-' * len(lines[0]))
    for name, accuracies in rows:
        lines.append(' | '.join([f'{name:<{width}}',
                                 *(f'{100 * accuracies[p]:>7.2f}%' for p in protocols)]))
    return '\n'.join(lines)


def motion_record(results: MotionResults, metric: str) -> dict[str, Any]:
    """JSON-ready record of one metric of a motion benchmark run (horizon keys as strings)."""
    def by_ms(row: Mapping[int, float]) -> dict[str, float]:
        return {str(ms): row[ms] for ms in results.horizons_ms}

    return {
        'dataset': results.dataset,
        'model': results.model,
        'metric': metric,
        'horizons_ms': list(results.horizons_ms),
        'results': {action: by_ms(row) for action, row in results.table(metric).items()},
        'average': by_ms(results.average(metric)),
        'sequences': {
            action: [{'recording': list(key), 'start': start, 'errors': by_ms(row)}
                     for (key, start), row in zip(results.origins[action], rows, strict=True)]
            for action, rows in results.sequence_errors.get(metric, {}).items()},
    }


def accuracy_record(model: str, accuracies: Mapping[str, float],
                    counts: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """JSON-ready record of an NTU run: top-1 accuracy (fraction) per protocol.

    ``counts`` (e.g. the samples scored per protocol and those left out) join the
    record as they are, so that a reader can tell which test set the accuracy is of.
    """
    return {'dataset': 'ntu', 'model': model, 'metric': 'top1_accuracy',
            'results': dict(accuracies), **(counts or {})}


def _markdown_row(name: str, row: Mapping[int, float], horizons_ms: Sequence[int],
                  best: Mapping[int, float]) -> str:
    """One markdown table row; the best measured value of each column in bold."""
    cells = []
    for ms in horizons_ms:
        if ms not in row:
            cells.append('–')
        elif best.get(ms) == row[ms]:
            cells.append(f'**{row[ms]:.2f}**')
        else:
            cells.append(f'{row[ms]:.2f}')
    return f'| {name} | ' + ' | '.join(cells) + ' |'


def format_markdown_comparison(results: Sequence[MotionResults], metric: str,
                               published: Mapping[str, Mapping[str, Mapping[int, float]]]
                               ) -> str:
    """Markdown: one table per action (measured rows, then published rows), then the averages.

    ``published`` maps an action to ``{row name: {ms: value}}`` (rows a paper
    reports; under :data:`~ngc_ros.evaluation.published.AVERAGE`, rows set beside the
    averages); bold marks the best of all rows in each column.
    """
    horizons = results[0].horizons_ms
    header = '| model | ' + ' | '.join(f'{ms} ms' for ms in horizons) + ' |'
    rule = '|---|' + '---:|' * len(horizons)
    sections = []
    for action in results[0].table(metric):
        rows = [(r.model, r.table(metric)[action]) for r in results]
        rows += list(published.get(action, {}).items())
        best = {ms: min(row[ms] for _, row in rows if ms in row) for ms in horizons}
        lines = [f'### {action}', '', header, rule]
        lines += [_markdown_row(name, row, horizons, best) for name, row in rows]
        sections.append('\n'.join(lines))
    average = [(r.model, r.average(metric)) for r in results]
    average += list(published.get(AVERAGE, {}).items())
    best = {ms: min(row[ms] for _, row in average if ms in row) for ms in horizons}
    lines = ['### average over these actions', '', header, rule]
    lines += [_markdown_row(name, row, horizons, best) for name, row in average]
    ratios = ratio_lines(results, metric, published.get(AVERAGE, {}))
    if ratios:
        lines += ['', *(f'- {line}' for line in ratios)]
    sections.append('\n'.join(lines))
    return '\n\n'.join(sections) + '\n'


def ratio_lines(results: Sequence[MotionResults], metric: str,
                published_average: Mapping[str, Mapping[int, float]]) -> list[str]:
    """Per measured model and published average row (e.g. Table IV's lambda = 0.4): the
    model's average over the row's, per horizon and their mean, one line each."""
    lines = []
    averages = [(result, result.average(metric)) for result in results]
    for row_name, row in published_average.items():
        for result, mine in averages:
            ratios = [mine[ms] / row[ms] for ms in result.horizons_ms if ms in row and row[ms]]
            if ratios:
                lines.append(f'{result.model} / {row_name}: mean {sum(ratios) / len(ratios):.2f}'
                             f' ({" / ".join(f"{r:.2f}" for r in ratios)})')
    return lines
