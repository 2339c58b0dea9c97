"""The predictor node as a separate process, as `ros2 run ngc_ros predictor` would start it.

Parameters are given the ROS way (`--ros-args --params-file FILE -p name:=value`), its
output goes to a log file, and stopping sends SIGINT, the node's normal way to end.
"""

from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path

STOP_TIMEOUT_S = 15.0
# The `predictor` console script's entry point, runnable without the package installed.
_ENTRY_POINT = 'import sys; from ngc_ros.cli.predictor import main; sys.exit(main())'


class NodeProcess:
    """A running predictor node; a context manager that stops it on exit."""

    def __init__(self, params_file: Path | None, overrides: dict[str, str],
                 log_path: Path) -> None:
        command = [sys.executable, '-c', _ENTRY_POINT, '--ros-args']
        if params_file is not None:
            command += ['--params-file', str(params_file)]
        for name, value in overrides.items():
            command += ['-p', f'{name}:={value}']
        self.command = command
        self.log_path = log_path
        log_path.parent.mkdir(parents=True, exist_ok=True)
        self._log = log_path.open('w')
        self._process = subprocess.Popen(command, stdout=self._log, stderr=subprocess.STDOUT)

    def __enter__(self) -> NodeProcess:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.stop()

    def alive(self) -> bool:
        """Whether the node is still running."""
        return self._process.poll() is None

    def stop(self) -> int:
        """Stop the node (SIGINT, then kill if it hangs); its exit status."""
        if self.alive():
            self._process.send_signal(signal.SIGINT)
            try:
                self._process.wait(STOP_TIMEOUT_S)
            except subprocess.TimeoutExpired:
                self._process.kill()
                self._process.wait()
        self._log.close()
        return self._process.returncode

    def log_tail(self, lines: int = 15) -> str:
        """The last lines the node logged."""
        return '\n'.join(self.log_path.read_text().splitlines()[-lines:])
