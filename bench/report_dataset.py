#!/usr/bin/env python3
"""Turns bench/run_dataset's CSV into a Markdown report and PNG plots.

    /usr/bin/python3 bench/report_dataset.py bench/results/dataset.csv [MORE.csv ...] [-o bench/results/dataset.md]
                                            [--plots bench/results] [--prefix dataset]

The table follows the paper's Tables 1-4: per model and scale level the input (tets), the complex
(|B| |P| |A| |N|), the zero elements of the coarsest quantization (blocks/patches/arcs), the collapse
operators (arc / patch / block collapses, bisections), the collapse time, then the hex mesh (hexes,
min / avg scaled Jacobian, inverted) with its total time and the peak memory of the run. Timeouts and
failures are shown as such, never as numbers. A second table sums each level of the scale ladder.

Plots (matplotlib, Debian's python3-matplotlib; the table needs only the standard library):
  PREFIX_time_vs_tets.png    collapse and whole-mesh wall time against tets, log-log, one line per model
                             across the levels (timeouts drawn at the timeout, hollow)
  PREFIX_operations.png      collapse operators per model (level 0), stacked by kind
  PREFIX_sj.png              scaled-Jacobian distribution of the hex meshes (sj_histogram of mesh --stats)
"""

import argparse
import csv
import math
import os
import sys
import tempfile
from collections import defaultdict
from pathlib import Path


def num(row, key, kind=float):
    v = row.get(key, "")
    if v in ("", None):
        return None
    try:
        return kind(float(v)) if kind is int else kind(v)
    except ValueError:
        return None


def load(paths):
    """{(model, level): {command: row}} over all CSVs (a later file's row replaces an earlier one's)."""
    runs = defaultdict(dict)
    for path in paths:
        with open(path, newline="") as f:
            for row in csv.DictReader(f):
                runs[(row["model"], int(row["level"]))][row["command"]] = row
    return runs


def status_text(row, timeout_hint=""):
    if row is None:
        return "not run"
    s = row["status"]
    if s == "ok":
        return ""
    if s == "timeout":
        return f"timeout ({row.get('error', '').replace('timed out after ', '')})" if row.get("error") else "timeout"
    if s == "invalid":
        return "invalid mesh"
    if s == "stopped":
        return "collapse stopped"
    return s


def fmt(v, digits=2):
    if v is None:
        return ""
    if isinstance(v, int) or (isinstance(v, float) and v.is_integer() and abs(v) >= 1000):
        return f"{int(v)}"
    if abs(v) >= 100:
        return f"{v:.0f}"
    if abs(v) >= 10:
        return f"{v:.1f}"
    return f"{v:.{digits}f}"


def merged(cmds):
    """The collapse row's counts with the mesh row's hex figures."""
    c = cmds.get("collapse") or {}
    m = cmds.get("mesh") or {}
    out = dict(c)
    for k, v in m.items():
        if v not in ("", None) and (k not in out or out[k] in ("", None)):
            out[k] = v
    return c or None, m or None, out


def table(runs):
    head = ("| model | level | tets | \\|B\\| \\|P\\| \\|A\\| \\|N\\| | zero B/P/A | arc / patch / block collapses, "
            "bisections | splits (edge, face, tet) | tets after | collapse s | hexes | min / avg SJ | inverted | "
            "mesh s | peak MiB |")
    lines = [head, "|" + "---|" * 15]
    for (model, level) in sorted(runs, key=lambda k: (k[0], k[1])):
        c, m, r = merged(runs[(model, level)])
        tets = num(r, "tets", int)
        cells = " ".join(fmt(num(r, k, int)) for k in ("blocks", "patches", "arcs", "nodes"))
        zero = "/".join(fmt(num(r, k, int)) for k in ("zero_blocks", "zero_patches", "zero_arcs"))
        if c is None and m is not None and m["status"] in ("ok", "invalid", "stopped"):
            c = dict(m)  # a mesh-only run: its stats carry the collapse's members when a collapse ran
            c["status"] = "stopped" if m["status"] == "stopped" else "ok"
            if num(m, "zero_arcs", int) is None:  # no collapse ran: the quantization had no zero arc
                zero = "0/0/0"
                for k in ("arc_collapses", "patch_collapses", "block_collapses", "patch_bisections",
                          "block_bisections", "edge_splits", "face_splits", "tet_splits", "s_collapse"):
                    c[k] = 0
        if c is None or c["status"] not in ("ok", "stopped"):
            ops = splits = after = cs = status_text(c)
            if c is not None and c["status"] == "timeout":
                cells = zero = ""
        else:
            bis = (num(c, "patch_bisections", int) or 0) + (num(c, "block_bisections", int) or 0)
            ops = " / ".join(fmt(num(c, k, int)) for k in ("arc_collapses", "patch_collapses", "block_collapses"))
            ops += f", {bis}" + (" (stopped)" if c["status"] == "stopped" else "")
            splits = ", ".join(fmt(num(c, k, int)) for k in ("edge_splits", "face_splits", "tet_splits"))
            after = fmt(num(c, "tets_after", int))
            cs = fmt(num(c, "s_collapse"))
        if m is None:
            hexes = sj = inv = ms = "not run"
        elif m["status"] in ("ok", "invalid"):
            hexes = fmt(num(m, "hexes", int))
            sj = f"{num(m, 'min_sj'):.3f} / {num(m, 'avg_sj'):.3f}" if num(m, "min_sj") is not None else ""
            inv = fmt(num(m, "inverted", int)) + ("" if m.get("conforming") in ("True", "true", "1") else ", not conforming")
            ms = fmt(num(m, "wall_seconds"))
        else:
            hexes, sj, inv, ms = status_text(m), "", "", fmt(num(m, "wall_seconds")) if m["status"] == "timeout" else ""
            if m["status"] == "stopped":
                hexes = "no mesh: collapse stopped"
        # a timed-out run's peak is unknown (it was killed before reporting): not shown
        peak = max([num(x, "peak_mib") or 0 for x in (c or {}, m or {}) if x.get("status") != "timeout"], default=0)
        lines.append(f"| {model} | {level} | {fmt(tets)} | {cells} | {zero} | {ops} | {splits} | {after} | {cs} | "
                     f"{hexes} | {sj} | {inv} | {ms} | {fmt(peak, 1) if peak else ''} |")
    return "\n".join(lines)


