"""Property test: no malformed demonstration file produces a traceback or a partial output."""

import json

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lor_sim.cli import main
from lor_sim.lor.experts import record_demonstration

VALID = record_demonstration("suboptimal", "transition-rewards", seed=1, steps=12).to_dict()
FIELDS = ["x", "a", "r", "y"]
JUNK = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-5, 20),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8),
    st.sampled_from(["(0, 0)", "(c, b)", "(q, b)", "GL", "XX", "(B,B)", "", "NaN"]),
    st.lists(st.integers(), max_size=2),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
)


@st.composite
def malformed_documents(draw):
    doc = json.loads(json.dumps(VALID))
    for _ in range(draw(st.integers(1, 3))):
        where = draw(st.sampled_from(["top", "step", "steps", "drop-top", "drop-step", "kind"]))
        if where == "top":
            doc[draw(st.sampled_from(["format", "version", "kind", "world", "seed", "expert"]))] = draw(JUNK)
        elif where == "drop-top":
            doc.pop(draw(st.sampled_from(["format", "version", "kind", "steps"])), None)
        elif where == "kind":
            doc["kind"] = draw(st.sampled_from(["states", "state-actions", "transitions", "transition-rewards"]))
        elif where == "steps":
            doc["steps"] = draw(st.one_of(JUNK, st.just([]), st.lists(JUNK, max_size=3)))
        elif isinstance(doc.get("steps"), list) and doc["steps"]:
            i = draw(st.integers(0, len(doc["steps"]) - 1))
            step = doc["steps"][i]
            if isinstance(step, dict):
                if where == "drop-step":
                    step.pop(draw(st.sampled_from(FIELDS)), None)
                else:
                    step[draw(st.sampled_from(FIELDS + ["z"]))] = draw(JUNK)
    text = json.dumps(doc, allow_nan=True)
    cut = draw(st.one_of(st.none(), st.integers(0, len(text))))
    return text if cut is None else text[:cut]


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=malformed_documents(), method=st.sampled_from(["4.1.1", "4.1.2", "4.1.3", "4.1.4", "4.2.1"]))
def test_malformed_demonstrations_fail_cleanly(tmp_path_factory, capsys, text, method):
    folder = tmp_path_factory.mktemp("malformed")
    demo = folder / "demo.json"
    demo.write_text(text)
    out = folder / "out.json"
    code = main(["learn", "--method", method, "--demo", str(demo), "--steps", "20", "--json", str(out)])
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    assert sorted(p.name for p in folder.iterdir()) == (["demo.json", "out.json"] if code == 0 else ["demo.json"])
    if code == 0:  # the mutation happened to leave a valid demonstration
        assert json.loads(out.read_text())["method"] == method
    else:
        assert code == 2
        lines = captured.err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error:")
