"""Brains: the ``rule`` default, and ``openai`` / ``hf`` for real models."""
