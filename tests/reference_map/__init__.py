"""The map from the Java reference tests to their pytest ports (docs/reference-tests.md)."""
