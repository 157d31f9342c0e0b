"""The package version (read by the build from here, so start-up needs no metadata lookup)."""

__version__ = "0.1.0"
