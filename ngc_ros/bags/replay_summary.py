"""What an offline replay did, and its printed report.

Counts frames and ticks, messages skipped because their payload did not deserialise,
rejected frames per reason, buffer resets, the action timeline per body (only the
changes, and how many per minute of bag time: what a controller acting on the label
would have to follow), the ground-truth timeline and the agreement with it when the bag
carries one, the prediction error per horizon step, and the throughput.

Ground truth is compared in the model's vocabulary: each true label is mapped through
the checkpoint's taxonomy (:func:`ngc_ros.bags.truth_labels.truth_class`), so a bag's
``walk`` is scored against ``walking``; a published ``unknown`` counts as a miss.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ngc_ros.bags.truth_labels import truth_class

#: The message work's stages, in the order a message meets them: its payload decoded,
#: its frames pushed and the window prepared (``begin``), the tick ended from the
#: network's answer (``end``), the output messages encoded, and written to the bag.
STAGES = ('decode', 'push and prepare', 'finish', 'encode', 'write')

#: Horizons the paper's tables report (ms); the summary shows the nearest steps.
PAPER_HORIZONS_MS = (80, 160, 320, 400, 560, 1000)
ALL_HORIZONS_UP_TO = 8


@dataclass
class ReplaySummary:
    """Counters and timelines of one replay; `finish()` of the replay fills the rest."""

    horizon_s: np.ndarray
    class_names: tuple[str, ...]
    layout: str
    """The model's joint layout, which the predictions are in."""
    taxonomy: dict[str, tuple[str, ...]] = field(default_factory=dict)
    """The checkpoint's taxonomy, which maps ground-truth labels onto the classes."""
    label_set: str = 'controller'
    """The node's ``label_set``: the labels the classes are published as."""
    frames: int = 0
    undecodable: int = 0
    """Messages skipped because their payload did not deserialise (not in `frames`)."""
    accepted: int = 0
    ticks: int = 0
    non_finite: int = 0
    rejected: Counter = field(default_factory=Counter)
    resets: Counter = field(default_factory=Counter)
    body_issues: Counter = field(default_factory=Counter)
    timeline: dict[int, list[tuple[int, str]]] = field(default_factory=dict)
    truth: list[tuple[int, str]] = field(default_factory=list)
    predicted: list[tuple[int, str]] = field(default_factory=list)
    first_ns: int | None = None
    last_ns: int | None = None
    error_m: np.ndarray = field(default_factory=lambda: np.zeros(0))
    error_counts: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    wall_s: float = 0.0
    network_s: float = 0.0
    """Wall time of the network calls within `wall_s` (the rest is the message work)."""
    stage_s: Counter = field(default_factory=Counter)
    """Wall time of the message work's stages (:data:`STAGES`) within `wall_s`; what
    neither they nor the network account for is reading the bag and the loop itself."""

    def _seen(self, stamp_ns: int) -> None:
        self.first_ns = stamp_ns if self.first_ns is None else self.first_ns
        self.last_ns = stamp_ns

    def note_frame(self, stamp_ns: int) -> None:
        """Count an input message received at bag time `stamp_ns`."""
        self._seen(stamp_ns)
        self.frames += 1

    def note_prediction(self, stamp_ns: int, body_id: int, label: str) -> None:
        """Count a tick and extend the body's timeline when its label changes."""
        self.ticks += 1
        self.predicted.append((stamp_ns, label))
        changes = self.timeline.setdefault(body_id, [])
        if not changes or changes[-1][1] != label:
            changes.append((stamp_ns, label))

    def note_truth(self, stamp_ns: int, label: str) -> None:
        """Extend the ground-truth timeline when the true label changes."""
        self._seen(stamp_ns)
        if not self.truth or self.truth[-1][1] != label:
            self.truth.append((stamp_ns, label))

    def truth_class(self, label: str) -> str | None:
        """The model class a ground-truth label denotes (None: none of them)."""
        return truth_class(label, self.class_names, self.taxonomy, self.label_set)

    def compared_ticks(self) -> list[tuple[str, str]]:
        """(published label, true class) of each tick with a true class in force at its
        stamp: ticks before the first true label, or under one that maps onto no class,
        cannot be scored."""
        truth_stamps = np.array([stamp for stamp, _ in self.truth])
        truth_classes = [self.truth_class(label) for _, label in self.truth]
        pairs = []
        for stamp, label in self.predicted:
            index = int(np.searchsorted(truth_stamps, stamp, side='right')) - 1
            if index >= 0 and truth_classes[index] is not None:
                pairs.append((label, truth_classes[index]))
        return pairs

    def agreement(self) -> float | None:
        """Share of the compared ticks whose label is the true class in force at their stamp.

        None when no tick can be compared (no ground truth, or none of its labels maps
        onto one of the model's classes: the vocabularies cannot be compared).
        """
        pairs = self.compared_ticks()
        if not pairs:
            return None
        return sum(label == true for label, true in pairs) / len(pairs)

    def label_changes(self, body_id: int) -> int:
        """How often the body's published label changed."""
        return max(len(self.timeline.get(body_id, [])) - 1, 0)


