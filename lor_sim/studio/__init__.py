"""``lor-sim studio``: a person demonstrates to the robot in the browser; a method learns; the robot imitates.

* :mod:`~lor_sim.studio.session` -- what the studio does, without the web;
* :mod:`~lor_sim.studio.protocol` -- the messages a page or a script sends;
* :mod:`~lor_sim.studio.server` -- the page, the WebSocket and the worker that runs the robot;
* :mod:`~lor_sim.studio.view` -- the robot live in MuJoCo Studio's web viewer, and the real-time clock;
* :mod:`~lor_sim.studio.client` -- a script's (or a notebook's) side of the protocol;
* :mod:`~lor_sim.studio.app` -- all of it started together.
"""
