"""The studio's messages: every malformed one is refused with a reason, before anything runs."""

import json

import pytest

from lor_sim.game.spec import PAPER_GAME
from lor_sim.lor.demonstration import KINDS
from lor_sim.lor.registry import METHOD_IDS
from lor_sim.studio import protocol

CONTEXT = dict(actions=PAPER_GAME.actions, states=PAPER_GAME.states, kinds=KINDS, methods=METHOD_IDS,
               sources=("person", "optimal"))


def parse(message):
    return protocol.parse(message if isinstance(message, (str, bytes)) else json.dumps(message), **CONTEXT)


def test_well_formed_requests_parse_with_their_fields():
    assert parse({"type": "act", "action": "KR"}).fields == {"action": "KR"}
    request = parse({"type": "learn", "method": "4.2.2", "alpha": 2.5, "reward": "state-action", "source": "person"})
    assert (request.type, request.get("alpha"), request.get("reward")) == ("learn", 2.5, "state-action")
    assert parse({"type": "new_game"}).get("state") is None
    assert parse({"type": "new_game", "state": "(c, b)"}).get("state") == "(c, b)"
    assert parse({"type": "save", "kind": "states", "name": "my_demo-1", "video": True}).get("video") is True
    assert parse({"type": "imitate", "methods": ["4.2.1", "4.2.2"], "mode": "step"}).get("methods") == ["4.2.1",
                                                                                                        "4.2.2"]


@pytest.mark.parametrize("message, words", [
    ("{not json", "not JSON"),
    ('{"type": "learn", "method": "4.2.2", "alpha": NaN}', "NaN"),
    ("[1, 2]", "JSON object"),
    ("[" * 5000 + "]" * 5000, "nested too deeply"),
    (b"\x00\x01", "binary"),
    ({"type": "dance"}, "unknown message type 'dance'"),
    ({"action": "KR"}, "unknown message type None"),
    ({"type": "act"}, "'action' is required"),
    ({"type": "act", "action": "KX"}, "action 'KX' is not one of TL, TR, KL, KR, GL, GR"),
    ({"type": "act", "action": 3}, "field 'action' must be a string"),
    ({"type": "act", "action": "KR", "force": 9}, "unknown field(s) 'force'"),
    ({"type": "new_game", "state": "(x, y)"}, "state '(x, y)' is not one of"),
    ({"type": "save", "kind": "videos"}, "kind 'videos' is not one of"),
    ({"type": "save", "kind": "states", "name": "../../etc/passwd"}, "name '../../etc/passwd' must be"),
    ({"type": "save", "kind": "states", "video": "yes"}, "field 'video' must be true or false"),
    ({"type": "learn", "method": "4.9"}, "method '4.9' is not one of"),
    ({"type": "learn", "method": "4.2.2", "alpha": -1}, "alpha must be a number in (0, 1000]"),
    ({"type": "learn", "method": "4.2.2", "alpha": True}, "got a boolean"),
    ({"type": "learn", "method": "4.2.2", "source": "oracle"}, "source 'oracle' is not one of person, optimal"),
    ({"type": "imitate", "methods": [1]}, "methods must be method ids"),
    ({"type": "imitate", "mode": "fast"}, "mode 'fast' is not one of play, step"),
    ("x" * (protocol.MAX_MESSAGE_BYTES + 1), "at most"),
])
def test_malformed_messages_are_refused_saying_what_is_wrong(message, words):
    with pytest.raises(protocol.ProtocolError) as caught:
        parse(message)
    assert words in str(caught.value)


def test_server_messages_are_strict_json_with_numpy_values_and_no_nan():
    import numpy as np

    text = protocol.encode("learnt", alpha=float("nan"), policy=np.array([1, 2]), n=np.int64(3), ok=np.bool_(True),
                           rows=[{"r": np.float32(0.5)}])
    assert json.loads(text) == {"type": "learnt", "alpha": None, "policy": [1, 2], "n": 3, "ok": True,
                                "rows": [{"r": 0.5}]}
    assert "NaN" not in text


def test_every_request_type_is_documented_in_the_module_and_the_studios_page():
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[2] / "docs" / "studio.md").read_text()
    for kind in protocol.FIELDS:
        assert f"``{kind}``" in protocol.__doc__, kind
        assert f"`{kind}`" in readme, kind
