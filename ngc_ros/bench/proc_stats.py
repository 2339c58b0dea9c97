"""CPU time and resident memory of another process, read from /proc/<pid>."""
from __future__ import annotations

import os
import time
from dataclasses import dataclass
from pathlib import Path

_TICKS_PER_S = os.sysconf('SC_CLK_TCK')


@dataclass(frozen=True)
class ProcessSample:
    """A process's user + system CPU seconds and RSS at one wall-clock instant."""

    wall_s: float
    cpu_s: float
    rss_mb: float


def sample_process(pid: int) -> ProcessSample:
    """Read /proc/<pid>/stat (utime, stime) and /proc/<pid>/status (VmRSS) now."""
    proc = Path('/proc') / str(pid)
    # Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    fields = proc.joinpath('stat').read_text().rsplit(')', 1)[1].split()
    cpu_s = (int(fields[11]) + int(fields[12])) / _TICKS_PER_S
    rss_kb = next(int(line.split()[1]) for line in proc.joinpath('status').read_text()
                  .splitlines() if line.startswith('VmRSS:'))
    return ProcessSample(time.monotonic(), cpu_s, rss_kb / 1024.0)


def cpu_percent(first: ProcessSample, second: ProcessSample) -> float:
    """CPU use between two samples, in percent of one core."""
    return 100.0 * (second.cpu_s - first.cpu_s) / max(second.wall_s - first.wall_s, 1e-9)
