"""Campaigns: a test plan applied to a lot."""
