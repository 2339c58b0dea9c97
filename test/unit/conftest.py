"""The unit lane's rule, enforced: no test here starts a process or joins a DDS graph.

A unit test that spawns a subprocess or initialises rclpy fails with a message naming
the lane it belongs in, so the lane stays fast and independent of DDS.
"""
import subprocess

import pytest
import rclpy


class LaneError(AssertionError):
    """A unit test did what only the integration lane may do."""


def _refuse(what: str):
    def refuse(*args, **kwargs):
        raise LaneError(f'a unit test {what}: move it to test/integration')
    return refuse


@pytest.fixture(autouse=True)
def no_processes_no_dds(monkeypatch):
    """Unit tests run in this process and off the ROS graph."""
    monkeypatch.setattr(subprocess, 'Popen', _refuse('started a process'))
    monkeypatch.setattr(rclpy, 'init', _refuse('initialised rclpy (DDS)'))
