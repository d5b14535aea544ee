"""Verdict overrides: a reviewer's recorded decision on one item verdict."""
