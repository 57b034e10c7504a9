"""IMU data from truth: sensor errors, the master INS solution, the synthesis of a fly run."""

__all__ = ["imu", "master_ins", "run"]
