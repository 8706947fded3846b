"""Run a benchmark of this tree and the same benchmark of an earlier git revision in one run,
alternating, so that before/after figures come from the same machine state.

    python benchmarks/baseline.py REV fmu_step_cost.py [its arguments] [--rounds N]

The revision's files come from `git archive REV` (build/bench/baseline/src); each side runs
its own copy of the script with its own tavmodel, tavtools and fmu_src, and builds its own
FMUs. Both outputs are printed in full, round by round, then a summary: for every output row
that starts with a label and goes on with numbers, the row of the round whose numbers were
lowest, compared column by column from the first one that differs (the least disturbed run),
before beside after.
"""

import re
import sys

from common import HERE, ROOT, baseline_tree, run_in

NUMBER = re.compile(r"^-?\d+(\.\d+)?(e[-+]?\d+)?$")


def rows(text):
    """{label: [numbers]} of the table rows: a label padded with two or more spaces, then
    numbers (as far as they go). A label that recurs (one case per step size, or in a second
    table) is keyed by its occurrence, "d1 [2]", so that rows of the same place in every round's
    output, and only those, are compared."""
    out = {}
    seen = {}
    for line in text.splitlines():
        parts = re.split(r"\s{2,}", line.strip(), maxsplit=1)
        if len(parts) < 2:
            continue
        nums = []
        for w in parts[1].split():
            if not NUMBER.match(w):
                break
            nums.append(float(w))
        if nums:
            seen[parts[0]] = n = seen.get(parts[0], 0) + 1
            out[parts[0] if n == 1 else f"{parts[0]} [{n}]"] = nums
    return out


def keep_best(best, new_rows):
    """Update best ({label: [numbers]}) with the rows of one more round where they are lower:
    compared column by column, so a first column the rounds share (a step size) passes the
    choice on to the first one they do not (the first timing)."""
    for label, nums in new_rows.items():
        if label not in best or nums < best[label]:
            best[label] = nums
    return best


def main():
    args = sys.argv[1:]
    rounds = 2
    if "--rounds" in args:
        i = args.index("--rounds")
        rounds = int(args[i + 1])
        del args[i : i + 2]
    if len(args) < 2:
        sys.exit(__doc__)
    rev, script, rest = args[0], args[1], args[2:]
    src = baseline_tree(rev)
    best = {"before": {}, "after": {}}
    for r in range(1, rounds + 1):
        for side, tree, path in (
            ("before", src, src / "benchmarks" / script),
            ("after", ROOT, HERE / script),
        ):
            print(
                f"== round {r}, {side} ({rev if side == 'before' else 'this tree'}): "
                f"{script} {' '.join(rest)}",
                flush=True,
            )
            out = run_in(tree, [path, *rest], cwd=tree, capture_output=True, text=True).stdout
            print(out, flush=True)
            keep_best(best[side], rows(out))
    print(
        f"== best of {rounds} rounds (per row, the round with the lowest numbers, first "
        f"differing column first)"
    )
    for label, after in best["after"].items():
        before = best["before"].get(label)
        if before is None:
            continue
        print(
            f"{label:<28} before {' '.join(f'{x:g}' for x in before):<40} "
            f"after {' '.join(f'{x:g}' for x in after)}"
        )


if __name__ == "__main__":
    main()
