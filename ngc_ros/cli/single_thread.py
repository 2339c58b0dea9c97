"""Import first in ROS-facing entry points: one OpenMP/OpenBLAS thread per computing thread.

By default OpenMP (torch) and OpenBLAS (numpy) start one busy-waiting worker
per core in every thread that computes. A node, a bag player and a recorder
side by side on a small machine then starve each other (ticks two orders of
magnitude slower, most frames dropped: docs/benchmark.md). The libraries read
the variable once, when they load, so it must be set before numpy or torch is
imported, which is why this is a module of its own, imported first and
importing nothing heavy; an explicit OMP_NUM_THREADS in the environment wins,
and the inference threads can still be raised (``inference_threads``).
"""
import os

os.environ.setdefault('OMP_NUM_THREADS', '1')
