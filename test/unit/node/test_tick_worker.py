"""The node's tick thread: a tick per wake (coalesced), a periodic job, a clean stop."""
import threading
import time

import pytest

from ngc_ros.node.worker import TickWorker


def test_wakes_run_ticks_periodic_runs_on_its_own_and_stop_joins():
    ticks, periodic, first_tick = [], [], threading.Event()
    release = threading.Event()

    def tick():
        ticks.append(time.monotonic())
        first_tick.set()
        release.wait(5)

    worker = TickWorker(tick, lambda: periodic.append(1), period_s=0.05,
                        on_error=pytest.fail)
    worker.start()
    worker.wake()
    assert first_tick.wait(5)
    for _ in range(5):          # wakes during a running tick merge into one more tick
        worker.wake()
    release.set()
    deadline = time.monotonic() + 5
    while len(ticks) < 2 and time.monotonic() < deadline:
        time.sleep(0.01)
    time.sleep(0.2)
    assert len(ticks) == 2
    assert len(periodic) >= 1
    assert worker.stop() is True
    worker.wake()
    time.sleep(0.05)
    assert len(ticks) == 2      # nothing runs after stop


def test_an_exception_in_a_job_goes_to_on_error_and_the_loop_goes_on():
    ticks, periodic, errors = [], [], []

    def tick():
        ticks.append(1)
        if len(ticks) % 2:
            raise ValueError(f'tick {len(ticks)} failed')

    def report():
        periodic.append(1)
        raise RuntimeError('report failed')

    worker = TickWorker(tick, report, period_s=0.05, on_error=errors.append)
    worker.start()
    deadline = time.monotonic() + 5
    while (len(ticks) < 6 or len(periodic) < 3) and time.monotonic() < deadline:
        worker.wake()
        time.sleep(0.02)
    assert worker.stop() is True
    assert len(ticks) >= 6 and len(periodic) >= 3      # still ticking after every failure
    assert {type(e) for e in errors} == {ValueError, RuntimeError}
    assert sum(isinstance(e, ValueError) for e in errors) == (len(ticks) + 1) // 2
