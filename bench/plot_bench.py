#!/usr/bin/python3
"""Chart hexcollapse_bench results: measured cost per operation against the targets.

usage: /usr/bin/python3 bench/plot_bench.py RESULTS.json [OUT.png]

RESULTS.json is the output of `hexcollapse_bench --benchmark_format=json` (or --benchmark_out=...).
Writes the chart (default: RESULTS.png) and prints a markdown table of every case with its target.
Needs matplotlib (Debian: python3-matplotlib; use /usr/bin/python3, not a pyenv python).
"""
import json
import re
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# op -> (counter that the target is stated in, target value, label of the unit)
TARGETS = {
    "split_tet": ("ns_per_op", 150.0, "ns / op"),
    "split_face": ("ns_per_op", 250.0, "ns / op"),
    "split_edge": ("ns_per_tet", 100.0, "ns / incident tet"),
    "collapse_edge": ("ns_per_op", 2000.0, "ns / op"),
    "remove_vertex_split_tet": ("ns_per_op", None, "ns / op"),
}
CYCLE_SECONDS_TARGET = 3.0      # 10^6-tet refine/de-refine cycle
CYCLE_BYTES_TARGET = 200.0      # bytes per live tet at the peak
SIZE_COLORS = ["#9ecae1", "#4292c6", "#08519c", "#041f4a"]


