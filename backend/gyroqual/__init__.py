"""gyroqual: gyroscope qualification campaigns per IEC 62047-20."""

__version__ = "0.1.0"
