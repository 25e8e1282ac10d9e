"""Visualisation: rerun recordings of trials and the learning-curve plot."""
