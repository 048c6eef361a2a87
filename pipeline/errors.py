"""User errors: a bad config value, a bad arena, impossible bounds.  They end the job with one
line on stderr, a non-zero exit and no traceback, before any MLflow run exists.  And a job told to stop."""


class ConfigError(ValueError):
    pass


class TrackingError(RuntimeError):
    """The tracking store is unreachable or failed: one line naming it, a non-zero exit, no traceback."""


class Terminated(KeyboardInterrupt):
    """The job was sent SIGTERM (a scheduler's time limit, ``kill``): it ends as Ctrl-C ends it, its run KILLED."""
