"""Exact arithmetic: rationals and rational intervals, exact eigenvalue brackets, Routh–Hurwitz, symbolic identities."""
