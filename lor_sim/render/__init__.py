"""Offscreen rendering: backend choice, overlays, MP4 and filmstrip writers.

Importing this package does not import MuJoCo; call
:func:`lor_sim.render.backend.select_gl_backend` before anything imports it.
"""
