"""The error a user's input raises.

:class:`InputError` means bad input data or an impossible option: its message is one line that
names the problem, and the command line prints it as it is and exits with status 2. Any other
exception is a bug and keeps its traceback.
"""


class InputError(ValueError):
    """Bad input: the message is a one-line description for the user."""