def parse(path):
    with open(path) as f:
        data = json.load(f)
    # with --benchmark_repetitions, keep the repetition with the median time of each case
    reps = defaultdict(list)
    for b in data["benchmarks"]:
        if b.get("run_type", "iteration") != "iteration" or b.get("error_occurred"):
            continue
        reps[b.get("run_name", b["name"])].append(b)
    rows = []
    for group in reps.values():
        group.sort(key=lambda b: b["real_time"])
        b = group[len(group) // 2]
        name = b["name"].replace("/manual_time", "")
        parts = name.split("/")
        op = parts[0].removeprefix("BM_")
        args = {}
        for p in parts[1:]:
            m = re.fullmatch(r"(\w+):(\d+)", p)
            if m:
                args[m.group(1)] = int(m.group(2))
        rows.append({"op": op, "args": args, "b": b})
    return data.get("context", {}), rows


def fmt_ns(v):
    return f"{v / 1000:.1f}µ" if v >= 1000 else f"{v:.0f}"


def mesh_label(rows, tets_arg):
    for r in rows:
        if r["args"].get("tets") == tets_arg and "mesh_tets" in r["b"]:
            return f"{r['b']['mesh_tets'] / 1000:.0f}k tets"
    return f"~{tets_arg / 1000:.0f}k tets"


def panel_ops(ax, rows):
    """Headline: per op, the target and the measured value per mesh size (shuffled and id order)."""
    ops = [op for op in TARGETS if any(r["op"] == op for r in rows)]
    sizes = sorted({r["args"]["tets"] for r in rows if r["op"] in TARGETS and "tets" in r["args"]})
    width = 0.8 / (1 + 2 * len(sizes))
    for gi, op in enumerate(ops):
        counter, target, _ = TARGETS[op]
        x0 = gi - 0.4 + width / 2
        if target:
            ax.bar(x0, target, width, color="#bbbbbb", edgecolor="black", linewidth=0.5,
                   label="target" if gi == 0 else None)
            ax.text(x0, target * 1.08, fmt_ns(target), ha="center", va="bottom", fontsize=6.5)
        j = 1
        for si, size in enumerate(sizes):
            for seq in (0, 1):
                cand = [r for r in rows if r["op"] == op and r["args"].get("tets") == size
                        and r["args"].get("seq", 0) == seq and r["args"].get("ring", 0) == 0]
                x = x0 + j * width
                j += 1
                if not cand:
                    continue
                v = cand[0]["b"].get(counter)
                if v is None:
                    continue
                met = target is None or v <= target
                ax.bar(x, v, width, color=SIZE_COLORS[si % len(SIZE_COLORS)], edgecolor="black",
                       linewidth=0.5, hatch="//" if seq else None,
                       label=(f"{mesh_label(rows, size)}, " + ("id order" if seq else "shuffled"))
                       if gi == 0 else None)
                ax.text(x, v * 1.08, fmt_ns(v) + ("" if met else "✗"), ha="center", va="bottom",
                        fontsize=6.5, rotation=90, color="black" if met else "#b00000")
    ax.set_xticks(range(len(ops)))
    ax.set_xticklabels([f"{op}\n[{TARGETS[op][2]}]" for op in ops], fontsize=8)
    ax.set_yscale("log")
    ax.set_ylabel("ns (log scale)")
    ax.set_title("Local operations: measured vs target (✗ = target missed; ring:0 = any ring size)")
    ax.legend(fontsize=7, ncol=2, loc="upper left")
    ax.grid(axis="y", which="both", alpha=0.3)
    ax.set_ylim(top=ax.get_ylim()[1] * 3)


def panel_ring(ax, rows, op):
    counter, target, unit = TARGETS[op]
    by_size = defaultdict(list)
    for r in rows:
        k = r["args"].get("ring", 0)
        if r["op"] == op and k > 0 and r["args"].get("seq", 0) == 0:
            by_size[r["args"]["tets"]].append((k, r["b"].get(counter), r["b"]))
    n = max(len(by_size), 1)
    width = 0.8 / n
    for si, (size, pts) in enumerate(sorted(by_size.items())):
        pts.sort(key=lambda p: p[0])
        xs = [p[0] - 0.4 + width * (si + 0.5) for p in pts]
        ax.bar(xs, [p[1] for p in pts], width, color=SIZE_COLORS[(si + 2) % len(SIZE_COLORS)],
               edgecolor="black", linewidth=0.5, label=mesh_label(rows, size))
        for x, (k, v, b) in zip(xs, pts):
            note = fmt_ns(v)
            if op == "collapse_edge":
                note += f"\nstar {b.get('star_from', 0):.0f}+{b.get('star_to', 0):.0f}"
            ax.text(x, v, note, ha="center", va="bottom", fontsize=6)
    if target:
        ax.axhline(target, color="#b00000", linestyle="--", linewidth=1, label=f"target {fmt_ns(target)}")
    ax.set_xlabel("ring size k (tets around the edge)")
    ax.set_ylabel(unit)
    ax.set_title(f"{op} by ring size (shuffled)", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(axis="y", alpha=0.3)
    ax.set_ylim(top=ax.get_ylim()[1] * 1.2)


def cycle_rows(rows):
    out = [r for r in rows if r["op"] == "refine_derefine_cycle"]
    out.sort(key=lambda r: (r["args"].get("tets", 0), r["args"].get("reserve", 0)))
    return out


def cycle_label(r):
    a = r["args"]
    return (f"{r['b'].get('tets', a.get('tets', 0)) / 1000:.0f}k\n" + ("reserve" if a.get("reserve") else "grow")
            + ("\n+sorted" if a.get("sorted") else ""))


def to_seconds(b):
    scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[b.get("time_unit", "ns")]
    return b["real_time"] * scale


def panel_cycle_time(ax, rows):
    cyc = cycle_rows(rows)
    xs = list(range(len(cyc)))
    w = 0.27
    series = [("split_tet every tet", "refine_ms", "#74c476", -w),
              ("remove_vertex every new vertex", "derefine_ms", "#fd8d3c", 0.0)]
    for label, key, color, dx in series:
        ax.bar([x + dx for x in xs], [r["b"].get(key, 0) / 1e3 for r in cyc], w, color=color,
               edgecolor="black", linewidth=0.5, label=label)
    totals = [to_seconds(r["b"]) for r in cyc]
    ax.bar([x + w for x in xs], totals, w, color="#9e9ac8", edgecolor="black", linewidth=0.5,
           label="whole cycle, wall clock (benchmark Time)")
    for x, t in zip(xs, totals):
        met = t <= CYCLE_SECONDS_TARGET
        ax.text(x + w, t * 1.1, f"{t:.2f} s", ha="center", va="bottom", fontsize=7, rotation=90,
                color="black" if met else "#b00000")
    ax.axhline(CYCLE_SECONDS_TARGET, color="#b00000", linestyle="--", linewidth=1,
               label=f"target {CYCLE_SECONDS_TARGET:.0f} s (10^6 tets)")
    ax.set_xticks(xs)
    ax.set_xticklabels([cycle_label(r) for r in cyc], fontsize=7)
    ax.set_yscale("log")
    ax.set_ylabel("seconds per cycle (log); phases on the bench clock")
    ax.set_title("refine/de-refine cycle: time (grow = arrays grow, reserve = reserve() first)", fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(axis="y", which="both", alpha=0.3)
    ax.set_ylim(top=ax.get_ylim()[1] * 8)


def panel_cycle_mem(ax, rows):
    cyc = cycle_rows(rows)
    xs = list(range(len(cyc)))
    w = 0.38
    cap = [r["b"].get("peak_B_per_tet", 0) for r in cyc]
    used = [r["b"].get("peak_used_B_per_tet", 0) for r in cyc]
    ax.bar([x - w / 2 for x in xs], cap, w, color="#6baed6", edgecolor="black", linewidth=0.5,
           label="memory_bytes() (capacity)")
    ax.bar([x + w / 2 for x in xs], used, w, color="#c6dbef", edgecolor="black", linewidth=0.5,
           label="arrays' size()")
    for x, c in zip(xs, cap):
        ax.text(x - w / 2, c + 2, f"{c:.0f}", ha="center", va="bottom", fontsize=7)
    ax.axhline(CYCLE_BYTES_TARGET, color="#b00000", linestyle="--", linewidth=1,
               label=f"target {CYCLE_BYTES_TARGET:.0f} B/tet")
    ax.set_xticks(xs)
    ax.set_xticklabels([cycle_label(r) for r in cyc], fontsize=7)
    ax.set_ylabel("bytes per live tet at the peak")
    ax.set_title("refine/de-refine cycle: store memory", fontsize=9)
    ax.legend(fontsize=7, loc="lower right")
    ax.grid(axis="y", alpha=0.3)
    ax.set_ylim(0, max(cap + [CYCLE_BYTES_TARGET]) * 1.25)


COUNTERS_SHOWN = ["ns_per_op", "ns_per_tet", "k", "star_from", "star_to", "val_from", "val_to",
                  "refine_ms", "derefine_ms", "ns_per_split", "ns_per_remove", "peak_B_per_tet",
                  "peak_used_B_per_tet", "rss_peak_MiB", "rss_peak_minus_start_MiB", "tets", "mesh_tets"]


def verdict(r):
    op, b = r["op"], r["b"]
    if op in TARGETS:
        counter, target, unit = TARGETS[op]
        if target is None or counter not in b:
            return "-"
        return f"{'met' if b[counter] <= target else 'MISSED'} ({counter} {b[counter]:.0f} vs {target:.0f})"
    if op == "refine_derefine_cycle" and r["args"].get("tets") == 1000000:
        t, mem = to_seconds(b), b.get("peak_B_per_tet", 0)
        return (f"time {'met' if t <= CYCLE_SECONDS_TARGET else 'MISSED'} ({t:.2f} s vs {CYCLE_SECONDS_TARGET:.0f}); "
                f"memory {'met' if mem <= CYCLE_BYTES_TARGET else 'MISSED'} ({mem:.0f} vs {CYCLE_BYTES_TARGET:.0f} B/tet)")
    if op == "refine_derefine_cycle":
        mem = b.get("peak_B_per_tet", 0)
        return f"(target is for 10^6) memory {mem:.0f} B/tet"
    return "-"


def print_table(rows):
    def num(v):
        return f"{v:.4g}" if abs(v) < 1e5 else f"{v:.3e}"
    print("| name | time | items/s | counters | target |")
    print("|---|---|---|---|---|")
    for r in rows:
        b = r["b"]
        cs = ", ".join(f"{c}={num(b[c])}" for c in COUNTERS_SHOWN if c in b)
        ips = b.get("items_per_second")
        print(f"| {b['name']} | {b['real_time']:.4g} {b['time_unit']} | {num(ips) if ips else '-'} | {cs} | {verdict(r)} |")


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    src = sys.argv[1]
    out = sys.argv[2] if len(sys.argv) > 2 else re.sub(r"\.json$", "", src) + ".png"
    ctx, rows = parse(src)
    fig = plt.figure(figsize=(15, 10), constrained_layout=True)
    gs = fig.add_gridspec(2, 3)
    panel_ops(fig.add_subplot(gs[0, 0:2]), rows)
    panel_ring(fig.add_subplot(gs[0, 2]), rows, "split_edge")
    panel_ring(fig.add_subplot(gs[1, 0]), rows, "collapse_edge")
    panel_cycle_time(fig.add_subplot(gs[1, 1]), rows)
    panel_cycle_mem(fig.add_subplot(gs[1, 2]), rows)
    cpu = f"{ctx.get('num_cpus', '?')} x {ctx.get('mhz_per_cpu', '?')} MHz"
    fig.suptitle(f"hexcollapse_bench  ({ctx.get('date', '')}, {cpu}, {ctx.get('hexc_asserts', '')})", fontsize=10)
    fig.savefig(out, dpi=110)
    print_table(rows)
    print(f"\nchart: {out}")


if __name__ == "__main__":
    main()
