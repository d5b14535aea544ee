"""Access (issue 6): local accounts with roles, browser sessions, station tokens."""
