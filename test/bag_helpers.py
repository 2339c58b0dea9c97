"""Shared pieces of the bag, replay and convert tests: sample messages and DDS isolation.

Importing this module confines DDS to this machine and to a domain id derived from the
test run's pid (101..200), so parallel test runs and other helpers' nodes do not mix.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
from geometry_msgs.msg import Point, Pose, PoseArray
from std_msgs.msg import String

REPO = Path(__file__).resolve().parents[1]
#: The CMU benchmark of Li et al. beside the checkout (tests that need it skip without it).
CMU_LI = REPO.parent / 'shared' / 'data' / 'cmu_li'
#: Martinez et al.'s Human3.6M release beside the checkout (likewise).
H36M = REPO.parent / 'shared' / 'data' / 'h36m'
SKELETON_TOPIC = '/human/skeleton'
SKELETON_TYPE = 'geometry_msgs/msg/PoseArray'
LABEL_TOPIC = '/human/action/ground_truth'
STRING_TYPE = 'std_msgs/msg/String'
START_NS = 1_700_000_000_000_000_000
PERIOD_NS = 33_333_333
#: The bundled bags (bags/) with the node parameters each needs beside the defaults.
BUNDLED_BAGS = {
    'demo_walk': {},
    'bad_input': {},
    'two_bodies': dict(input_type='body_markers', input_topic='/body_tracking_data',
                       input_layout='ntu-25'),
}

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ['ROS_DOMAIN_ID'] = str(101 + os.getpid() % 100)


def skeleton(index: int, joints: int = 25) -> PoseArray:
    """A PoseArray whose coordinates differ per frame and per joint (and compress poorly)."""
    rng = np.random.default_rng(index)
    msg = PoseArray()
    msg.header.frame_id = 'camera'
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(START_NS + index * PERIOD_NS, 10**9)
    msg.poses = [Pose(position=Point(x=float(x), y=float(y), z=float(z)))
                 for x, y, z in rng.normal(size=(joints, 3))]
    return msg


def skeleton_stream(count: int) -> list[tuple[str, int, object]]:
    """(topic, log time, message) of `count` skeleton frames, with a label every 10th."""
    stream: list[tuple[str, int, object]] = []
    for i in range(count):
        stamp = START_NS + i * PERIOD_NS
        stream.append((SKELETON_TOPIC, stamp, skeleton(i)))
        if i % 10 == 0:
            stream.append((LABEL_TOPIC, stamp, String(data=f'label {i // 10}')))
    return stream


def write_stream(writer: object, stream: list[tuple[str, int, object]]) -> None:
    """Register the sample topics on a BagWriter and write `stream` to it."""
    writer.add_topic(SKELETON_TOPIC, SKELETON_TYPE)
    writer.add_topic(LABEL_TOPIC, STRING_TYPE)
    for topic, stamp, msg in stream:
        writer.write(topic, stamp, msg)


def cli_env() -> dict[str, str]:
    """Environment for running the package's CLIs as subprocesses of a test."""
    return {**os.environ, 'PYTHONPATH': str(REPO), 'PYTHONUNBUFFERED': '1'}


def cli_command(module: str, *args: str) -> list[str]:
    """The command line running `python -m ngc_ros.cli.<module> args...`."""
    return [sys.executable, '-m', f'ngc_ros.cli.{module}', *map(str, args)]


def run_cli(module: str, *args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    """Run a CLI to completion and capture its output."""
    return subprocess.run(cli_command(module, *args), env=cli_env(), cwd=REPO,
                          capture_output=True, text=True, timeout=timeout)


def write_ntu_checkpoint(path: Path) -> Path:
    """A small random-weight NGC checkpoint on the ntu-25 layout (tau 10, horizon 10), with
    made-up calibrated bounds (the node publishes them)."""
    # Imported here: the tests that need no model should not pay for loading torch.
    import torch
    from model_helpers import BOUND_LEVELS, bound_table, make_meta, small_config

    from ngc_ros.data.layouts import get_layout
    from ngc_ros.model.checkpoint import save_checkpoint
    from ngc_ros.model.ngc import NGCNet

    layout = get_layout('ntu-25')
    torch.manual_seed(0)
    config = small_config(num_joints=25, tau=10, horizon=10, num_classes=3, lstm_layers=1,
                          edges=tuple(layout.edges()))
    meta = make_meta(config, layout='ntu-25', joint_names=layout.joint_names,
                     class_names=('walk', 'hop', 'jump'), norm_mean=(0.0, 0.0, 0.0),
                     norm_std=(0.5, 0.5, 0.5), heading_joints=(0, 12, 16),
                     bound_levels=BOUND_LEVELS, bound_radii=bound_table(config))
    return save_checkpoint(path, NGCNet(config).eval(), meta)


def write_short_walk(path: Path, seconds: float = 3.0) -> Path:
    """A jittery 30 Hz ntu-25 skeleton bag of the first `seconds` of CMU 131_01 (walk)."""
    import dataclasses

    from ngc_ros.bags.dataset_bags import StreamSettings, write_skeleton_bag
    from ngc_ros.data.cmu_clips import default_cmu_dir
    from ngc_ros.data.datasets import load_motion
    from ngc_ros.data.tracker_stream import TrackerImperfections

    motion = load_motion(default_cmu_dir() / '131_01.bvh', 'cmu-clips', 'ntu-25')
    motion = dataclasses.replace(motion, positions=motion.positions[:int(seconds * motion.fps)])
    write_skeleton_bag(motion, path, StreamSettings(
        imperfections=TrackerImperfections(jitter_ms=3, drop_prob=0.05, seed=2)))
    return path
