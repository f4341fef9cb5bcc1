"""The benchmark: agents vs the model-based baseline on tracking and energy."""

from .report import write_report
from .run import run_suite
from .suite import load_suite, validate_suite

__all__ = ["load_suite", "validate_suite", "run_suite", "write_report"]
