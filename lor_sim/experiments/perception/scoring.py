"""What the watcher saw, scored against what was done on the robot (ground truth).

Shared by ``perception-eval``, ``perception-sweep`` and the tables learnt from the camera
(:mod:`lor_sim.experiments.perception.camera_tables`).  A watched motion is matched to the true
primitive whose frames it overlaps most (:func:`match`); per true primitive, the state
before it, its action and (for the last) the state after are scored (:func:`score`).  A
reading counts as correct only with the right label; ``unknown`` (and ``missed``: no motion
seen for the primitive) is counted apart, and everything else is wrong (:func:`counts`).
"""

from __future__ import annotations

import json

import numpy as np

UNKNOWN = "unknown"
MISSED = "missed"


def match(spans: list[tuple[int, int]], motions: list[tuple[int, int]]) -> dict[int, int]:
    """True primitive index -> watched motion index, by largest frame overlap, one to one, in order."""
    out, used = {}, set()
    for k, (b, e) in enumerate(spans):
        best, overlap = None, 0
        for j, (s, t) in enumerate(motions):
            o = min(e, t) - max(b, s)
            if o > overlap and j not in used:
                best, overlap = j, o
        if best is not None:
            out[k] = best
            used.add(best)
    return out


def label(reading) -> str:
    """A reading's label, ``unknown`` where it has none."""
    return reading.label if reading.label is not None else UNKNOWN


def score(filmed: dict, watched) -> dict:
    """Per true primitive of ``filmed`` (:func:`~lor_sim.experiments.episodes.truth.film_episode`):
    the state before it, its action, and (for the last) the state after, as ``watched`` (a
    :class:`~lor_sim.perception.watch.WatchResult`) read them; and the spurious motions."""
    motions = [(m.start, m.end) for m in watched.motions]
    matched = match(filmed["spans"], motions)
    states, actions = [], []
    steps = filmed["steps"]
    for k, (x, a, y) in enumerate(steps):
        if k in filmed["faulted"]:
            continue
        j = matched.get(k)
        if j is None:
            actions.append({"step": k, "truth": a, "seen": MISSED, "confidence": 0.0, "reason": "no motion seen"})
            states.append({"step": k, "truth": x, "seen": MISSED, "confidence": 0.0, "reason": "no motion seen"})
            continue
        act, before = watched.actions[j], watched.states[j]
        actions.append({"step": k, "truth": a, "seen": label(act), "confidence": act.confidence,
                        "reason": act.reason, "motion": j, "features": act.to_dict()["features"]})
        states.append({"step": k, "truth": x, "seen": label(before), "confidence": before.confidence,
                       "reason": before.reason, "rest": j, "frame": watched.state_frames[j]})
    if steps and (len(steps) - 1) not in filmed["faulted"] and matched.get(len(steps) - 1) is not None:
        j = matched[len(steps) - 1] + 1
        if j < len(watched.states):
            final = watched.states[j]
            states.append({"step": len(steps), "truth": steps[-1][2], "seen": label(final),
                           "confidence": final.confidence, "reason": final.reason, "rest": j,
                           "frame": watched.state_frames[j]})
    return {"states": states, "actions": actions, "spurious_motions": len(motions) - len(matched)}


def counts(records: list[dict]) -> dict:
    """``n``, ``correct``, ``unknown`` (or missed) and ``wrong`` of scored readings."""
    n = len(records)
    correct = sum(r["seen"] == r["truth"] for r in records)
    unknown = sum(r["seen"] in (UNKNOWN, MISSED) for r in records)
    return {"n": n, "correct": correct, "unknown": unknown, "wrong": n - correct - unknown}


def plain(data: dict) -> dict:
    """``data`` as JSON reads it back (numpy numbers as Python's)."""
    return json.loads(json.dumps(data, default=_json_default))


def _json_default(value):
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    raise TypeError(f"not JSON-serialisable: {type(value).__name__}")


__all__ = ["MISSED", "UNKNOWN", "counts", "label", "match", "plain", "score"]
