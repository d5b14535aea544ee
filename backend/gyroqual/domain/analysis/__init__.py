"""Analyses of stored runs (issue 4): results stored versioned, DUTs judged, lots summarised."""
