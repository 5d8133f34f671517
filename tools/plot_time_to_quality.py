#!/usr/bin/python3
"""The bar chart of tools/time_to_quality.sh (docs/performance.md "Time to quality").

  tools/plot_time_to_quality.py RESULTS.csv OUT.png   # OUT.png and OUT.svg

One bar per set-up of RESULTS.csv (time_to_quality.sh's --csv: one row per set-up): the seconds
to quality (the median over the repeats); a set-up that did not reach the bar within the cap is
drawn as a hatched grey bar up to the cap, marked "not reached in CAP s" with its best
evaluation (mndq_train's newest for single); a skipped or failed one has no bar, only its word.
"""
import os
import sys

from plot import fail, plt, read_csv, save  # tools/plot.py: matplotlib (Agg) and the helpers


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return None


def main(argv):
    if len(argv) != 3 or not argv[2].endswith(".png"):
        fail("usage: plot_time_to_quality.py RESULTS.csv OUT.png")
    rows = read_csv(argv[1])
    need = {"setup", "description", "status", "seconds_to_quality", "cap_s"}
    if not rows or not need <= set(rows[0]):
        fail(f"{argv[1]}: no rows, or not time_to_quality.sh's results (columns {sorted(need)})")

    cap = max(number(r["cap_s"]) or 0 for r in rows)
    fig, ax = plt.subplots(figsize=(max(7.0, 1.4 * len(rows) + 2), 4.5))
    top = 0
    for i, r in enumerate(rows):
        seconds = number(r["seconds_to_quality"])
        if r["status"] == "reached" and seconds is not None:
            ax.bar(i, seconds, color="tab:blue")
            ax.annotate(f"{seconds:.3g} s", (i, seconds), ha="center", va="bottom",
                        xytext=(0, 2), textcoords="offset points", fontsize=8)
        elif r["status"].startswith("not reached"):
            row_cap = number(r["cap_s"]) or cap
            ax.bar(i, row_cap, color="lightgrey", hatch="//", edgecolor="grey")
            top = max(top, row_cap)
            best = ""
            s, c = number(r.get("best_eval_success")), number(r.get("best_eval_collisions"))
            if s is not None and c is not None:
                which = "newest" if r["setup"] == "single" else "best"
                best = f"\n{which}: success {s:.2f},\ncollisions {c:.2f}"
            ax.annotate(f"not reached\nin {row_cap:g} s{best}", (i, row_cap / 2),
                        ha="center", va="center", fontsize=7,
                        bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.85})
        else:
            ax.annotate(r["status"].split(":")[0], (i, 0), ha="center", va="bottom",
                        xytext=(0, 4), textcoords="offset points", fontsize=8, rotation=90)
        top = max(top, seconds or 0)
    ax.set_xticks(range(len(rows)))
    ax.set_xticklabels([r["description"].replace(" (", "\n(") for r in rows], fontsize=8)
    ax.set_ylim(0, top * 1.12 if top > 0 else 1)
    ax.set_ylabel("seconds to quality (learner's clock)")
    first = rows[0]
    bar = first.get("until_quality", "").split(",")
    bar_text = f"success ≥ {bar[0]}, collisions ≤ {bar[1]}" if len(bar) == 2 else ""
    repeats = first.get("repeats", "1")
    ax.set_title(f"time to quality on {first.get('map', '').split('/')[-1]}: greedy {bar_text}"
                 f"\n(median of {repeats} repeat{'' if repeats == '1' else 's'}, cap {cap:g} s)",
                 fontsize=9)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    save(fig, os.path.dirname(argv[2]) or ".", os.path.basename(argv[2])[:-4], say=False)


if __name__ == "__main__":
    main(sys.argv)
