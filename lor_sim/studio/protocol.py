"""The studio's messages: what a page (or a script) sends, checked before anything runs.

Every message is one JSON object with a ``type``.  :func:`parse` turns the text of one
WebSocket message into a :class:`Request` or raises :class:`ProtocolError` saying what
was wrong and where; the server answers that with a ``refused`` message and a log line,
and goes on.  The server's own messages are listed in ``README.md`` ("The studio").

Requests (``?``: optional):

=================  ===========================================================================
``new_game``       ``state?`` a state label of the game (random non-empty when absent):
                   the robot arranges it and a game is added to the demonstration.
``act``            ``action`` one of the six primitives (``TL`` ... ``GR``): queued behind
                   the one running; refused when the queue is full or the robot imitates.
``save``           ``kind`` one of the four demonstration kinds, ``name?`` ``[A-Za-z0-9_-]``
                   (1-64), ``video?`` bool: the demonstration JSON, its recording ``.npz``
                   and, with ``video``, its camera video.
``learn``          ``method`` a registered method id, ``source?`` ``"person"`` (default) or a
                   scripted expert's name, ``alpha?`` > 0 (4.2.2), ``reward?`` ``"state"`` or
                   ``"state-action"`` (4.2.2).
``imitate``        ``methods?`` learnt method ids (default: every one learnt), ``start?`` a
                   state label, ``mode?`` ``"play"`` (default) or ``"step"``.
``step``           one primitive of the paused imitation.
``play``           the paused imitation goes on.
``pause``          the imitation stops after its running primitive.
``watch``          the demonstration as the camera-based watcher reads it.
``undo``           the open game's last primitive is taken away (the robot set back).
``clear``          an empty demonstration (the page asks first).
``files``          the demonstration files in the output folder, to this tab.
``open``           ``name`` one of those files (``[A-Za-z0-9_.-]``, ending ``.json``): it becomes
                   the demonstration.
``replay``         ``mode?`` ``"play"`` or ``"step"``: the opened recording played on the table.
``camera``         ``camera`` a scene camera (``front``, ``top``, ``side``, ``behind``): the view.
``take_control``   this tab controls the robot if no other tab does.
``status``         the current status, to this tab.
=================  ===========================================================================
"""

from __future__ import annotations

import enum
import json
import math
import re
from dataclasses import dataclass, field


class RequestType(str, enum.Enum):
    """What a page or a script may send (the table above); the page's JavaScript is checked
    against it by the tests."""

    NEW_GAME = "new_game"
    ACT = "act"
    SAVE = "save"
    LEARN = "learn"
    IMITATE = "imitate"
    STEP = "step"
    PLAY = "play"
    PAUSE = "pause"
    WATCH = "watch"
    TAKE_CONTROL = "take_control"
    STATUS = "status"
    UNDO = "undo"
    CLEAR = "clear"
    FILES = "files"
    OPEN = "open"
    REPLAY = "replay"
    CAMERA = "camera"


class Event(str, enum.Enum):
    """What the server sends (:func:`encode` refuses any other type)."""

    WELCOME = "welcome"
    STATUS = "status"
    ROLE = "role"
    QUEUED = "queued"
    REFUSED = "refused"
    ERROR = "error"
    NEW_GAME = "new_game"
    PRIMITIVE_STARTED = "primitive_started"
    PRIMITIVE_DONE = "primitive_done"
    SAVED = "saved"
    LEARNT = "learnt"
    IMITATION_STARTED = "imitation_started"
    IMITATION_STEP = "imitation_step"
    IMITATION_DONE = "imitation_done"
    WATCHED = "watched"
    PROGRESS = "progress"
    UNDONE = "undone"
    CLEARED = "cleared"
    FILES = "files"
    OPENED = "opened"
    REPLAY_STARTED = "replay_started"
    REPLAY_STEP = "replay_step"
    REPLAY_DONE = "replay_done"
    CAMERA = "camera"


