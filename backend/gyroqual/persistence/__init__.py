"""Persistence: SQLAlchemy models, repositories and the raw-data store."""
