"""Truth kinematics of the slave IMU: lever arm, mounting, flexure, vibration."""
