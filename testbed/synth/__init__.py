"""IMU data from truth: sensor errors, the master INS solution."""
