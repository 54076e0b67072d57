"""Evaluation: one trial runner (`runner`), one results writer (`report`), a small module per
task (`pour`, `pick`: its meter, failure reasons and tables), pure metrics (`metrics`).

The task modules register their hooks in `runner.TASKS` when this package imports them.
"""

from lfd.eval import mobile, pick, pour  # noqa: F401  register the tasks' hooks