class Role(str, enum.Enum):
    """A tab's part: the one that controls the robot, or one that watches."""

    CONTROLLER = "controller"
    WATCHER = "watcher"


EVENTS = frozenset(e.value for e in Event)
SHOWN = 200
"""Characters of a refused value a reason (and its log line) shows at most."""


def shown(value) -> str:
    """``repr(value)``, cut to :data:`SHOWN` characters (a refused 10 000-character type is not echoed whole)."""
    text = repr(value)
    return text if len(text) <= SHOWN else f"{text[:SHOWN]}... ({len(text)} characters)"

MAX_MESSAGE_BYTES = 16_384
NAME = re.compile(r"^[A-Za-z0-9_-]{1,64}$")
FILE_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.-]{0,127}\.json$")
"""A demonstration file in the output folder: a name, never a path."""
CAMERAS = ("front", "top", "side", "behind")
MAX_ALPHA = 1e3

R = RequestType
FIELDS: dict[str, dict[str, tuple[type, ...]]] = {
    R.NEW_GAME.value: {"state": (str, type(None))},
    R.ACT.value: {"action": (str,)},
    R.SAVE.value: {"kind": (str,), "name": (str, type(None)), "video": (bool,)},
    R.LEARN.value: {"method": (str,), "source": (str,), "alpha": (int, float, type(None)),
                    "reward": (str, type(None))},
    R.IMITATE.value: {"methods": (list, type(None)), "start": (str, type(None)), "mode": (str,)},
    R.OPEN.value: {"name": (str,)},
    R.REPLAY.value: {"mode": (str,)},
    R.CAMERA.value: {"camera": (str,)},
    **{t.value: {} for t in (R.STEP, R.PLAY, R.PAUSE, R.WATCH, R.TAKE_CONTROL, R.STATUS, R.UNDO, R.CLEAR,
                             R.FILES)},
}
"""Each request type's fields and the JSON types they take."""
REQUIRED = {R.ACT.value: ("action",), R.SAVE.value: ("kind",), R.LEARN.value: ("method",),
            R.OPEN.value: ("name",), R.CAMERA.value: ("camera",)}
CONTROL = frozenset(t.value for t in (R.NEW_GAME, R.ACT, R.SAVE, R.LEARN, R.IMITATE, R.STEP, R.PLAY, R.PAUSE,
                                      R.WATCH, R.UNDO, R.CLEAR, R.OPEN, R.REPLAY, R.CAMERA))
"""Requests only the tab in control may send (the others watch)."""


class ProtocolError(ValueError):
    """A message the studio cannot take; the text says why."""


@dataclass(frozen=True)
class Request:
    type: str
    fields: dict = field(default_factory=dict)

    def get(self, name, default=None):
        value = self.fields.get(name)
        return default if value is None else value


def parse(text: str | bytes, *, actions: tuple[str, ...], states: tuple[str, ...], kinds: tuple[str, ...],
          methods: tuple[str, ...], sources: tuple[str, ...]) -> Request:
    """The request in ``text`` with every field checked against the game and the registry."""
    if isinstance(text, bytes):
        raise ProtocolError("binary messages are not taken; send JSON text")
    if len(text.encode()) > MAX_MESSAGE_BYTES:
        raise ProtocolError(f"message of {len(text.encode())} bytes; at most {MAX_MESSAGE_BYTES}")
    try:
        message = json.loads(text, parse_constant=_no_constant)
    except (json.JSONDecodeError, ValueError) as err:
        raise ProtocolError(f"not JSON: {err}") from None
    except RecursionError:
        raise ProtocolError("not JSON this studio reads: nested too deeply") from None
    if not isinstance(message, dict):
        raise ProtocolError(f"a message is a JSON object, got {type(message).__name__}")
    kind = message.get("type")
    if kind not in FIELDS:
        raise ProtocolError(f"unknown message type {shown(kind)}; expected one of {', '.join(FIELDS)}")
    allowed = FIELDS[kind]
    extra = sorted(set(message) - set(allowed) - {"type"})
    if extra:
        raise ProtocolError(f"{kind}: unknown field(s) {shown(', '.join(extra))}")
    for name in REQUIRED.get(kind, ()):
        if message.get(name) is None:
            raise ProtocolError(f"{kind}: field {name!r} is required")
    for name, value in message.items():
        if name == "type":
            continue
        if isinstance(value, bool) and bool not in allowed[name]:
            raise ProtocolError(f"{kind}: field {name!r} must be {_names(allowed[name])}, got a boolean")
        if not isinstance(value, allowed[name]):
            raise ProtocolError(f"{kind}: field {name!r} must be {_names(allowed[name])}, got {type(value).__name__}")
    fields = {k: v for k, v in message.items() if k != "type"}
    _check_values(kind, fields, actions, states, kinds, methods, sources)
    return Request(kind, fields)


