"""Paths: the TCP poses to paint, from CSV files, RAPID modules or the built-in car door."""
