"""Test stations and their equipment with calibration status (IEC 62047-20 Annex A)."""
