"""The output messages of a prediction and their topics, one set of topics per body.

Shared by the live node (which publishes them) and offline replay (which writes them
into a bag), so that both emit the same bytes. Nothing here needs a running ROS.

Topic rule for several bodies: body 0 (and every PoseArray input, which is body
0) publishes on the configured topics; body k != 0 publishes on the same topics
suffixed ``/body_<k>``, e.g. ``/human/action/body_3``. Headers are unchanged:
``frame_id`` stays the input's sensor frame. RViz shows each body's markers with
a display of its own, so a marker array's DELETEALL only clears that body's
skeletons.

With ``topic_preset: rep155`` every body, body 0 included, publishes in its REP-155
namespace ``/humans/bodies/<id>/`` (id ``b<k>``: a topic-name token may not start with a
digit), e.g. ``/humans/bodies/b3/action``; a body's topics exist from its first
prediction until the core forgets it, and ``/humans/bodies/tracked`` lists the ids of
the bodies whose topics exist (:mod:`msg_adapters.body_ids`).

A prediction with bounds (a checkpoint calibrated for them) adds the bounds message
right after its trajectory, paired with it by the trajectory's stamp
(:mod:`msg_adapters.bounds`); without bounds that topic stays silent.
"""

from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

from msg_adapters.action import label_cdr, scores_cdr
from msg_adapters.body_ids import body_ids_cdr
from msg_adapters.bounds import bounds_cdr
from msg_adapters.markers import SkeletonMarkerStyle, skeleton_markers_cdr
from msg_adapters.topics import Float32MultiArray, MarkerArray, MultiDOFJointTrajectory, String
from msg_adapters.trajectory import trajectory_cdr
from ngc_ros.core.predictor_core import Prediction
from ngc_ros.pipeline.contract import REP155_BODIES, REP155_TRACKED_TOPIC
from ngc_ros.pipeline.parameters import PredictorParameters

#: The outputs' names inside a body's REP-155 namespace: the default topics' names
#: below ``/human/``.
REP155_OUTPUT_NAMES = ('predicted_motion', 'predicted_motion/bounds', 'action',
                       'action/scores', 'predicted_motion/markers')


def body_topic(base: str, body_id: int) -> str:
    """Return the topic of ``body_id``'s output called ``base`` for body 0."""
    return base if body_id == 0 else f'{base}/body_{body_id}'


def rep155_body_id(body_id: int) -> str:
    """Return the REP-155 id of body ``body_id`` (``b<k>``), its namespace's last token."""
    return f'b{body_id}'


@dataclass(frozen=True)
class OutputTopics:
    """Base topic names of the outputs; ``markers`` is None when markers are off.

    With ``rep155`` false the bases are body 0's topics (others suffixed, :func:`body_topic`);
    with it, names inside each body's REP-155 namespace (:data:`REP155_OUTPUT_NAMES`).
    """

    predicted_motion: str
    bounds: str
    action: str
    action_scores: str
    markers: str | None
    rep155: bool = False

    @classmethod
    def from_parameters(cls, params: PredictorParameters) -> 'OutputTopics':
        """The output topics configured by the node parameters (and their preset)."""
        if params.topic_preset == 'rep155':
            motion, bounds, action, scores, markers = REP155_OUTPUT_NAMES
            return cls(motion, bounds, action, scores,
                       markers if params.publish_markers else None, rep155=True)
        return cls(params.predicted_motion_topic, params.bounds_topic, params.action_topic,
                   params.action_scores_topic,
                   params.markers_topic if params.publish_markers else None)

    @property
    def permanent_bodies(self) -> tuple[int, ...]:
        """Bodies whose topics exist from start-up: body 0, except under REP-155."""
        return () if self.rep155 else (0,)

    @property
    def tracked(self) -> str | None:
        """The topic listing the tracked bodies' ids (REP-155 only), else None."""
        return REP155_TRACKED_TOPIC if self.rep155 else None

    def of_body(self, body_id: int) -> list[tuple[str, type]]:
        """(topic, message type) of every output of ``body_id``, in publication order."""
        outputs = [(self.predicted_motion, MultiDOFJointTrajectory),
                   (self.bounds, Float32MultiArray), (self.action, String),
                   (self.action_scores, Float32MultiArray)]
        if self.markers is not None:
            outputs.append((self.markers, MarkerArray))
        return [(self._topic(base, body_id), msg_type) for base, msg_type in outputs]

    def _topic(self, base: str, body_id: int) -> str:
        if self.rep155:
            return f'{REP155_BODIES}/{rep155_body_id(body_id)}/{base}'
        return body_topic(base, body_id)


class OutputMessage(NamedTuple):
    """One message to publish: its topic, type and content.

    ``payload`` is the serialised CDR, written straight from numpy (every output of a
    prediction) or an rclpy message object; rclpy's ``Publisher.publish`` and
    ``BagWriter.write`` take either.
    """

    topic: str
    msg_type: type
    payload: Any


@dataclass(frozen=True)
class PredictionOutputs:
    """Everything that decides the messages of a prediction: topics, bones, marker look."""

    topics: OutputTopics
    edges: Sequence[tuple[int, int]]
    marker_style: SkeletonMarkerStyle

    @classmethod
    def from_parameters(cls, params: PredictorParameters,
                        edges: Sequence[tuple[int, int]]) -> 'PredictionOutputs':
        """The outputs the node parameters configure, drawing the model's ``edges``."""
        return cls(OutputTopics.from_parameters(params), edges,
                   SkeletonMarkerStyle(lifetime_s=params.marker_lifetime_s,
                                       bounds=params.bound_markers))

    def tracked_message(self, body_ids: Iterable[int]) -> OutputMessage | None:
        """The message listing ``body_ids`` as tracked (REP-155 only; else None)."""
        if self.topics.tracked is None:
            return None
        return OutputMessage(self.topics.tracked, String,
                             body_ids_cdr([rep155_body_id(b) for b in sorted(body_ids)]))

    def messages(self, prediction: Prediction) -> Iterator[OutputMessage]:
        """Trajectory, bounds (if the prediction has them), label, scores and (if enabled)
        markers of one prediction, in order.

        Each message is built when it is asked for, so a publisher sends the trajectory
        and its bounds (what a controller waits for) before the markers are drawn.
        """
        p = prediction
        trajectory, bounds, label, scores, *markers = self.topics.of_body(p.body_id)
        yield OutputMessage(*trajectory, trajectory_cdr(p.future, p.stamp_ns, p.frame_id,
                                                        p.joint_names, p.dt_s))
        if p.bounds is not None:
            yield OutputMessage(*bounds, bounds_cdr(p.bounds, p.stamp_ns))
        yield OutputMessage(*label, label_cdr(p.label))
        yield OutputMessage(*scores, scores_cdr(p.scores))
        if markers:
            yield OutputMessage(*markers[0], skeleton_markers_cdr(
                p.future, p.observed[-1], self.edges, p.stamp_ns, p.frame_id, p.body_id,
                self.marker_style, p.bounds))
