"""The two error families, kept apart as the reference does.

``ConfigurationError`` is a model or component that cannot be built as described (the reference's
IllegalStateException); a bad argument to a method or constructor is a plain ``ValueError``.
Every message is one line: what was wrong, where, and what was expected.
"""


class ConfigurationError(Exception):
    """A model, component or config file that cannot be built as described."""
