"""Replay scores the published labels against ground truth mapped through the taxonomy."""
from __future__ import annotations

import numpy as np
import pytest

from ngc_ros.bags.replay_summary import ReplaySummary, print_summary
from ngc_ros.bags.truth_labels import truth_class
from ngc_ros.data.taxonomy import CLASSES as CLASSES_OF_TAXONOMY
from ngc_ros.data.taxonomy import TAXONOMY, UNKNOWN

CLASSES = ('walking', 'running', 'still')
SMALL_TAXONOMY = {'walking': ('walk', 'walkingdog'), 'running': ('run',)}
S = 1_000_000_000


def summary(taxonomy=SMALL_TAXONOMY, classes=CLASSES) -> ReplaySummary:
    return ReplaySummary(horizon_s=np.array([0.04]), class_names=classes, layout='ntu-25',
                         taxonomy=dict(taxonomy))


@pytest.mark.parametrize(('label', 'taxonomy', 'expected'), [
    ('walk', SMALL_TAXONOMY, 'walking'),
    ('walkingdog', SMALL_TAXONOMY, 'walking'),
    ('walking', SMALL_TAXONOMY, 'walking'),   # already a class
    ('still', {}, 'still'),                   # a class, no taxonomy needed
    ('walk', {}, None),                       # an old checkpoint: its own labels only
    ('basketball', SMALL_TAXONOMY, None),     # in no class
    ('hop', TAXONOMY, 'jumping'),
])
def test_a_true_label_denotes_a_class_through_the_taxonomy(label, taxonomy, expected):
    assert truth_class(label, CLASSES + ('jumping',), taxonomy, 'classes') == expected


@pytest.mark.parametrize(('label', 'expected'), [
    ('directions', 'standing'), ('posing', 'standing'), ('still', 'standing'),
    ('walk', 'walking'), ('sittingdown', 'sitting_down'), ('nothing', None)])
def test_the_controller_set_publishes_a_person_upright_in_place_as_standing(label, expected):
    assert truth_class(label, CLASSES_OF_TAXONOMY, TAXONOMY) == expected
    assert truth_class(label, CLASSES_OF_TAXONOMY, TAXONOMY, 'controller') == expected


def test_a_summary_scores_in_its_label_set():
    """Truth 'directions' (gesturing) agrees with a published 'standing' in the controller
    set, and only with 'gesturing' in the classes set."""
    for label_set, agreeing in (('controller', 'standing'), ('classes', 'gesturing')):
        s = ReplaySummary(horizon_s=np.array([0.04]), class_names=CLASSES_OF_TAXONOMY,
                          layout='ntu-25', taxonomy=dict(TAXONOMY), label_set=label_set)
        s.note_truth(1 * S, 'directions')
        for k, label in enumerate((agreeing, 'walking', agreeing, agreeing)):
            s.note_prediction(2 * S + k, 0, label)
        assert s.agreement() == pytest.approx(0.75)


def test_walk_ground_truth_and_walking_output_agree_fully(capsys):
    s = summary()
    s.note_truth(0, 'walk')
    for k in range(1, 4):
        s.note_prediction(k * S, 0, 'walking')
    assert s.agreement() == 1.0
    print_summary(s, 'out')
    out = capsys.readouterr().out
    assert 'walking (walk)' in out and 'agreement with ground truth: 100.0% of 3 ticks' in out


def test_a_truth_outside_the_taxonomy_is_not_comparable(capsys):
    s = summary()
    s.note_truth(0, 'basketball')
    s.note_prediction(S, 0, 'walking')
    assert s.agreement() is None
    print_summary(s, 'out')
    assert 'agreement with ground truth: not comparable' in capsys.readouterr().out


def test_unknown_is_a_miss_and_ticks_without_a_true_class_are_not_scored():
    s = summary()
    s.note_prediction(S // 2, 0, 'walking')       # before any ground truth
    s.note_truth(S, 'walk')
    for k, label in enumerate(['walking', UNKNOWN, 'walking', 'running'], start=1):
        s.note_prediction(S + k, 0, label)
    s.note_truth(2 * S, 'basketball')             # maps onto no class
    s.note_prediction(2 * S + 1, 0, 'walking')
    assert s.compared_ticks() == [('walking', 'walking'), (UNKNOWN, 'walking'),
                                  ('walking', 'walking'), ('running', 'walking')]
    assert s.agreement() == pytest.approx(0.5)


def test_label_changes_per_minute_of_bag_time(capsys):
    s = summary()
    s.note_frame(0)
    for k, label in enumerate(['walking', 'walking', 'running', 'running', 'walking']):
        s.note_prediction(k * S, 0, label)
    s.note_frame(30 * S)                          # 30 s of bag time
    assert s.label_changes(0) == 2 and s.label_changes(1) == 0
    print_summary(s, 'out')
    assert 'label changes: 2, 4.0 per minute' in capsys.readouterr().out
