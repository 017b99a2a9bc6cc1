"""The programs behind the ``physics-core`` command."""
