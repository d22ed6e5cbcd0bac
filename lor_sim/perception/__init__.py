"""The imitator watches (the paper's Fig. 1): states and actions recognised from the camera.

The recognition block between the demonstrator and the learner.  It sees what a calibrated
real camera gives -- ``(H, W, 3)`` uint8 RGB frames and an OpenCV calibration -- and a
description of the table as data; it imports numpy and OpenCV only, never the simulator.

* :mod:`~lor_sim.perception.geometry` -- ``CameraCalibration`` (``K``, distortion,
  ``rvec``/``tvec``, size) and ``TableDescription`` (surface height, slots -- two, or N in
  a row --, objects, the table's drawing as boxes);
* :mod:`~lor_sim.perception.pixels` -- white balance against the table, pixels named by colour;
* :mod:`~lor_sim.perception.registration` -- the camera's pose corrected from the table;
* :mod:`~lor_sim.perception.state` -- one frame at rest -> one of the 16 states (of
  ``Game(slots=N)``'s states on a table of N slots);
* :mod:`~lor_sim.perception.action` -- the frames of one primitive -> one of the 6 actions
  (of the 3N);
* :mod:`~lor_sim.perception.segment` -- a continuous video cut into primitives;
* :mod:`~lor_sim.perception.watch` -- the watcher: a video -> states and actions;
* :mod:`~lor_sim.perception.frames` -- reading videos; :mod:`~lor_sim.perception.degrade` --
  a worse camera; :mod:`~lor_sim.perception.debug` -- evidence drawn on frames.

Every recogniser returns a label (``None`` when it cannot tell), a confidence, a reason and
its evidence; it never guesses silently.
"""
