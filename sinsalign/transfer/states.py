"""State layout of the transfer-alignment filter: state models, names and index slices.

The state models (notes of :func:`sinsalign.transfer.transfer_align`):

``"nav"`` (14)
    ``[phi(3), dV(3), dL, dlambda, eps_b(3), nabla_b(3)]``: slave misalignment (ENU),
    velocity and horizontal position errors, slave gyro and accelerometer biases
    (slave-body axes).
``"mu"`` (17)
    + the residual mounting misalignment ``d_mu`` (master-body axes, constant).
``"flexure"`` (23)
    + the flexure angle and rate ``theta, theta_dot`` per master-body axis.

Each model optionally carries 18 more constant states: the slave gyros' and
accelerometers' scale-factor / non-orthogonality matrices ``K = S + M`` (row-major,
slave-body axes), and after them any optional state groups (``Layout.extras``, e.g. the
master's errors or the master data's latency), each a name and its state names.
"""

from __future__ import annotations

from typing import NamedTuple

MODELS = ("nav", "mu", "flexure")
SENSOR_ERRORS = ("auto", "bias", "bias+scale")

PHI, DV, POS, EPS, NABLA = slice(0, 3), slice(3, 6), slice(6, 8), slice(8, 11), slice(11, 14)
MU, THETA, THETA_DOT = slice(14, 17), slice(17, 20), slice(20, 23)
STATE_NAMES = ("phi_E", "phi_N", "phi_U", "dv_E", "dv_N", "dv_U", "dL", "dlambda",
               "eps_x", "eps_y", "eps_z", "nabla_x", "nabla_y", "nabla_z",
               "mu_x", "mu_y", "mu_z", "theta_x", "theta_y", "theta_z",
               "theta_dot_x", "theta_dot_y", "theta_dot_z")
N_STATES = {"nav": 14, "mu": 17, "flexure": 23}
#: The 18 scale-factor / non-orthogonality states appended by ``sensor_errors="bias+scale"``:
#: row-major ``K = S + M`` of the slave gyros (kg) and accelerometers (ka), slave-body axes.
SCALE_STATE_NAMES = tuple(f"{s}_{i}{j}" for s in ("kg", "ka") for i in "xyz" for j in "xyz")
N_SCALE = len(SCALE_STATE_NAMES)


class Layout(NamedTuple):
    """Which states a run carries: the model's, the scale states if ``scale``, then ``extras``.

    ``extras`` is a tuple of ``(group, state_names)`` pairs appended in order; a
    measurement block or dynamics term of that group name addresses
    :meth:`extra` of it.
    """

    model: str
    scale: bool
    extras: tuple = ()

    @property
    def n_base(self):
        """Number of states of the model alone."""
        return N_STATES[self.model]

    @property
    def n_scale_end(self):
        """End index of the model's and scale states (where the extras start)."""
        return self.n_base + N_SCALE * self.scale

    @property
    def n(self):
        """Number of states carried."""
        return self.n_scale_end + sum(len(names) for _, names in self.extras)

    def extra(self, group):
        """Slice of the optional state group ``group``, or None when not carried."""
        start = self.n_scale_end
        for name, names in self.extras:
            if name == group:
                return slice(start, start + len(names))
            start += len(names)
        return None

    @property
    def has_mu(self):
        return self.model != "nav"

    @property
    def has_flex(self):
        return self.model == "flexure"

    @property
    def KG(self):
        """Slice of the slave gyro ``K`` (row-major 9-vector)."""
        return slice(self.n_base, self.n_base + 9)

    @property
    def KA(self):
        """Slice of the slave accelerometer ``K`` (row-major 9-vector)."""
        return slice(self.n_base + 9, self.n_base + 18)

    @property
    def names(self):
        """Name of every state carried."""
        names = STATE_NAMES[:self.n_base] + (SCALE_STATE_NAMES if self.scale else ())
        return names + tuple(n for _, group in self.extras for n in group)


def make_layout(model, sensor_errors, has_scale_priors, extras=()):
    """The layout of ``model`` with the slave sensor-error states ``sensor_errors`` asks for.

    Parameters
    ----------
    model : {"nav", "mu", "flexure"}
    sensor_errors : {"auto", "bias", "bias+scale"}
        ``"auto"``: the scale states when ``has_scale_priors``.
    has_scale_priors : bool
        Whether any scale-factor / non-orthogonality prior is non-zero.
    extras : tuple of (str, tuple of str)
        Optional state groups appended last: group name and its state names.
    """
    if sensor_errors not in SENSOR_ERRORS:
        raise ValueError(f"sensor_errors must be one of {', '.join(SENSOR_ERRORS)}, "
                         f"got {sensor_errors!r}")
    if sensor_errors == "auto":
        return Layout(model, bool(has_scale_priors), tuple(extras))
    return Layout(model, sensor_errors == "bias+scale", tuple(extras))


def group_columns(layout):
    """State columns of each measurement-block group the layout carries."""
    cols = {"phi": [PHI], "dv": [DV], "pos": [POS], "eps": [EPS], "nabla": [NABLA]}
    if layout.has_mu:
        cols["a"] = [MU, THETA] if layout.has_flex else [MU]
    if layout.has_flex:
        cols["theta"], cols["theta_dot"] = [THETA], [THETA_DOT]
        cols["theta_epoch"], cols["theta_dot_epoch"] = [THETA], [THETA_DOT]
    if layout.scale:
        cols["kg"], cols["ka"] = [layout.KG], [layout.KA]
    for group, _ in layout.extras:
        cols[group] = [layout.extra(group)]
    return cols
