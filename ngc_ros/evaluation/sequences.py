"""The fixed test sequences of the published motion-prediction protocols.

H3.6M (Martinez et al. 2017, ``find_indices_srnn`` / ``get_batch_srnn``, which
reproduce the SRNN seeds of Jain et al.): subject 5, 25 fps, eight sequences
per action. One ``RandomState(1234567890)`` per action draws
``idx = randint(16, T - 150)`` alternately for subaction 1 and 2 (four each),
with ``T`` the downsampled length of that subaction; ``150`` is the fixed
prefix 50 + suffix 100, the same for short and long horizons. Sequence ``i``
uses subaction ``i % 2 + 1``, observes frames ``idx .. idx + 49`` and is
scored on the following ``target_length`` frames (10 short, 25 long).
(Descriptions of this as ``randint(16, T - source - target - 16)`` do not
match the code; the code is followed here.)

CMU (the scheme of Mao et al. 2019 on Li et al.'s test files, which the NGC
paper's CMU table compares with): every test file of an action, 25 fps, a fresh
``RandomState(1234567890)`` per file drawing eight ``idx = randint(0, T - 75)``
(fixed 50 + 25 frames); each observes ``idx .. idx + 49`` and is scored on the
following frames. Li et al.'s own code (which scored the Res-sup row) draws all
eight sequences of an action from ``{action}_1.txt`` with one such generator and
``randint(0, T - 50 - target)``: with the public release's one test file per action
and 25 predicted frames, the same eight sequences.

Horizons: predicted frame ``i`` (0-based) lies ``40 (i + 1)`` ms after the last
observed frame, and the reported 80, 160, 320, 400, 560, 1000 ms are indices
1, 3, 7, 9, 13, 24, as in every published table.
"""
from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ngc_ros.data.h36m import TEST_SUBJECT

SEED = 1234567890
SOURCE_LENGTH = 50
TARGET_LENGTHS = {'short': 10, 'long': 25}
SEQUENCES_PER_DRAW = 8
FRAME_PERIOD_MS = 40
HORIZONS_MS = (80, 160, 320, 400, 560, 1000)

#: H3.6M: frames kept before the first start (SRNN) and frames reserved after it.
H36M_MIN_START = 16
H36M_RESERVED = 150
#: CMU (Mao et al.): frames reserved after the start.
CMU_RESERVED = 75
#: Frames between the starts of the dense sequences (not a published protocol).
DENSE_STRIDE = 10


class SequenceTooShortError(ValueError):
    """A recording is too short for the protocol's fixed start-index draw."""


@dataclass(frozen=True)
class EvaluationSequences:
    """Observed and ground-truth future frames of one action's test sequences.

    ``observed`` is ``(B, 50, D)``, ``target`` ``(B, target_length, D)``;
    ``origins[i]`` is ``(recording key, index of the first observed frame)``.
    """

    observed: np.ndarray
    target: np.ndarray
    origins: tuple[tuple[Hashable, int], ...]


def horizon_frame(ms: int) -> int:
    """0-based index into the predicted frames of the horizon ``ms`` (80 ms -> 1)."""
    if ms % FRAME_PERIOD_MS or ms < FRAME_PERIOD_MS:
        raise ValueError(f'{ms} ms is not a positive multiple of the {FRAME_PERIOD_MS} ms period')
    return ms // FRAME_PERIOD_MS - 1


def horizons_within(target_length: int) -> tuple[int, ...]:
    """The reported horizons (ms) that ``target_length`` predicted frames cover."""
    return tuple(ms for ms in HORIZONS_MS if horizon_frame(ms) < target_length)


def _draw(rng: np.random.RandomState, low: int, high: int, what: str) -> int:
    """One ``rng.randint(low, high)``, with a clear error when the range is empty."""
    if high <= low:
        raise SequenceTooShortError(
            f'{what} is too short for the test protocol: start index range [{low}, {high}) '
            'is empty')
    return int(rng.randint(low, high))


def h36m_start_indices(length_sub1: int, length_sub2: int) -> list[tuple[int, int]]:
    """Martinez et al.'s eight ``(subaction, idx)`` draws for subactions of these lengths."""
    rng = np.random.RandomState(SEED)
    lengths = {1: length_sub1, 2: length_sub2}
    starts = []
    for i in range(SEQUENCES_PER_DRAW):
        subaction = i % 2 + 1
        what = f'subaction {subaction} ({lengths[subaction]} frames at 25 fps)'
        starts.append(
            (subaction, _draw(rng, H36M_MIN_START, lengths[subaction] - H36M_RESERVED, what)))
    return starts


def cmu_start_indices(length: int) -> list[int]:
    """Mao et al.'s eight start indices for one CMU test file of ``length`` frames."""
    rng = np.random.RandomState(SEED)
    return [_draw(rng, 0, length - CMU_RESERVED, f'a CMU file of {length} frames')
            for _ in range(SEQUENCES_PER_DRAW)]


