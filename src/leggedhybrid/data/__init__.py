"""Data shipped with the package: transcribed thesis tables and designed gaits (JSON, read with importlib.resources)."""
