"""The master navigation as the aircraft's data bus delivers it (scenario ``[master]``).

The bus sends every k-th solution of the master INS (``k = rate_hz / bus_rate_hz``, a
whole number by the scenario's validation) and each arrives ``latency_s`` after the time
it is valid at; it is stamped with its receive time, as a weapon on the bus sees it.
"""

from __future__ import annotations

from sinsalign.strapdown import NavSolution

__all__ = ["bus_nav"]


def bus_nav(nav, rate_hz, master):
    """The bus navigation of the master INS ``nav`` (at the logging rate ``rate_hz``).

    Parameters
    ----------
    nav : NavSolution
        Master INS solution at the logging rate.
    rate_hz : float
        Logging rate [Hz].
    master : aircraft_scenarios.sensors.MasterBus
        ``bus_rate_hz`` and ``latency_s``.

    Returns
    -------
    NavSolution or None
        Every k-th solution stamped ``t + latency_s``; None when there is no bus.
    """
    if master.bus_rate_hz is None:
        return None
    k = slice(None, None, int(round(rate_hz / master.bus_rate_hz)))
    return NavSolution(nav.t[k] + master.latency_s, nav.lat[k], nav.lon[k], nav.h[k],
                       nav.v_n[k], nav.C_bn[k])
