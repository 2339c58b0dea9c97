"""Default topic names of the topic contract (DESIGN.md), as the bag tools use them.

They equal the predictor node's parameter defaults (a test checks it); kept here so the
bag tools need not import the node, and with it torch, just to name topics.
"""

SKELETON_TOPIC = '/human/skeleton'
GROUND_TRUTH_TOPIC = '/human/action/ground_truth'
PREDICTED_MOTION_TOPIC = '/human/predicted_motion'
ACTION_TOPIC = '/human/action'
ACTION_SCORES_TOPIC = '/human/action/scores'
MARKERS_TOPIC = '/human/predicted_motion/markers'
DIAGNOSTICS_TOPIC = '/diagnostics'

NODE_OUTPUT_TOPICS = (PREDICTED_MOTION_TOPIC, ACTION_TOPIC, ACTION_SCORES_TOPIC,
                      MARKERS_TOPIC, DIAGNOSTICS_TOPIC)
"""Everything the node publishes for body 0 with its default parameters."""
