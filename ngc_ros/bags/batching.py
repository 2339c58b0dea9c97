"""How many ticks offline replay runs through the network per call (no torch import here).

Batching the windows of many ticks amortises the network's fixed cost per call (the
measured replay speed-up is in docs/benchmark.md); 32 ticks get most of it while the
queue of pending ticks stays about a second of a 30 Hz bag. One tick per call
reproduces the live node's numbers bit for bit.
"""

DEFAULT_BATCH_SIZE = 32
