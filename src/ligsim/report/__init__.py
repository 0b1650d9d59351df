"""Reports: Markdown write-ups of studies."""
