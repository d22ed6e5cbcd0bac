"""``lor-sim studio``: a person demonstrates to the robot in the browser; a method learns; the robot imitates.

* :mod:`~lor_sim.studio.session` -- what the studio does, without the web;
* :mod:`~lor_sim.studio.demonstration` -- the person's demonstration of many games, its recording, undo, open;
* :mod:`~lor_sim.studio.comparison` -- the imitations set beside the person, in a table and in words;
* :mod:`~lor_sim.studio.replaying` -- an opened recording replayed on the table, the watched film frame by frame;
* :mod:`~lor_sim.studio.protocol` -- the messages a page or a script sends;
* :mod:`~lor_sim.studio.server` -- the page, the WebSocket and the worker that runs the robot;
* :mod:`~lor_sim.studio.files` -- the saved files, sent by a server of their own;
* :mod:`~lor_sim.studio.view` -- the robot live in MuJoCo Studio's web viewer, and the real-time clock;
* :mod:`~lor_sim.studio.client` -- a script's (or a notebook's) side of the protocol;
* :mod:`~lor_sim.studio.app` -- all of it started together.
"""
