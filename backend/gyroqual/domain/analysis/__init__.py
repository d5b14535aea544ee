"""Analyses of stored runs: results stored versioned, DUTs judged, lots summarised."""
