"""Paper 002: velocity-observer-based control with disturbance estimation (vobcde)."""
