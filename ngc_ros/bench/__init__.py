"""The ``bench`` measurements: tick latency, DDS round trip, replay and training throughput,
and NGC side by side with the classic baselines. Each module measures one thing and
returns plain results; :mod:`ngc_ros.bench.report` turns them into the markdown table."""
