"""Tests of physics-core mismatch (issue 6)."""
