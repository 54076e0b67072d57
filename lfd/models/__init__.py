"""Learned models (CVR-ZS grasp regressors, detector, prompt classifier); torch only, no other lfd rooms."""
