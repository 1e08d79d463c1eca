"""Plotting helpers (matplotlib). Nothing else in shimmylib imports this package."""
