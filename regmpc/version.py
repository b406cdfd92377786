"""The package version (also written into every saved agent)."""

__version__ = "0.8.1"
