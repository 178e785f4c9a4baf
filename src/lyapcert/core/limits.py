"""The stated bounds on what one input may ask of lyapcert, so that every command's cost is bounded by its input.

Each is refused before the work starts, in one line naming the flag or field and the limit. The values were
chosen from measurements on a 2-core machine: at each limit the work it bounds takes seconds, not hours
(a claim's Bernstein form costs about 0.15 ms a coefficient, a gain file's exact leading minors about 3 s for
a 24 x 24 matrix, a batch of simulated starts one dense Jacobian of all their coordinates).
"""

from __future__ import annotations

__all__ = ["MAX_CLAIM_VARIABLES", "MAX_CLAIM_MATRIX_SIZE", "MAX_DEGREE", "MAX_BERNSTEIN_COEFFICIENTS", "MAX_RUN_COORDINATES",
           "MAX_PROOF_RUNS", "MAX_WORKERS", "MAX_GAIN_FILE_BYTES", "MAX_GAIN_LIST_LENGTH", "MAX_GAIN_TABLE_ITEMS"]

#: variables of one ``bound`` claim or one ``roa`` system (each one more doubles a cell's corners)
MAX_CLAIM_VARIABLES = 10
#: rows of a ``bound --matrix`` claim (each cell of its cover holds an interval matrix)
MAX_CLAIM_MATRIX_SIZE = 16
#: total degree of one expression of ``bound`` or ``roa``, counted on its tree without expanding it (a power
#: multiplies its base's degree, a product adds its factors'; a function's argument is held to it too)
MAX_DEGREE = 64
#: coefficients of a polynomial claim's Bernstein form, the product over the variables of (degree + 1);
#: for ``roa``, of V̇ = ∇V·f, whose degree in each variable is at most V's plus f's
MAX_BERNSTEIN_COEFFICIENTS = 100_000
#: ``roa --runs N`` with n variables integrates 2·N·n coordinates at once: N·n is held to this
MAX_RUN_COORDINATES = 2_000
#: ``roa --proof ID --runs N``: each run is a simulation of the proof's closed loop
MAX_PROOF_RUNS = 1_000
#: ``--workers N``: local worker processes
MAX_WORKERS = 64
#: bytes of one gain file (the shipped ones have at most a few kilobytes)
MAX_GAIN_FILE_BYTES = 1 << 20
#: entries of a gain file's list, and rows and columns of its matrix
MAX_GAIN_LIST_LENGTH = 24
#: values inside one table or list that a model builder reads itself ([model] dh, lock, limits, gravity)
MAX_GAIN_TABLE_ITEMS = 10_000
