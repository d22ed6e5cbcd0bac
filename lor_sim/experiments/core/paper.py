"""The paper's published numbers, and the demonstrations our versions of its tables are learnt from."""

PAPER_TABLE1 = {
    "pure-rl": {"optimal": 0.346, "suboptimal": 0.324},
    "4.1.1": {"optimal": 0.415, "suboptimal": 0.405},
    "4.1.2": {"optimal": 0.415, "suboptimal": 0.375},
    "4.1.3": {"optimal": 0.415, "suboptimal": 0.390},
    "4.1.4": {"optimal": 0.420, "suboptimal": 0.410},
}
"""Table 1 of the paper: fraction of the 200 learning steps spent at the empty table."""

PAPER_TABLE2 = {
    "optimal": ["TL", "TR", "GR", "KR", "TL", "TR", "TL", "TL", "GL", "TR", "GR", "GL", "KL", "TR", "GR", "KL"],
    "suboptimal": ["TL", "TR", "GR", "KR", "TL", "TL", "TL", "TL", "GL", "TR", "GR", "GL", "KL", "TR", "KL", "KL"],
}
PAPER_TABLE3 = {
    "optimal": ["TL", "TR", "GR", "KR", "TL", "TR", "TL", "TL", "GL", "TR", "GR", "GL", "KL", "TR", "GR", "KL"],
    "suboptimal": ["TL", "TL", "TR", "KR", "KL", "GL", "TR", "TR", "TL", "GL", "GR", "KR", "KL", "KL", "TL", "TR"],
    "no-model": ["TL", "TL", "GR", "KR", "TL", "TL", "TL", "TR", "GL", "TL", "TR", "KL", "TR", "KL", "TL", "TR"],
}
"""The paper's Tables 2 and 3, row by row in state order (0, 0) ... (b, b)."""

TABLE_DEMO_SEED = {"optimal": 0, "suboptimal": 1}
"""Seeds of the demonstrations behind Tables 2 and 3 (offset by ``--seed``)."""

TABLE_DEMO_STEPS = 300
"""Expert steps behind the demonstrations of Tables 2 and 3: long enough to visit all
15 non-empty states with high probability (each game starts uniformly; the tables
report the coverage), so every state's action is demonstrated as in the paper."""
