"""Lots of a gyro model."""
