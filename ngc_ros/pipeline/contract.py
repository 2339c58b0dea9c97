"""The node's names and defaults that the bag tools share, importable without torch or rclpy.

One source for the topic contract's default topic names (the predictor parameters'
defaults are these constants), the node's name, the warning throttle period and
offline replay's batch size. Recording, playback and the bundled bags name topics
through this module without loading the model.
"""

NODE_NAME = 'predictor'

SKELETON_TOPIC = '/human/skeleton'
PREDICTED_MOTION_TOPIC = '/human/predicted_motion'
ACTION_TOPIC = '/human/action'
ACTION_SCORES_TOPIC = '/human/action/scores'
MARKERS_TOPIC = '/human/predicted_motion/markers'
BOUNDS_TOPIC = '/human/predicted_motion/bounds'
DIAGNOSTICS_TOPIC = '/diagnostics'
#: The true action label per frame in dataset bags; offline replay scores its labels
#: against it. The node never subscribes to it.
GROUND_TRUTH_TOPIC = '/human/action/ground_truth'

#: ``topic_preset`` values: ``default`` (the topics above; body k's suffixed ``/body_<k>``)
#: or ``rep155`` (every body's outputs in its REP-155 namespace ``/humans/bodies/<id>/``).
TOPIC_PRESETS = ('default', 'rep155')
#: REP-155's namespace of the tracked bodies, and its topic listing their ids.
REP155_BODIES = '/humans/bodies'
REP155_TRACKED_TOPIC = f'{REP155_BODIES}/tracked'

NODE_OUTPUT_TOPICS = (PREDICTED_MOTION_TOPIC, BOUNDS_TOPIC, ACTION_TOPIC, ACTION_SCORES_TOPIC,
                      MARKERS_TOPIC, DIAGNOSTICS_TOPIC)
"""Everything the node publishes for body 0 with its default parameters (the bounds with a
checkpoint calibrated for them, as the embedded default model is)."""

#: Per warning reason, at most one log line this often (seconds): node and replay alike.
WARNING_THROTTLE_S = 2.0

#: Ticks offline replay runs through the network per call. Batching amortises the
#: network's fixed cost per call (the speed-up is in docs/benchmark.md); 32 ticks get
#: most of it while the queue of pending ticks stays about a second of a 30 Hz bag.
#: One tick per call reproduces the live node's numbers bit for bit.
DEFAULT_BATCH_SIZE = 32