def _counts(counter: Counter) -> str:
    return ', '.join(f'{k} {v}' for k, v in sorted(counter.items()) if v) or 'none'


def _shown_steps(horizon_s: np.ndarray) -> list[int]:
    """Horizon steps to print: all of a short horizon, else those nearest the paper's."""
    if len(horizon_s) <= ALL_HORIZONS_UP_TO:
        return list(range(len(horizon_s)))
    dt = horizon_s[0]
    steps = {int(np.argmin(np.abs(horizon_s - ms / 1000))) for ms in PAPER_HORIZONS_MS
             if ms / 1000 <= horizon_s[-1] + dt / 2}
    return sorted(steps | {len(horizon_s) - 1})


def _timeline(changes: list[tuple[int, str]], origin_ns: int) -> str:
    return '\n'.join(f'  {(stamp - origin_ns) / 1e9:8.2f} s  {label}' for stamp, label in changes)


def _as_class(label: str, name: str | None) -> str:
    """A true label as the summary shows it: its class, and the bag's label if it differs."""
    if name is None:
        return f'{label} (no class of the model)'
    return name if name == label else f'{name} ({label})'


def print_summary(summary: ReplaySummary, output: str | Path) -> None:
    """Print the report of a finished replay."""
    span_s = ((summary.last_ns - summary.first_ns) / 1e9
              if summary.first_ns is not None else 0.0)
    wall = max(summary.wall_s, 1e-9)
    print(f'replayed {summary.frames} frames ({span_s:.1f} s of bag time) in '
          f'{summary.wall_s:.2f} s: {summary.frames / wall:.0f} frames/s, '
          f'{span_s / wall:.1f}x real time')
    print(f'  accepted {summary.accepted}; rejected: {_counts(summary.rejected)}; '
          f'buffer resets: {_counts(summary.resets)}')
    if summary.undecodable:
        print(f'  skipped as undecodable: {summary.undecodable} messages')
    if summary.body_issues:
        print(f'  bodies left out: {_counts(summary.body_issues)}')
    print(f'  ticks with predictions written: {summary.ticks}; withheld as non-finite: '
          f'{summary.non_finite}')
    origin = summary.first_ns or 0
    for body, changes in sorted(summary.timeline.items()):
        print(f'action timeline, body {body} (seconds from the first frame):')
        print(_timeline(changes, origin))
        count = summary.label_changes(body)
        per_minute = f', {count / span_s * 60:.1f} per minute' if span_s > 0 else ''
        print(f'  label changes: {count}{per_minute}')
    if summary.truth:
        print('ground truth:')
        print(_timeline([(stamp, _as_class(label, summary.truth_class(label)))
                         for stamp, label in summary.truth], origin))
        agreement = summary.agreement()
        print('  agreement with ground truth: ' + (
            f'{agreement:.1%} of {len(summary.compared_ticks())} ticks' if agreement is not None
            else 'not comparable (no true label maps onto one of the model\'s classes)'))
    steps = _shown_steps(summary.horizon_s)
    if len(summary.error_counts) and summary.error_counts.any():
        print("prediction error against the bag's own later frames (mean per joint):")
        print('  horizon ms ' + ''.join(f'{summary.horizon_s[k] * 1000:8.0f}' for k in steps))
        print('  error mm   ' + ''.join(f'{summary.error_m[k] * 1000:8.1f}' for k in steps))
        print('  scored     ' + ''.join(f'{summary.error_counts[k]:8d}' for k in steps))
    print(f'wrote {output}')
