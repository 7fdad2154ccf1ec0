"""The prompt harness command (``unimanip eval-prompts``). Registered by unimanip.cli."""
