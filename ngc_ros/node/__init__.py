"""The rclpy predictor node: the ROS shell around the shared pipeline.

It declares the parameters (``parameters``: the pipeline's schema as ROS parameters),
subscribes, runs ``ngc_ros.pipeline``'s tick on one worker thread (``worker``: inbox,
worker, callback gate, internal errors) and publishes (``prediction_publisher``).
Message conversion lives in :mod:`msg_adapters`, inference and everything else between
input and output messages in :mod:`ngc_ros.pipeline` and :mod:`ngc_ros.core`.
"""
