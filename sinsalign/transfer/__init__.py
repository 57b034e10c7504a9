"""Transfer alignment of a slave SINS to a master INS (course notes 7.4).

:func:`transfer_align` is the filter; :class:`TransferPriors` and :class:`FlexureModel`
its sensor and flexure models; :data:`SCHEMES` the matching schemes (components in
:mod:`~sinsalign.transfer.position_velocity`, :mod:`~sinsalign.transfer.attitude`,
:mod:`~sinsalign.transfer.rate`, :mod:`~sinsalign.transfer.acceleration`), :data:`MODELS`
the state models (:mod:`~sinsalign.transfer.states`).
"""

from sinsalign.transfer.filter import FILTER_PERIOD_RANGE_S, MEASUREMENTS, transfer_align
from sinsalign.transfer.priors import FlexureModel, TransferPriors
from sinsalign.transfer.result import TransferResult, TransferTruth
from sinsalign.transfer.schemes import COMPONENTS, NEEDS_MU, SCHEMES, parse_scheme
from sinsalign.transfer.states import (MODELS, N_STATES, SCALE_STATE_NAMES, SENSOR_ERRORS,
                                       STATE_NAMES)

__all__ = ["COMPONENTS", "FILTER_PERIOD_RANGE_S", "FlexureModel", "MEASUREMENTS", "MODELS",
           "NEEDS_MU", "N_STATES", "SCALE_STATE_NAMES", "SCHEMES", "SENSOR_ERRORS",
           "STATE_NAMES", "TransferPriors", "TransferResult", "TransferTruth", "parse_scheme",
           "transfer_align"]
