"""Helpers for the sphinx-gallery build of the examples.

``reset_with_time_limit`` is named in ``sphinx_gallery_conf["reset_modules"]``
(by its import path, so that Sphinx can cache the configuration). Before each
example it resets matplotlib and arms an alarm; after the example it disarms
it. An example that runs longer than ``EXAMPLE_TIME_LIMIT`` seconds fails with
:class:`ExampleTimeout`, which makes the documentation build fail: the
gallery must stay fast.
"""

import signal

from sphinx_gallery.scrapers import _reset_matplotlib

EXAMPLE_TIME_LIMIT = 60


class ExampleTimeout(RuntimeError):
    """An example exceeded its time limit."""


def _on_alarm(signum, frame):
    raise ExampleTimeout(
        f"the example ran longer than {EXAMPLE_TIME_LIMIT} s; gallery examples "
        "must run in seconds (use smaller buildings and fewer epochs)"
    )


def reset_with_time_limit(gallery_conf, fname, when):
    """Reset matplotlib; arm the alarm before an example, disarm it after."""
    _reset_matplotlib(gallery_conf, fname)
    if not hasattr(signal, "SIGALRM"):  # e.g. Windows: no time limit
        return
    if when == "before" and fname is not None:
        signal.signal(signal.SIGALRM, _on_alarm)
        signal.alarm(EXAMPLE_TIME_LIMIT)
    else:
        signal.alarm(0)
