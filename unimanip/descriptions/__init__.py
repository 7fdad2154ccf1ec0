"""Robot descriptions (URDF written by us from public joint tables) as package data."""
