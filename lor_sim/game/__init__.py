"""The recycling game of the paper's §5: names, rules and a Gymnasium env."""

from lor_sim.game.labels import (
    ACTIONS,
    EMPTY_INDEX,
    EMPTY_TABLE,
    N_ACTIONS,
    N_STATES,
    OBJECTS,
    STATES,
    action_index,
    slots_of,
    state_index,
    state_label,
    state_of,
)
from lor_sim.game.spec import MAX_SLOTS, MIN_SLOTS, PAPER_GAME, Game, GameError, game_from_dict
from lor_sim.game.rules import (
    GAMMA,
    GOAL_REWARD,
    NON_EMPTY_STATES,
    STEP_REWARD,
    outcome,
    reward_vector,
    transition_matrix,
)

__all__ = [
    "ACTIONS",
    "EMPTY_INDEX",
    "EMPTY_TABLE",
    "GAMMA",
    "Game",
    "GameError",
    "MAX_SLOTS",
    "MIN_SLOTS",
    "PAPER_GAME",
    "game_from_dict",
    "GOAL_REWARD",
    "N_ACTIONS",
    "N_STATES",
    "NON_EMPTY_STATES",
    "OBJECTS",
    "STATES",
    "STEP_REWARD",
    "action_index",
    "outcome",
    "reward_vector",
    "slots_of",
    "state_index",
    "state_label",
    "state_of",
    "transition_matrix",
]
