"""The predictor's one step from decoded input to publishable outputs, without ROS.

The live node (``ngc_ros.node``) and offline replay (``ngc_ros.bags.offline_replay``)
both run this package, so a bag replayed offline and played to the node give the same
output. It imports no rclpy and reaches ROS messages only through ``msg_adapters``.
The package ``__init__`` imports nothing.

Modules, in the order a message meets them:
    contract        node name, default topics, throttle period, replay batch size (no torch)
    parameters      the one parameters schema: ROS parameters and params files alike
    inputs          input message -> (body id, Frame) pairs for the core
    tick            build_core, and PredictionPipeline: tick() = begin() + inference + end()
    outputs         a prediction -> its output messages and topics, per body
    diagnostics     the periodic DiagnosticStatus, counters, latency percentiles
    throttled_log   warnings throttled per reason: the warn hook of node and replay
"""
