"""A bag's ground-truth labels in the model's vocabulary, for scoring and for the demo figure.

Dataset bags carry the source dataset's label (``walk``, ``walkingdog``); a model trained
on the controller taxonomy publishes its classes (``walking``). The checkpoint's taxonomy
(class -> the source labels it groups, :mod:`ngc_ros.data.taxonomy`) maps one onto the
other; a label that is already one of the model's classes stays as it is. Replay's
agreement and the demo's timeline both go through :func:`truth_class`, so they speak the
labels the node publishes (its label set's, e.g. ``posing`` -> ``standing`` -> ``standing``,
``directions`` -> ``gesturing`` -> ``standing`` in the controller set).
"""
from __future__ import annotations

from collections.abc import Mapping

from ngc_ros.data.taxonomy import published_label, taxonomy_class


def truth_class(label: str, class_names: tuple[str, ...],
                taxonomy: Mapping[str, tuple[str, ...]], label_set: str = 'controller'
                ) -> str | None:
    """The label the node publishes for the class a ground-truth ``label`` denotes (in
    ``label_set``), or None when it denotes none."""
    name = label if label in class_names else taxonomy_class(label, taxonomy)
    return None if name is None else published_label(name, label_set)
