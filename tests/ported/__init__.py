"""Reference tests that had no faithful port yet (see docs/reference-tests.md)."""
