"""Static-base alignment (course notes 7.2).

Modules
-------
coarse
    Analytic, double-vector and inertial-frame coarse alignment.
pi
    Fine alignment by parameter identification.
priors
    The static filter's sensor model (:class:`~sinsalign.static.priors.AlignmentPriors`).
kf
    Fine alignment by the 12-state Kalman filter.
observability
    Observability of static-base and two-position alignment, for that same filter.

The modules are imported on demand (``from sinsalign.static import coarse``), so
importing one does not load the others.
"""

__all__ = ["coarse", "kf", "observability", "pi", "priors"]
