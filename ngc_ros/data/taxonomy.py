"""One label set over Human3.6M's and CMU's classes, for robot controllers.

A controller acts on what the person's body is doing (walking towards it, standing,
sitting, moving fast), not on which dataset's script was played. Each class below
groups the source classes whose whole-body motion a controller treats alike; the
mapping travels in the checkpoint's metadata (``meta['taxonomy']``), and replay maps
ground-truth labels through it so that a bag's ``walk`` is scored as ``walking``.

``unknown`` is not a class the network learns: the node publishes it when the newest
frame's filtered probability is below the calibrated threshold.

**Label sets.** The network tells ``still`` (a pose held under tracker noise),
``standing`` (waiting, posing, phoning) and ``gesturing`` (directions, greeting, talking)
apart, but on a real person the three blend into each other within seconds (a person
stands, waves, stands again), and a controller treats them alike: the person is upright
and stays where they are. The ``controller`` label set (the node's default
``label_set``) publishes the three as one label, ``standing``, with the summed
probability; ``classes`` publishes every class of the model as it is. The scores topic
keeps every class in both.
"""
from __future__ import annotations

from collections.abc import Mapping

UNKNOWN = 'unknown'
#: The label of a person who travels on foot (the same in every label set).
WALKING = 'walking'

#: Taxonomy class -> the source labels it groups (H3.6M actions, CMU (Li et al.) actions,
#: the CMU clips' and bags' labels, and ``still``: real poses held with tracker noise).
TAXONOMY: Mapping[str, tuple[str, ...]] = {
    'walking': ('walking', 'walkingdog', 'walkingtogether', 'walk'),
    'running': ('running', 'run'),
    'jumping': ('jumping', 'jump', 'hop'),
    'ball_sports': ('basketball', 'soccer'),
    'gesturing': ('basketball_signal', 'directing_traffic', 'directions', 'greeting',
                  'discussion'),
    'standing': ('waiting', 'posing', 'phoning', 'smoking', 'takingphoto', 'purchases'),
    'sitting': ('sitting', 'eating'),
    'sitting_down': ('sittingdown',),
    'still': ('still',),
}

CLASSES: tuple[str, ...] = tuple(TAXONOMY)

#: The label sets the node can publish (module doc).
LABEL_SETS = ('controller', 'classes')
#: In the ``controller`` set, these classes are published as the first one.
IN_PLACE: tuple[str, ...] = ('standing', 'still', 'gesturing')

#: Source label -> taxonomy class.
SOURCE_TO_CLASS: Mapping[str, str] = {source: name for name, sources in TAXONOMY.items()
                                      for source in sources}


def taxonomy_class(label: str, taxonomy: Mapping[str, tuple[str, ...]] = TAXONOMY
                   ) -> str | None:
    """The class of ``label`` (a source label or a class name), or None if it has none."""
    if label in taxonomy:
        return label
    for name, sources in taxonomy.items():
        if label in sources:
            return name
    return None


def class_index(label: str) -> int:
    """Index in :data:`CLASSES` of a source label; a label outside the taxonomy raises."""
    name = taxonomy_class(label)
    if name is None:
        raise KeyError(f'{label!r} is in no class of the taxonomy ({", ".join(CLASSES)})')
    return CLASSES.index(name)


def published_label(name: str, label_set: str = 'controller') -> str:
    """The label class ``name`` is published as in ``label_set`` (:data:`LABEL_SETS`)."""
    if label_set not in LABEL_SETS:
        raise ValueError(f'label set {label_set!r} is not one of {", ".join(LABEL_SETS)}')
    return IN_PLACE[0] if label_set == 'controller' and name in IN_PLACE else name


def label_of_classes(class_names: tuple[str, ...], label_set: str = 'controller'
                     ) -> tuple[str, ...]:
    """The published label of each of a model's classes (a model whose classes are not the
    taxonomy's, e.g. a CMU benchmark model, keeps its own names)."""
    return tuple(published_label(name, label_set) for name in class_names)
