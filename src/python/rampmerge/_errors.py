"""The exceptions of rampmerge's C++ core, as Python classes.

Each is also a standard exception, so ``except ValueError`` catches a bad config and
``except RuntimeError`` a SUMO failure.
"""


class Error(RuntimeError):
    """Any failure rampmerge reports (the C++ ``rampmerge::Error``)."""


class ConfigError(Error, ValueError):
    """A bad config file or value: unknown key, wrong type, out-of-range value."""


class NetworkError(Error, ValueError):
    """A road network folder that is missing or does not fit the config."""


class CheckpointError(Error, ValueError):
    """A checkpoint that cannot be read, or one of another scene."""


class SumoError(Error):
    """A failure inside SUMO, or a command the bridge refused."""
