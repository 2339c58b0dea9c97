"""The node's tick thread: a tick per wake (coalesced), a periodic job, a clean stop."""
import threading
import time

from ngc_ros.node.tick_worker import TickWorker


def test_wakes_run_ticks_periodic_runs_on_its_own_and_stop_joins():
    ticks, periodic, first_tick = [], [], threading.Event()
    release = threading.Event()

    def tick():
        ticks.append(time.monotonic())
        first_tick.set()
        release.wait(5)

    worker = TickWorker(tick, lambda: periodic.append(1), period_s=0.05)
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
