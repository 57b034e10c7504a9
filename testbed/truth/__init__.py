"""Truth kinematics of the IMUs: lever arm, mounting, wing flexure, vibration."""

__all__ = ["flexure", "slave", "vibration"]
