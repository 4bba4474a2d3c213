"""Start a child process that Ctrl-C (SIGINT) really interrupts.

A shell without job control (a CI script, ``cmd &``, ``nohup``) starts background jobs with
SIGINT *ignored*, children inherit that, and Python then never raises KeyboardInterrupt:
a test that sends SIGINT would see the child run to the end. ``preexec_fn=sigint_default``
gives the child the default disposition back, so the test checks the program, not the shell
it happens to run under.
"""

import signal


def sigint_default() -> None:
    """``subprocess.Popen(..., preexec_fn=sigint_default)``: SIGINT as a terminal would deliver it."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
