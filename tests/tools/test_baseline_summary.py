"""benchmarks/baseline.py's summary: before/after rows are matched by their place in the output,
and each side's best round is chosen on the first column that differs (the first timing), so a
figure in the summary is one a round printed for that row."""

import baseline

ROUND = """case  h  none us  changing us
d1  0.01  {a}  {b}
d1  0.1  {c}  {d}
constant inputs
d1  0.01  {e}
"""


def test_a_recurring_label_is_keyed_by_its_place():
    rows = baseline.rows(ROUND.format(a=12.0, b=39.8, c=12.2, d=38.6, e=18.8))
    assert rows == {"d1": [0.01, 12.0, 39.8], "d1 [2]": [0.1, 12.2, 38.6], "d1 [3]": [0.01, 18.8]}


def test_the_best_round_is_chosen_on_the_first_differing_column():
    # round 2 is less disturbed on the first row; with h first, a choice on the first number
    # alone would keep round 1 for every row
    r1 = baseline.rows(ROUND.format(a=13.0, b=40.0, c=12.0, d=38.0, e=19.0))
    r2 = baseline.rows(ROUND.format(a=12.0, b=41.0, c=12.5, d=37.0, e=18.0))
    best = baseline.keep_best(baseline.keep_best({}, r1), r2)
    assert best == {"d1": r2["d1"], "d1 [2]": r1["d1 [2]"], "d1 [3]": r2["d1 [3]"]}
