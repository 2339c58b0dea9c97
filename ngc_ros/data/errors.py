"""The errors of reading a dataset, in a module of their own.

Kept apart from the registry (:mod:`ngc_ros.data.datasets`, which imports every reader)
so that code that only reports these errors, such as the command-line tools' exit codes
in :mod:`ngc_ros.bags.errors`, loads none of the readers.
"""


class DatasetError(Exception):
    """A dataset name or file cannot be used; the message says which and why."""


class UnknownDatasetError(DatasetError, ValueError):
    """The name is neither a dataset of the registry nor one of its aliases."""


class DatasetNotFoundError(DatasetError, FileNotFoundError):
    """The recording does not exist, or a file it needs beside it (an AMC's ``.asf``)."""


class DatasetFormatError(DatasetError, ValueError):
    """The file is not a recording of the dataset, or its joints cannot be mapped."""
