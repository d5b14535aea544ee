"""Runs: ingesting station files (docs/run-files.md), reading their channels back."""
