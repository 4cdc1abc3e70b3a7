#!/usr/bin/env python3
"""Leave-one-out check of rcf's defaults on the BROAD trials (docs/estimators.md, "Real recordings").

For each trial: the parameter pair (tau_acc, tau_mag) of a small grid with the best mean total
error on the other six trials is chosen, and the held-out trial is scored with it. Prints the
held-out scores, the pair each fold chose and the scores of the shipped defaults.

    python3 scripts/broad_leave_one_out.py build/dev/tests/broad_eval build/dev/tests/data/broad
"""
import itertools
import subprocess
import sys

TAU_ACC = [2.0, 3.0, 4.5]
TAU_MAG = [6.0, 9.0, 13.0]
DEFAULT = (3.0, 9.0)


def scores(driver, data, tau_acc, tau_mag):
    out = subprocess.run(
        [driver, data, "rcf", "--replay", "--param", f"tau_acc={tau_acc}", "--param",
         f"tau_mag={tau_mag}"], check=True, capture_output=True, text=True).stdout
    rows = {}
    for line in out.splitlines():
        parts = line.split()
        if parts and parts[0] != "mean":
            rows[parts[0]] = float(parts[2])
    return rows


def main():
    driver, data = sys.argv[1], sys.argv[2]
    grid = {p: scores(driver, data, *p) for p in itertools.product(TAU_ACC, TAU_MAG)}
    trials = sorted(next(iter(grid.values())))
    print("| held-out trial | chosen on the other six (tau_acc, tau_mag) | held-out total | defaults (3, 9) |")
    print("|---|---|---|---|")
    held, default = [], []
    for t in trials:
        others = [u for u in trials if u != t]
        best = min(grid, key=lambda p: sum(grid[p][u] for u in others) / len(others))
        held.append(grid[best][t])
        default.append(grid[DEFAULT][t])
        print(f"| {t} | {best[0]:g} s, {best[1]:g} s | {grid[best][t]:.2f} | {grid[DEFAULT][t]:.2f} |")
    print(f"| mean | | {sum(held) / len(held):.2f} | {sum(default) / len(default):.2f} |")


if __name__ == "__main__":
    main()
