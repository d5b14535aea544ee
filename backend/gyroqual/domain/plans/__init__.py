"""Test plans: the measurements to perform, each with Tables 5-8 specified conditions."""
