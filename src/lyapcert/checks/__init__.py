"""Reusable obligation checks, composed by the proofs (identity, implication, vertex bounds, potentials)."""
