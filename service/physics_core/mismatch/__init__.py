"""Sim versus real: locate the mismatch, name the missing physics, model it."""
