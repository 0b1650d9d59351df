"""Edges: files in and out (YAML models, tables)."""
