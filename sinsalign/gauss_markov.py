"""Gauss-Markov processes shared by the flexure truth, the filters and the reports.

The second-order Gauss-Markov (GM2) process with correlation time tau has
``beta = BETA_PER_TAU / tau``: its autocorrelation falls to 1/e of its peak at lag tau.
"""

#: GM2 damping rate times the correlation time (``beta = BETA_PER_TAU / tau``).
BETA_PER_TAU = 2.146
