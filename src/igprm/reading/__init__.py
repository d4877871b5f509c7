"""Structured reading of an instruction: passage, pace, robot and named places."""
