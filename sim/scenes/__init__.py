"""Named scenes (package data)."""
