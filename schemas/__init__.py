"""Data package: the published JSON Schema files (shipped as ``primitives.schemas``)."""
