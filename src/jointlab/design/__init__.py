"""Design algorithms: tuning, selection, co-design, studies."""