def growth_exponent(runs, model, level):
    """k in collapse seconds ~ tets^k between `level - 1` and `level` of one model (both collapsed, with
    zero elements), else None."""
    lo, hi = runs.get((model, level - 1), {}).get("collapse"), runs.get((model, level), {}).get("collapse")
    if not lo or not hi or lo["status"] != "ok" or hi["status"] != "ok" or not num(lo, "zero_arcs", int):
        return None
    t0, t1, n0, n1 = num(lo, "s_collapse"), num(hi, "s_collapse"), num(lo, "tets", int), num(hi, "tets", int)
    if not (t0 and t1 and n0 and n1) or n1 <= n0:
        return None
    return math.log(t1 / t0) / math.log(n1 / n0)


def level_table(runs):
    by_level = defaultdict(list)
    for (model, level), cmds in runs.items():
        by_level[level].append(cmds)
    lines = ["| level | models | tets (min – max) | collapse ok / stopped / timeout | collapse s (sum) | "
             "collapse time ~ tets^k from the level below: k (median, range; models with zeros) | "
             "mesh ok / invalid / timeout / other | peak MiB (max) | refine s (sum) |", "|" + "---|" * 9]
    for level in sorted(by_level):
        rows = by_level[level]
        tets = [num(c.get("collapse", {}), "tets", int) for c in rows]
        tets = [t for t in tets if t]
        cst = defaultdict(int)
        mst = defaultdict(int)
        csum = 0.0
        peak = 0.0
        refine = 0.0
        for cmds in rows:
            c, m = cmds.get("collapse"), cmds.get("mesh")
            if c:
                cst[c["status"]] += 1
                csum += num(c, "s_collapse") or 0
                refine += num(c, "refine_seconds") or 0
            if m:
                mst[m["status"] if m["status"] in ("ok", "invalid", "timeout") else "other"] += 1
            for x in (c, m):
                if x and x["status"] != "timeout":
                    peak = max(peak, num(x, "peak_mib") or 0)
        ks = sorted(k for k in (growth_exponent(runs, model, level) for model, l in runs if l == level)
                    if k is not None)
        kcell = f"{ks[len(ks) // 2]:.2f} ({ks[0]:.2f} – {ks[-1]:.2f}, {len(ks)} models)" if ks else ""
        lines.append(f"| {level} | {len(rows)} | {fmt(min(tets)) if tets else ''} – {fmt(max(tets)) if tets else ''} | "
                     f"{cst['ok']} / {cst['stopped']} / {cst['timeout']} | {csum:.2f} | {kcell} | "
                     f"{mst['ok']} / {mst['invalid']} / {mst['timeout']} / {mst['other']} | {peak:.0f} | {refine:.1f} |")
    return "\n".join(lines)


