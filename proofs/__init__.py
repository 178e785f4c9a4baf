"""Shipped proofs: one declarative module per paper theorem (see lyapcert.registry)."""
