"""One registry of methods: every id a command takes, the demonstration it reads, its behaviour."""

from pathlib import Path

from lor_sim.lor.demonstration import KINDS
from lor_sim.lor.initial_q import initial_q
from lor_sim.lor.registry import (KNOWN_TASK_METHODS, LEARNERS, METHOD_IDS, METHODS, REGISTRY, TAXONOMY, caption_of,
                                  method, taxonomy_markdown)

DOCS = Path(__file__).resolve().parents[2] / "docs"


def test_ids_are_the_papers_methods_the_baseline_and_one_variant():
    assert METHOD_IDS == ("pure-rl", "4.1.1", "4.1.2", "4.1.3", "4.1.4", "4.2.1", "4.2.2", "4.2.2:state-action")
    assert KNOWN_TASK_METHODS == METHOD_IDS[:5] and LEARNERS == METHOD_IDS[:7]
    assert [m.id for m in TAXONOMY] == list(METHOD_IDS[1:7])
    assert method("4.2.2:state-action").base == "4.2.2" and method("4.2.2:state-action").reward == "state-action"
    assert caption_of("4.2.1") == "4.2.1: emulation" and method("4.2.2").label == "4.2.2 r(x)"


def test_each_method_reads_a_demonstration_kind_the_format_has():
    for m in METHODS:
        assert m.demo_kind in KINDS or (m.id == "pure-rl" and m.demo_kind is None)
        assert m.task == ("known" if m.id in KNOWN_TASK_METHODS else "unknown")
        assert REGISTRY[m.base].base == m.base


def test_an_unknown_id_names_the_ids_there_are():
    import pytest

    with pytest.raises(ValueError, match="4.2.2:state-action"):
        method("4.3")


def test_initial_q_reads_the_kind_the_registry_names():
    """The known-task learners refuse a demonstration poorer than the registry's kind."""
    import numpy as np
    import pytest

    from lor_sim.game.rules import reward_vector, transition_matrix
    from lor_sim.lor.demonstration import DemonstrationError
    from lor_sim.lor.experts import record_demonstration
    from lor_sim.mdp.qlearning import QLearningConfig

    states = record_demonstration("optimal", "states", 0, 20)
    for m in KNOWN_TASK_METHODS[1:]:
        if REGISTRY[m].demo_kind == "states":
            assert np.isfinite(initial_q(m, states, transition_matrix(), reward_vector(), QLearningConfig())).all()
        else:
            with pytest.raises(DemonstrationError, match=REGISTRY[m].demo_kind):
                initial_q(m, states, transition_matrix(), reward_vector(), QLearningConfig())


def test_the_methods_page_lists_the_registry():
    assert taxonomy_markdown(METHODS) in (DOCS / "methods.md").read_text()
