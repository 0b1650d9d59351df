"""Validation statistics and study-level analysis of ligsim results."""
