"""Transfer alignment of a slave IMU to a master INS, with every matching scheme."""
