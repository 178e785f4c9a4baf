"""Running proofs: the runner, synthesis, simulation (compiled right-hand sides), confirmation runs, where work runs."""
