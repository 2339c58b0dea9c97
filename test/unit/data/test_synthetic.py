"""Synthetic labelled motion: determinism, rigid bones, labels, and what each action does."""
from __future__ import annotations

import numpy as np
import pytest

from ngc_ros.data.layouts import get_layout
from ngc_ros.data.synthetic import (
    SYNTHETIC_CLASSES,
    SyntheticError,
    generate_dataset,
    generate_sequence,
)

NTU = get_layout('ntu-25')
PLAN = [('idle', 2.0), ('walk', 2.0), ('squat', 2.4), ('wave', 2.0)]


def test_same_seed_same_sequence_other_seed_other_sequence():
    first, again = generate_sequence(7, PLAN), generate_sequence(7, PLAN)
    assert np.array_equal(first.positions, again.positions)
    assert not np.allclose(first.positions, generate_sequence(8, PLAN).positions)
    data = generate_dataset(3, 3)
    assert np.array_equal(data[2].positions, generate_dataset(3, 3)[2].positions)
    assert not np.allclose(data[0].positions[:10], data[1].positions[:10])


def test_bone_lengths_stay_constant_and_feet_touch_the_floor():
    edges = np.array(NTU.edges())
    for sequence in generate_dataset(11, 4):
        lengths = np.linalg.norm(sequence.positions[:, edges[:, 0]]
                                 - sequence.positions[:, edges[:, 1]], axis=-1)
        np.testing.assert_allclose(lengths, lengths[:1].repeat(len(lengths), 0), atol=1e-9)
        thigh = sequence.positions[0, NTU.index('KneeLeft')] - sequence.positions[
            0, NTU.index('HipLeft')]
        assert 0.42 * 0.9 <= np.linalg.norm(thigh) <= 0.42 * 1.1  # rest length times body scale
        np.testing.assert_allclose(sequence.positions[..., 2].min(axis=1), 0.0, atol=1e-12)


def test_labels_switch_exactly_at_segment_boundaries():
    sequence = generate_sequence(1, PLAN, fps=25.0)
    walk, wave, squat, idle = (SYNTHETIC_CLASSES.index(a) for a in ('walk', 'wave', 'squat',
                                                                    'idle'))
    assert sequence.positions.shape == (210, 25, 3)
    assert sequence.labels.tolist() == [idle] * 50 + [walk] * 50 + [squat] * 60 + [wave] * 50
    assert sequence.class_names == SYNTHETIC_CLASSES and sequence.layout == 'ntu-25'
    assert generate_sequence(1, PLAN, fps=50.0).labels.shape == (420,)


def test_each_action_moves_the_body_as_named():
    positions = generate_sequence(5, PLAN).positions
    idle, walk, squat, wave = (slice(5, 40), slice(60, 90), slice(110, 150), slice(170, 205))
    root = positions[:, NTU.root, :2]
    travel = {name: np.linalg.norm(root[s.stop] - root[s.start]) for name, s in
              (('idle', idle), ('walk', walk))}
    assert travel['walk'] > 0.6 and travel['idle'] < 0.05
    head = positions[:, NTU.index('Head'), 2]
    assert head[squat].min() < head[idle].min() - 0.15
    hands = positions[:, [NTU.index('HandLeft'), NTU.index('HandRight')], 2].max(axis=1)
    assert (hands[wave] > head[wave]).mean() > 0.9
    assert (hands[idle] < head[idle] - 0.5).all()


def test_bad_requests_are_refused():
    with pytest.raises(SyntheticError, match='ntu-25'):
        generate_sequence(0, layout='h36m-17')
    with pytest.raises(SyntheticError, match='dance'):
        generate_sequence(0, [('dance', 2.0)])
    with pytest.raises(SyntheticError, match='seconds'):
        generate_sequence(0, [('walk', 0.001)])
