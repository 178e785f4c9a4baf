"""Mechanical models: manipulators, dynamics, constrained systems, rigid bodies, contact, quaternions, trajectories."""
