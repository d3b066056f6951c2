"""Data package: the MJCF scene files (shipped as ``primitives.scenes``)."""
