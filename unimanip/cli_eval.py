"""The evaluation commands (``unimanip eval``). Registered on the main app by unimanip.cli."""
