"""Access: local accounts with roles, browser sessions, station tokens."""
