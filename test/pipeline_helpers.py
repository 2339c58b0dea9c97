"""The pipeline without rclpy: a fake publisher, the node's tick as plain calls, decoders.

``RecordingPublisher`` stands where the node's publishers stand: it records each
:class:`~ngc_ros.pipeline.outputs.OutputMessage` handed to it, in order, and reads its
payload (the CDR bytes the node would send) back into values. ``publish_tick`` does
what the live node's tick does with the pipeline (``ActivePredictor._tick``: tick, then
every output message of every prediction, body by body), with that fake publisher and
no ROS context, so the unit lane can check which messages a tick publishes, how many,
on which topics and with what in them.
"""
from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import numpy as np
from node_helpers import PERIOD_NS, skeleton
from rclpy.serialization import deserialize_message, serialize_message

from msg_adapters.action import label_from_message, scores_from_message
from msg_adapters.bounds import PredictionBounds, bounds_from_message
from msg_adapters.skeleton import pose_array_from_joints
from msg_adapters.trajectory import PredictedMotion, motion_from_trajectory_cdr
from ngc_ros.core.predictor_core import Prediction
from ngc_ros.pipeline.inputs import DecodedInput, InputDecoder, input_decoder
from ngc_ros.pipeline.outputs import OutputMessage, PredictionOutputs
from ngc_ros.pipeline.parameters import PredictorParameters
from ngc_ros.pipeline.tick import PredictionPipeline, build_core

SENSOR_FRAME = 'cam'


class RecordingPublisher:
    """A fake publisher: keeps every message it is asked to publish, sends nothing."""

    def __init__(self) -> None:
        self.sent: list[OutputMessage] = []

    def publish(self, message: OutputMessage) -> None:
        self.sent.append(message)

    def topics(self) -> list[str]:
        """The topic of every message published so far, in order."""
        return [message.topic for message in self.sent]

    def payloads(self, topic: str) -> list[object]:
        """The payloads published on ``topic``, oldest first."""
        return [message.payload for message in self.sent if message.topic == topic]

    def motions(self, topic: str) -> list[PredictedMotion]:
        """The trajectories published on ``topic``, read back from their bytes."""
        return [motion_from_trajectory_cdr(payload) for payload in self.payloads(topic)]

    def bounds(self, topic: str) -> list[PredictionBounds]:
        return [bounds_from_message(self._message(topic, payload))
                for payload in self.payloads(topic)]

    def labels(self, topic: str) -> list[str]:
        return [label_from_message(self._message(topic, payload))
                for payload in self.payloads(topic)]

    def scores(self, topic: str) -> list[np.ndarray]:
        return [scores_from_message(self._message(topic, payload))
                for payload in self.payloads(topic)]

    def _message(self, topic: str, payload: object) -> object:
        """The message object of a payload (CDR bytes are deserialised: no context needed)."""
        if not isinstance(payload, bytes):
            return payload
        [msg_type] = {message.msg_type for message in self.sent if message.topic == topic}
        return deserialize_message(payload, msg_type)


def publish_tick(pipeline: PredictionPipeline, outputs: PredictionOutputs,
                 inputs: Iterable[DecodedInput],
                 publisher: RecordingPublisher) -> list[Prediction]:
    """The live node's tick without rclpy: run the pipeline on ``inputs``, hand every output
    message of every prediction to ``publisher``; return the predictions."""
    predictions = pipeline.tick(inputs)
    for prediction in predictions:
        for message in outputs.messages(prediction):
            publisher.publish(message)
    return predictions


def pose_input(stamp_ns: int, joint_count: int = 25, body_id: int = 0,
               decoder: InputDecoder | None = None) -> DecodedInput:
    """One PoseArray of the synthetic skeleton, decoded from its bytes as the node does."""
    decoder = decoder or input_decoder('pose_array', joint_count, 16)
    msg = pose_array_from_joints(skeleton(joint_count, stamp_ns, body_id), stamp_ns,
                                 SENSOR_FRAME)
    return decoder.decode_cdr(serialize_message(msg))


def stamps(count: int, first: int = 1) -> list[int]:
    """``count`` stamps one model period apart, the first at ``first`` periods."""
    return [PERIOD_NS * (first + k) for k in range(count)]


def pipeline_on(checkpoint: Path, warnings: list | None = None,
                **parameters: object) -> tuple[PredictionPipeline, PredictionOutputs]:
    """The pipeline and outputs the node builds from its parameters on ``checkpoint``, with
    no clock (nothing depends on the wall clock) and ``warnings`` collecting the warn hook's
    (reason, text) pairs."""
    params = PredictorParameters(model_path=str(checkpoint), **parameters)
    core = build_core(params)
    hook = None if warnings is None else (lambda reason, text: warnings.append((reason, text)))
    return (PredictionPipeline(core, hook, clock=None),
            PredictionOutputs.from_parameters(params, core.runner.meta.edges))
