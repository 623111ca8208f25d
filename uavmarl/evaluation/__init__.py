"""Evaluation tools: forward-FLOP and parameter counts of the method actors (paper Table V)."""
