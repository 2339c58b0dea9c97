"""Import first in ROS-facing entry points: one OpenMP/OpenBLAS thread per computing thread.

By default OpenMP (torch) and OpenBLAS (numpy) start one busy-waiting worker
per core in every thread that computes. A node, a bag player and a recorder
side by side on a small machine then starve each other: measured on 2 cores,
inference ticks of 1-2 s instead of ~10 ms and most frames dropped. The
libraries read the variable once, when they load, so it must be set before
numpy or torch is imported; an explicit OMP_NUM_THREADS in the environment
wins, and torch's own count can still be raised (``torch_threads``).
"""
import os

os.environ.setdefault('OMP_NUM_THREADS', '1')
