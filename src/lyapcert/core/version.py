"""The version of lyapcert (also in pyproject.toml), echoed in every report."""

__version__ = "0.1.0"
