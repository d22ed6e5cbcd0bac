"""Experiments that compose the layers: tables, figures, model estimation, demo, reports."""
