"""Private helpers shared across the package (nothing public yet)."""
