"""Input and output at the edges: measured data importers, model files, result writers."""