def plots(runs, outdir: Path, prefix: str = "dataset"):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return ["plots skipped: python3-matplotlib is not installed (apt-get install python3-matplotlib)"]
    notes = []
    outdir.mkdir(parents=True, exist_ok=True)
    models = sorted({m for m, _ in runs})
    cmap = plt.get_cmap("tab20")

    # 1. time vs tets, log-log, per model across levels
    fig, axes = plt.subplots(1, 2, figsize=(12, 5))
    for ax, cmd, key, title in ((axes[0], "collapse", "s_collapse", "collapse (zero elements only)"),
                                (axes[1], "mesh", "wall_seconds", "hexcollapse mesh (whole run)")):
        for i, model in enumerate(models):
            pts, outs = [], []
            for level in sorted(l for m, l in runs if m == model):
                row = runs[(model, level)].get(cmd)
                tets = num(runs[(model, level)].get("collapse", {}), "tets", int)
                if not row or not tets:
                    continue
                if cmd == "collapse" and (num(row, "zero_arcs", int) or 0) == 0:
                    continue
                t = num(row, key)
                if row["status"] == "timeout":
                    outs.append((tets, num(row, "wall_seconds")))
                elif t is not None and t > 0:
                    pts.append((tets, t))
            color = cmap(i % 20)
            if pts:
                ax.plot(*zip(*pts), "o-", color=color, label=model)
            if outs:
                ax.plot(*zip(*outs), "o", mfc="none", color=color, label=None if pts else model + " (timeout)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("input tets")
        ax.set_ylabel("seconds (wall)")
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
    for ax in axes:
        lo, hi = ax.get_xlim()
        if lo > 0 and hi > lo:  # a slope-1 guide: linear growth of time with tets
            y0 = ax.get_ylim()[0] * 2
            ax.plot([lo * 1.2, lo * 12], [y0, y0 * 10], "k--", lw=0.8, label="slope 1 (linear)")
        ax.legend(fontsize=7, loc="best")
    fig.suptitle("time vs tets across the scale ladder (hollow: timed out)")
    fig.tight_layout()
    fig.savefig(outdir / f"{prefix}_time_vs_tets.png", dpi=110)
    plt.close(fig)

    # 2. operations per model (level 0)
    kinds = ("arc_collapses", "patch_collapses", "block_collapses", "patch_bisections", "block_bisections")
    level0 = [m for m in models if (m, 0) in runs and runs[(m, 0)].get("collapse")]
    fig, ax = plt.subplots(figsize=(10, 4.5))
    bottom = [0] * len(level0)
    for k in kinds:
        vals = [num(runs[(m, 0)]["collapse"], k, int) or 0 for m in level0]
        ax.bar(level0, vals, bottom=bottom, label=k.replace("_", " "))
        bottom = [b + v for b, v in zip(bottom, vals)]
    for i, m in enumerate(level0):
        st = runs[(m, 0)]["collapse"]["status"]
        if st != "ok":
            ax.text(i, bottom[i], st, ha="center", va="bottom", fontsize=7)
    ax.set_ylabel("operators")
    ax.set_title("collapse operators per model (coarsest quantization, level 0)")
    ax.tick_params(axis="x", rotation=45)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(outdir / f"{prefix}_operations.png", dpi=110)
    plt.close(fig)

    # 3. scaled-Jacobian distribution
    hist = {}
    for (model, level), cmds in sorted(runs.items()):
        m = cmds.get("mesh")
        if m and m["status"] in ("ok", "invalid") and m.get("sj_histogram"):
            hist[(model, level)] = [int(x) for x in m["sj_histogram"].split()]
    if hist:
        fig, ax = plt.subplots(figsize=(10, 4.5))
        nb = len(next(iter(hist.values())))
        edges = [-1 + 2 * i / nb for i in range(nb + 1)]
        centers = [(edges[i] + edges[i + 1]) / 2 for i in range(nb)]
        for level in sorted({l for _, l in hist}):
            tot = [0] * nb
            for (model, l), h in hist.items():
                if l == level:
                    tot = [a + b for a, b in zip(tot, h)]
            n = sum(tot)
            ax.bar([c + (level - 0.5) * 0.04 for c in centers], [t / n for t in tot], width=0.04,
                   label=f"level {level}: {n} hexes of {sum(1 for _, l in hist if l == level)} meshes")
        ax.set_xlabel("scaled Jacobian")
        ax.set_ylabel("share of hexes")
        ax.set_yscale("log")
        ax.set_title("scaled-Jacobian distribution of the hex meshes (all meshed models; <= 0: inverted)")
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(outdir / f"{prefix}_sj.png", dpi=110)
        plt.close(fig)
    else:
        notes.append("no scaled-Jacobian plot: no mesh row has sj_histogram (mesh --stats of this build or later)")
    return notes


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("csv", type=Path, nargs="+", help="run_dataset CSVs (e.g. levels 0-1 and a level-2 run)")
    ap.add_argument("-o", "--output", type=Path, default=None, help="Markdown file (default: stdout)")
    ap.add_argument("--plots", type=Path, default=None, help="folder for the PNGs (default: next to the CSV)")
    ap.add_argument("--prefix", default="dataset", help="file name prefix of the PNGs (default dataset)")
    ap.add_argument("--no-plots", action="store_true")
    args = ap.parse_args(argv)
    runs = load(args.csv)
    if not runs:
        ap.error("no rows in " + ", ".join(map(str, args.csv)))
    md = [table(runs), "", level_table(runs)]
    if not args.no_plots:
        md += [""] + [f"Note: {n}" for n in plots(runs, args.plots or args.csv[0].parent, args.prefix)]
    text = "\n".join(md).rstrip() + "\n"
    if args.output:
        fd, tmp = tempfile.mkstemp(dir=args.output.parent, prefix=args.output.name + ".")
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, args.output)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
