"""The label sets: which label each class of a model is published as."""
from __future__ import annotations

import numpy as np
import pytest

from ngc_ros.data.taxonomy import CLASSES, IN_PLACE, LABEL_SETS, label_of_classes, published_label
from ngc_ros.evaluation.cmu_recognition import RecognitionResults


def test_the_controller_set_merges_exactly_the_in_place_classes():
    labels = label_of_classes(CLASSES, 'controller')
    merged = {c for c, label in zip(CLASSES, labels, strict=True) if label != c}
    assert merged == set(IN_PLACE) - {'standing'} and set(IN_PLACE) <= set(CLASSES)
    assert {label for c, label in zip(CLASSES, labels, strict=True) if c in IN_PLACE} == {
        'standing'}
    assert label_of_classes(CLASSES, 'classes') == CLASSES


def test_a_model_of_other_classes_keeps_its_names():
    cmu = ('walking', 'basketball', 'directing_traffic', 'washwindow')
    assert all(label_of_classes(cmu, s) == cmu for s in LABEL_SETS)


def test_an_unknown_label_set_is_refused_by_name():
    with pytest.raises(ValueError, match="'coarse' is not one of controller, classes"):
        published_label('still', 'coarse')


def test_recognition_in_the_controller_set_counts_in_place_confusions_as_right():
    """Rows truth, columns guess over (walking, standing, gesturing): 10 + 4 + 6 frames
    right by class, plus the 3 + 2 standing/gesturing swaps in the controller set."""
    classes = ('walking', 'standing', 'gesturing')
    confusion = np.array([[10, 1, 0], [2, 4, 3], [1, 2, 6]])
    results = RecognitionResults(classes, 20 / 29, 0.0, confusion, {}, ())
    assert results.frame_accuracy_in('classes') == pytest.approx(20 / 29)
    assert results.frame_accuracy_in('controller') == pytest.approx(25 / 29)