def _check_values(kind, fields, actions, states, kinds, methods, sources) -> None:
    def one_of(name, value, choices):
        if value not in choices:
            raise ProtocolError(f"{kind}: {name} {shown(value)} is not one of {', '.join(choices)}")

    if fields.get("state") is not None:
        one_of("state", fields["state"], states)
    if fields.get("start") is not None:
        one_of("start", fields["start"], states)
    if kind == "act":
        one_of("action", fields["action"], actions)
    if kind == "save":
        one_of("kind", fields["kind"], kinds)
        if fields.get("name") is not None and not NAME.match(fields["name"]):
            raise ProtocolError(f"save: name {shown(fields['name'])} must be 1-64 letters, digits, '-' or '_'")
    if kind == "learn":
        one_of("method", fields["method"], methods)
        if "source" in fields:
            one_of("source", fields["source"], sources)
        alpha = fields.get("alpha")
        if alpha is not None and not (math.isfinite(alpha) and 0 < alpha <= MAX_ALPHA):
            raise ProtocolError(f"learn: alpha must be a number in (0, {MAX_ALPHA:g}], got {alpha!r}")
        if fields.get("reward") is not None:
            one_of("reward", fields["reward"], ("state", "state-action"))
    if kind == "imitate":
        for m in fields.get("methods") or ():
            if not isinstance(m, str):
                raise ProtocolError(f"imitate: methods must be method ids, got {shown(m)}")
            one_of("method", m, methods)
    if kind in ("imitate", "replay") and "mode" in fields:
        one_of("mode", fields["mode"], ("play", "step"))
    if kind == "open" and not FILE_NAME.match(fields["name"]):
        raise ProtocolError(f"open: name {shown(fields['name'])} must be a file name ending .json in the output "
                            "folder (letters, digits, '.', '-', '_'; no path)")
    if kind == "camera":
        one_of("camera", fields["camera"], CAMERAS)


def _names(types: tuple[type, ...]) -> str:
    words = {str: "a string", bool: "true or false", int: "a number", float: "a number", list: "a list",
             type(None): "null"}
    return " or ".join(dict.fromkeys(words[t] for t in types))


def _no_constant(token: str):
    raise ValueError(f"{token} is not a JSON number")


def encode(message_type: str, /, **fields) -> str:
    """One server message (an :class:`Event`) as JSON text (no NaN: a non-finite number is sent as null)."""
    kind = message_type.value if isinstance(message_type, enum.Enum) else message_type
    if kind not in EVENTS:
        raise ValueError(f"{kind!r} is not a message the server sends; the events are {', '.join(sorted(EVENTS))}")
    return json.dumps(plain({"type": kind, **fields}), allow_nan=False)


def plain(value):
    """``value`` with numpy numbers and arrays as Python ones and a non-finite float as ``None``."""
    import numpy as np

    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [plain(v) for v in value]
    if isinstance(value, enum.Enum):
        return value.value
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    return value


__all__ = ["CONTROL", "EVENTS", "FIELDS", "MAX_MESSAGE_BYTES", "Event", "ProtocolError", "Request", "RequestType",
           "Role", "encode", "parse", "plain", "shown"]
