"""Deciding before committing: capability, power planning and advisory constraints."""
