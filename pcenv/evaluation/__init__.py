"""The evaluation protocol for controllers and learned policies (see :mod:`pcenv.evaluation.protocol`)."""

from pcenv.evaluation.protocol import (
    DEFAULT_EPISODES,
    TEST_SEED,
    TEST_SPEEDS_KMH,
    evaluate,
    format_table,
    public,
    summary_by_controller,
)

__all__ = ["DEFAULT_EPISODES", "TEST_SEED", "TEST_SPEEDS_KMH", "evaluate", "format_table", "public",
           "summary_by_controller"]
