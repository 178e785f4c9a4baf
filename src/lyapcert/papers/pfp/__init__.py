"""Paper 001: passivity-based force/position control of a rigid body in contact (pfp)."""
