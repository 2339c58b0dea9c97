"""The gate that lets node callbacks finish before the node is destroyed."""
import threading
import time

from ngc_ros.node.worker import CallbackGate


def test_close_waits_for_a_running_callback_and_then_skips_new_ones():
    gate = CallbackGate()
    started, release, finished = threading.Event(), threading.Event(), []

    def slow():
        started.set()
        release.wait(5)
        finished.append('slow')

    worker = threading.Thread(target=gate.run, args=(slow,))
    worker.start()
    assert started.wait(5)
    closer = threading.Thread(target=gate.close)
    closer.start()
    time.sleep(0.05)
    assert closer.is_alive() and finished == []      # still waiting for the callback
    release.set()
    closer.join(5)
    worker.join(5)
    assert not closer.is_alive() and finished == ['slow']
    gate.wrap(finished.append)('late')
    assert finished == ['slow']                        # skipped after close


def test_close_reports_a_timeout_and_wrap_passes_arguments():
    gate = CallbackGate()
    seen = []
    gate.wrap(lambda a, b: seen.append(a + b))(2, 3)
    assert seen == [5]
    release = threading.Event()
    threading.Thread(target=gate.run, args=(lambda: release.wait(5),)).start()
    time.sleep(0.05)
    assert gate.close(timeout_s=0.05) is False
    release.set()
    assert gate.close(timeout_s=5) is True
