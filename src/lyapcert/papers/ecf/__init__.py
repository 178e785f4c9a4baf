"""Paper 000: observer-based force control of a constrained manipulator (ecf)."""
