"""User errors: a bad config value, a bad arena, impossible bounds.  They end the job with one
line on stderr, a non-zero exit and no traceback, before any MLflow run exists."""


class ConfigError(ValueError):
    pass
