"""Gyro models and their versioned datasheet limits."""
