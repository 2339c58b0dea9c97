"""What a path that is not a regular file is, for the refusals that name it.

A checkpoint or a bag must be a regular file: a FIFO blocks whoever opens it until
something writes, a character device such as ``/dev/zero`` is read forever, a directory
cannot be read as a file. The model parameters and the bag reader both refuse such a
path at once, saying which of these it is.
"""

import stat

_KINDS = ((stat.S_ISDIR, 'a directory'), (stat.S_ISCHR, 'a character device'),
          (stat.S_ISBLK, 'a block device'), (stat.S_ISFIFO, 'a FIFO'),
          (stat.S_ISSOCK, 'a socket'))


def file_kind(mode: int) -> str:
    """What a file that is not a regular one is, from its ``st_mode``."""
    return next((kind for test, kind in _KINDS if test(mode)), 'a special file')
