"""Residual monitors, fault isolation and jam detection."""
