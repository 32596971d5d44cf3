"""Quiet mode (``--no-progress``): no progress bars, no Drake INFO lines.

Besides the command's own bars, the embedding model's loading bar
(transformers' "Loading weights", through huggingface_hub's progress-bar switch)
and Drake's INFO messages (pydrake logs through Python's ``drake`` logger) go
quiet. The switch is an environment variable too (``PACT_QUIET=1``), so that
sweep workers started afterwards inherit it (:func:`apply_inherited`).
"""

from __future__ import annotations

import logging
import os
import sys

QUIET_ENV = "PACT_QUIET"


def quiet() -> None:
    """Silence progress bars and INFO logging in this process and its future children."""
    os.environ[QUIET_ENV] = "1"
    os.environ["HF_HUB_DISABLE_PROGRESS_BARS"] = "1"  # read when huggingface_hub loads
    os.environ.setdefault("TRANSFORMERS_VERBOSITY", "error")
    drake = logging.getLogger("drake")  # pydrake logs here (and sets its level on import,
    if _below_warning not in drake.filters:  # so a filter, which that leaves alone)
        drake.addFilter(_below_warning)
    if "pydrake" in sys.modules:
        drake.setLevel(logging.WARNING)  # pydrake syncs its C++ spdlog level to this
    for name in ("sentence_transformers", "transformers", "huggingface_hub"):
        logging.getLogger(name).setLevel(logging.WARNING)
    if "huggingface_hub" in sys.modules:  # already loaded: switch its bars off too
        from huggingface_hub.utils import disable_progress_bars

        disable_progress_bars()
    if "transformers" in sys.modules:
        from transformers.utils import logging as hf_logging

        hf_logging.disable_progress_bar()


def _below_warning(record: logging.LogRecord) -> bool:
    """A logging filter: keep warnings and errors only."""
    return record.levelno >= logging.WARNING


def apply_inherited() -> None:
    """:func:`quiet` where the parent process asked for it (``PACT_QUIET=1``)."""
    if os.environ.get(QUIET_ENV) == "1":
        quiet()
