#!/usr/bin/env python3
"""A Markdown table of a campaign's success over two of its keys, from its results.csv.

    python3 scripts/campaign_table.py DIR/results.csv ROW_KEY COL_KEY [KEY=VALUE ...]

Each cell is `successes/runs` (the `success` column: outcome `finished` with at most the
campaign's `success_spin_ratio` of the spin left) and the median final spin ratio of its runs;
KEY=VALUE keeps only the rows where column KEY is VALUE (as results.csv writes it). Rows and
columns come in the order they first appear in the table (the campaign's order). Standard
library only.
"""

import csv
import statistics
import sys


def main(argv: list[str]) -> int:
    if len(argv) < 4:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    path, row_key, col_key = argv[1:4]
    filters = [a.split("=", 1) for a in argv[4:]]
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    for k in [row_key, col_key] + [k for k, _ in filters]:
        if rows and k not in rows[0]:
            print(f"{path}: no column '{k}'", file=sys.stderr)
            return 2
    rows = [r for r in rows if all(r[k] == v for k, v in filters)]
    row_vals = list(dict.fromkeys(r[row_key] for r in rows))
    col_vals = list(dict.fromkeys(r[col_key] for r in rows))
    cells: dict[tuple[str, str], list[dict]] = {}
    for r in rows:
        cells.setdefault((r[row_key], r[col_key]), []).append(r)

    def cell(rs: list[dict]) -> str:
        if not rs:
            return "-"
        ok = sum(r["success"] == "true" for r in rs)
        spins = [float(r["spin_ratio"]) for r in rs if r["spin_ratio"]]
        med = f" ({statistics.median(spins):.3f})" if spins else ""
        return f"{ok}/{len(rs)}{med}"

    print(f"| {row_key} \\ {col_key} | " + " | ".join(col_vals) + " |")
    print("|---|" + "---:|" * len(col_vals))
    for rv in row_vals:
        print(f"| {rv} | " + " | ".join(cell(cells.get((rv, cv), [])) for cv in col_vals) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
