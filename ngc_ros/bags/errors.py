"""Errors raised by bag reading, writing, recording and replay, and their exit codes.

Every failure a user can cause with a bad path or a bad bag is a `BagError`; the
command-line tools print its message (no traceback) and exit with its `exit_code`
(a dataset file's `ngc_ros.data.errors.DatasetError` is printed alike, see
`exit_code_of`):

==========  =====================================================================
exit code   meaning
==========  =====================================================================
3           the bag (or dataset file) is missing, or the output already exists
4           the file is not a readable bag (truncated, corrupt, unsupported storage,
            a message type this installation does not know) or dataset file
5           the bag lacks the topic the tool needs, or the topic has the wrong type
6           the model or the node parameters cannot be used (bad params file, a
            checkpoint that does not fit them)
7           a file cannot be read or written: no permission, no space left, a
            path under a regular file, a directory where a file belongs
==========  =====================================================================
"""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable, Mapping
from pathlib import Path

from ngc_ros.data.errors import DatasetError, DatasetNotFoundError


class BagError(Exception):
    """Base class of every bag failure; `exit_code` is what a CLI returns for it."""

    exit_code = 3


class BagNotFoundError(BagError):
    """The input path does not exist or holds no bag."""


class BagExistsError(BagError):
    """The output path exists and overwriting was not asked for (or is unsafe)."""


class BagFormatError(BagError):
    """The file exists but is not a bag this package can read."""

    exit_code = 4


class UnknownMessageTypeError(BagFormatError):
    """A message type is neither importable here nor described by the type store."""


class BagCorruptError(BagFormatError):
    """Reading stopped early: the file is truncated or a record is damaged.

    The messages before the damage were delivered to the caller; `messages_read` says
    how many, so a tool can keep its partial results and still report the failure.
    """

    def __init__(self, path: Path, *, messages_read: int, offset: int, truncated: bool,
                 reason: str) -> None:
        self.path = path
        self.messages_read = messages_read
        self.offset = offset
        self.truncated = truncated
        what = 'truncated' if truncated else 'corrupt'
        super().__init__(
            f'{path}: {what} at byte {offset} ({reason}); '
            f'{messages_read} messages were read before that point and kept '
            '(replay --salvage also reads the intact chunks after it)')


class TopicError(BagError):
    """The bag cannot serve the topic a tool needs."""

    exit_code = 5


class MissingTopicError(TopicError):
    """The requested topic is absent; the message lists the topics the bag does have."""

    def __init__(self, path: Path, topic: str, available: Mapping[str, str]) -> None:
        listing = '\n'.join(f'  {name}  [{type_name}]'
                            for name, type_name in sorted(available.items()))
        super().__init__(f'{path}: no topic {topic!r}; the bag has '
                         + (f'these topics:\n{listing}' if available else 'no topics at all'))


class TopicTypeError(TopicError):
    """The requested topic exists but carries a different message type."""

    def __init__(self, path: Path, topic: str, expected: str, actual: str) -> None:
        super().__init__(f'{path}: topic {topic!r} has type {actual}, expected {expected}')


class FileAccessError(BagError):
    """The operating system refused to read or write a file; the message names it."""

    exit_code = 7

    @classmethod
    def of(cls, error: OSError, path: Path | str | None = None, doing: str = 'access'
           ) -> FileAccessError:
        """The error for ``error`` met while trying to ``doing`` ``path`` (or its own file)."""
        where = path if path is not None else (error.filename or 'a file')
        return cls(f'{where}: cannot {doing} it ({error.strerror or error})')


class ConfigurationError(BagError):
    """The parameters or the model cannot be used as given; the message says which and why."""

    exit_code = 6


def exit_code_of(error: BagError | DatasetError) -> int:
    """A bag error's own exit code; a dataset file's that of a missing or unreadable bag."""
    if isinstance(error, BagError):
        return error.exit_code
    if isinstance(error, DatasetNotFoundError):
        return BagNotFoundError.exit_code
    return BagFormatError.exit_code


def exit_on_bag_error(prog: str) -> Callable[[Callable[..., int]], Callable[..., int]]:
    """Decorate the `main` of CLI `prog`: a `BagError` prints one line and sets the exit code.

    A `DatasetError` (a dataset file that is missing or unreadable) is printed the same
    way, with the exit code of a missing or unreadable bag. An `OSError` that no layer
    below turned into a `BagError` (a file the system refuses to read or write) is printed
    the same way, as a `FileAccessError`. Interrupting with
    Ctrl-C exits with 130, the shell convention, also without a traceback.
    """

    def decorate(main: Callable[..., int]) -> Callable[..., int]:
        @functools.wraps(main)
        def wrapper(*args: object, **kwargs: object) -> int:
            try:
                return main(*args, **kwargs)
            except (BagError, DatasetError) as err:
                print(f'{prog}: error: {err}', file=sys.stderr)
                return exit_code_of(err)
            except OSError as err:
                failure = FileAccessError.of(err)
                print(f'{prog}: error: {failure}', file=sys.stderr)
                return failure.exit_code
            except KeyboardInterrupt:
                print(f'{prog}: interrupted', file=sys.stderr)
                return 130

        return wrapper

    return decorate
