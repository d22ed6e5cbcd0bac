"""Offscreen rendering: backend choice, overlays, MP4 and filmstrip writers.

Modules (each usable on its own):

* :mod:`~lor_sim.render.backend` -- chooses ``MUJOCO_GL`` before MuJoCo is imported;
* :mod:`~lor_sim.render.camera` -- :class:`OffscreenRenderer`, frames of a named camera
  (importing it chooses the backend, then imports MuJoCo);
* :mod:`~lor_sim.render.overlay` -- :class:`Caption` and :func:`draw_caption` (OpenCV);
* :mod:`~lor_sim.render.video` -- :class:`VideoWriter`, H.264/yuv420p MP4 in real time;
* :mod:`~lor_sim.render.filmstrip` -- the Fig. 7-style filmstrip PNG;
* :mod:`lor_sim.io` -- temp-file-and-rename output used by all writers.

Importing this package does not import MuJoCo; only ``lor_sim.render.camera`` does,
after :func:`lor_sim.render.backend.select_gl_backend`.
"""
