"""The pure core: samples in, estimates out. Nothing here imports an adapter or reads a clock."""
