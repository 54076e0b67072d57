"""Evaluation: runners (`pour`), pure metrics (`metrics`) and result tables (`tables`)."""
