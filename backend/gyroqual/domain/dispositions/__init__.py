"""Lot and DUT dispositions with electronic signature."""
