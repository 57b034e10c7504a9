"""Static-base alignment: coarse, parameter identification, Kalman filter, observability."""