def _cut(recordings: Mapping[Hashable, np.ndarray], starts: Sequence[tuple[Hashable, int]],
         target_length: int) -> EvaluationSequences:
    """Cut ``SOURCE_LENGTH + target_length`` frames at each ``(key, start)``."""
    windows = np.stack([recordings[key][start:start + SOURCE_LENGTH + target_length]
                        for key, start in starts])
    return EvaluationSequences(windows[:, :SOURCE_LENGTH], windows[:, SOURCE_LENGTH:],
                               tuple(starts))


def h36m_sequences(recordings: Mapping[tuple[int, str, int], np.ndarray], action: str,
                   target_length: int) -> EvaluationSequences:
    """The eight H3.6M test sequences of ``action`` from 25 fps subject-5 recordings."""
    if not 1 <= target_length <= H36M_RESERVED - SOURCE_LENGTH:
        raise ValueError(f'H3.6M target length must be 1..{H36M_RESERVED - SOURCE_LENGTH}, '
                         f'got {target_length}')
    keys = {sub: (TEST_SUBJECT, action, sub) for sub in (1, 2)}
    missing = [key for key in keys.values() if key not in recordings]
    if missing:
        raise ValueError(f'H3.6M test recordings {missing} were not loaded')
    try:
        draws = h36m_start_indices(len(recordings[keys[1]]), len(recordings[keys[2]]))
    except SequenceTooShortError as error:
        raise SequenceTooShortError(f'S{TEST_SUBJECT} {action}: {error}') from None
    return _cut(recordings, [(keys[sub], idx) for sub, idx in draws], target_length)


def _action_keys(recordings: Mapping[tuple[str, int], np.ndarray], action: str
                 ) -> list[tuple[str, int]]:
    """The loaded CMU recordings of ``action``, by increasing file number."""
    keys = sorted(key for key in recordings if key[0] == action)
    if not keys:
        raise ValueError(f'no CMU recordings of {action!r} were loaded')
    return keys


def cmu_sequences(recordings: Mapping[tuple[str, int], np.ndarray], action: str,
                  target_length: int) -> EvaluationSequences:
    """Eight CMU test sequences per test file of ``action`` (files by increasing number)."""
    if not 1 <= target_length <= CMU_RESERVED - SOURCE_LENGTH:
        raise ValueError(f'CMU target length must be 1..{CMU_RESERVED - SOURCE_LENGTH}, '
                         f'got {target_length}')
    keys = _action_keys(recordings, action)
    starts = []
    for key in keys:
        try:
            starts += [(key, idx) for idx in cmu_start_indices(len(recordings[key]))]
        except SequenceTooShortError as error:
            raise SequenceTooShortError(f'{key[0]}_{key[1]}.txt: {error}') from None
    return _cut(recordings, starts, target_length)


def dense_sequences(recordings: Mapping[Hashable, np.ndarray], keys: Sequence[Hashable],
                    target_length: int, stride: int = DENSE_STRIDE) -> EvaluationSequences:
    """Every ``stride``-th sequence of every recording of ``keys``: 50 observed frames and
    ``target_length`` scored, starting at 0, stride, 2 stride, ... while they fit.

    Not the literature's protocols (eight draws per file or per subaction) and not
    comparable with their tables: tens of sequences per file instead of eight, so that
    settings can be told apart by differences the eight draws cannot resolve.
    """
    if stride < 1:
        raise ValueError(f'stride must be >= 1, got {stride}')
    span = SOURCE_LENGTH + target_length
    starts = [(key, start) for key in keys
              for start in range(0, len(recordings[key]) - span + 1, stride)]
    if not starts:
        raise SequenceTooShortError(f'{", ".join(map(str, keys))}: no recording holds '
                                    f'{span} frames')
    return _cut(recordings, starts, target_length)


def cmu_dense_sequences(recordings: Mapping[tuple[str, int], np.ndarray], action: str,
                        target_length: int, stride: int = DENSE_STRIDE) -> EvaluationSequences:
    """:func:`dense_sequences` over every CMU file of ``action``."""
    return dense_sequences(recordings, _action_keys(recordings, action), target_length, stride)


def h36m_dense_sequences(recordings: Mapping[tuple[int, str, int], np.ndarray], action: str,
                         target_length: int, stride: int = DENSE_STRIDE
                         ) -> EvaluationSequences:
    """:func:`dense_sequences` over every loaded H3.6M recording of ``action`` (any subject
    and subaction, in key order): the held-out subject's error, to choose settings on,
    where a copy of the release may lack a subaction that the eight draws need."""
    keys = sorted(key for key in recordings if key[1] == action)
    if not keys:
        raise ValueError(f'no H3.6M recordings of {action!r} were loaded')
    return dense_sequences(recordings, keys, target_length, stride)
