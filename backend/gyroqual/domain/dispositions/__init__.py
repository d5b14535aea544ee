"""Lot and DUT dispositions with electronic signature (issue 6)."""
