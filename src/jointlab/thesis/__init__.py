"""The thesis's designs, leg and printed numbers."""
