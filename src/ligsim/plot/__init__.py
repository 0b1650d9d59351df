"""Figures (matplotlib, imported lazily; functions return figures and never show them)."""
