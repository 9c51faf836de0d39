#!/usr/bin/env python3
"""Markdown tables of a benchmarks/tune.sh campaign (issue 13, `memsgins tune`).

Usage: benchmarks/tune_aggregate.py OUT [SEEDS]   (SEEDS: only seeds 1..SEEDS; default all)

OUT/<preset>/s<seed>/ holds tune_{x3,d3}/tune.json (tune from a start 3x / 1/3x off the true
noise), cmp_{true,x3,d3,tuned_x3,tuned_d3}/comparison.json and smooth_true/summary.json.
Per preset and start, medians over the seeds of:
  - tuned / true for ARW, VRW, gyro and accelerometer in-run bias std and the GNSS std factor
    per axis (= tune's factor x the start factor), with the number of seeds where tune kept the
    value (not informed by the data; the ratio is then the start factor);
  - the smoother's outage drift against the truth (RMS over the outages of the maximum
    horizontal error) with the true, the wrong and the tuned noise, and the per-seed ratio
    tuned / true;
  - the smoother's holdout err/std per axis N, E, D and inside-95 share (the outage fixes,
    withheld from every estimator);
  - the KF log likelihood of the tuned noise against the true noise (tune_true/tune.json:
    `tune` run on the true config, whose log_likelihood_config is the true-noise value);
  - the tune time against the smoother's time on the true config.
Standard library only.
"""
import json
import math
import os
import re
import sys

STARTS = [("x3", 3.0, "x3"), ("d3", 1.0 / 3.0, "x1/3")]
PARAMS = [
    ("gyro white noise (ARW)", "ARW"),
    ("accelerometer white noise (VRW)", "VRW"),
    ("gyro in-run bias", "gyro in-run bias std"),
    ("accelerometer in-run bias", "accel in-run bias std"),
]
GNSS = ["GNSS std factor north", "GNSS std factor east", "GNSS std factor down"]
TARGETS = ("targets: ARW, VRW, GNSS std within 20 % of the truth (ratio 0.8-1.2, median); "
           "in-run bias std within a factor 2 (0.5-2); smoother drift within 5 % of the "
           "true-noise run (0.95-1.05); err/std in [0.8, 1.25]")


def median(xs):
    xs = sorted(x for x in xs if x is not None and not (isinstance(x, float) and math.isnan(x)))
    if not xs:
        return None
    n = len(xs)
    return xs[n // 2] if n % 2 else 0.5 * (xs[n // 2 - 1] + xs[n // 2])


def fmt(x, digits=2):
    return "-" if x is None else f"{x:.{digits}f}"


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def seed_dirs(preset_dir, max_seed=None):
    out = []
    for name in os.listdir(preset_dir):
        m = re.fullmatch(r"s(\d+)", name)
        if (m and os.path.isdir(os.path.join(preset_dir, name))
                and (max_seed is None or int(m.group(1)) <= max_seed)):
            out.append((int(m.group(1)), os.path.join(preset_dir, name)))
    return [d for _, d in sorted(out)]


def fg(comparison):
    """(drift, ratio_ned, inside_95) of the smoother, None where missing."""
    if comparison is None:
        return None, None, None
    e = comparison.get("estimators", {}).get("fg")
    if e is None:
        return None, None, None
    drift = e.get("errors", {}).get("outage_rms_of_max_horizontal_m")
    h = e.get("holdout") or {}
    return drift, h.get("ratio_ned"), h.get("inside_95_share")


def ratio_cell(values, kept_flags):
    """median [min-max] of the tuned/true ratios; with the kept count and the median over the
    seeds where the value was estimated."""
    m = median(values)
    if m is None:
        return "-"
    s = f"{m:.2f} [{min(values):.2f}-{max(values):.2f}]"
    kept = sum(kept_flags)
    if kept:
        informed = [v for v, k in zip(values, kept_flags) if not k]
        s += f" (kept {kept}/{len(values)}"
        if informed:
            s += f"; estimated: {median(informed):.2f}"
        s += ")"
    return s


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit("usage: tune_aggregate.py OUT [SEEDS]")
    root = sys.argv[1]
    max_seed = int(sys.argv[2]) if len(sys.argv) == 3 else None
    presets = [p for p in ("default", "consumer") if os.path.isdir(os.path.join(root, p))]
    presets += sorted(p for p in os.listdir(root)
                      if os.path.isdir(os.path.join(root, p)) and p not in presets)

    t_params, t_fg, t_cost, notes = [], [], [], []
    for preset in presets:
        dirs = seed_dirs(os.path.join(root, preset), max_seed)
        if not dirs:
            continue
        true_runs = [fg(load(os.path.join(d, "cmp_true", "comparison.json"))) for d in dirs]
        smooth_s = [((load(os.path.join(d, "smooth_true", "summary.json")) or {})
                     .get("total_seconds")) for d in dirs]
        tune_s_all = []
        for start, factor, label in STARTS:
            ratios = {name: [] for name, _ in PARAMS}
            ratios.update({name: [] for name in GNSS})
            kept = {name: [] for name in ratios}
            gains, lowered, kf_runs, tune_s, n_tune = [], [], [], [], 0
            vs_true, below_true = [], 0
            drift_t, drift_w, drift_u, drift_ratio = [], [], [], []
            err = {"true": [[], [], []], "wrong": [[], [], []], "tuned": [[], [], []]}
            in95 = {"true": [], "wrong": [], "tuned": []}
            for d, tr in zip(dirs, true_runs):
                tj = load(os.path.join(d, f"tune_{start}", "tune.json"))
                if tj is not None:
                    n_tune += 1
                    by_name = {v["name"]: v for v in tj.get("values", [])}
                    for name in ratios:
                        v = by_name.get(name)
                        if v is None:
                            continue
                        ratios[name].append(v["factor"] * factor)
                        kept[name].append(bool(v.get("kept_not_informed")))
                    lc, lt = tj.get("log_likelihood_config"), tj.get("log_likelihood_tuned")
                    if lc is not None and lt is not None:
                        gains.append(lt - lc)
                        if lt < lc:
                            lowered.append(f"{preset} {os.path.basename(d)} {label}: "
                                           f"{lc:.1f} -> {lt:.1f}")
                    tt = load(os.path.join(d, "tune_true", "tune.json"))
                    if tt is not None and lt is not None:
                        delta = lt - tt["log_likelihood_config"]
                        vs_true.append(delta)
                        below_true += delta < -2.0
                    tune_s.append(tj.get("seconds"))
                    kf_runs.append(tj.get("kf_runs"))
                wr = fg(load(os.path.join(d, f"cmp_{start}", "comparison.json")))
                tu = fg(load(os.path.join(d, f"cmp_tuned_{start}", "comparison.json")))
                drift_t.append(tr[0])
                drift_w.append(wr[0])
                drift_u.append(tu[0])
                if tr[0] and tu[0] is not None:
                    drift_ratio.append(tu[0] / tr[0])
                for key, run in (("true", tr), ("wrong", wr), ("tuned", tu)):
                    if run[1]:
                        for i in range(3):
                            err[key][i].append(run[1][i])
                    in95[key].append(run[2])
            n = len(dirs)
            row = [preset, label, f"{n_tune}/{n}"]
            for name, _ in PARAMS:
                row.append(ratio_cell(ratios[name], kept[name]))
            g_med = [median(ratios[name]) for name in GNSS]
            g_kept = sum(sum(kept[name]) for name in GNSS)
            g_all = [x for name in GNSS for x in ratios[name]]
            cell = " / ".join(fmt(x) for x in g_med)
            if g_all:
                cell += f" [{min(g_all):.2f}-{max(g_all):.2f}]"
            if g_kept:
                cell += f" (kept {g_kept} axis-seeds)"
            row.append(cell)
            row.append(fmt(median(gains), 1))
            if vs_true:
                row.append(f"{median(vs_true):+.1f} [{min(vs_true):+.1f} to {max(vs_true):+.1f}]"
                           f" ({below_true}/{len(vs_true)} < -2)")
            else:
                row.append("-")
            t_params.append(row)

            def errcell(key):
                ms = [median(err[key][i]) for i in range(3)]
                return " / ".join(fmt(x) for x in ms)

            dr = ("-" if not drift_ratio else
                  f"{median(drift_ratio):.3f} [{min(drift_ratio):.3f}-{max(drift_ratio):.3f}]")
            t_fg.append([preset, label, fmt(median(drift_t), 3), fmt(median(drift_w), 3),
                         fmt(median(drift_u), 3), dr, errcell("true"), errcell("wrong"),
                         errcell("tuned"),
                         " / ".join(fmt(median(in95[k]), 3) for k in ("true", "wrong", "tuned"))])
            tune_s_all.append((label, median(tune_s), median(kf_runs)))
            if lowered:
                notes.append("tune lowered the likelihood: " + "; ".join(lowered))
        sm = median(smooth_s)
        cells = [preset, str(len(dirs))]
        for label, ts, kr in tune_s_all:
            cells.append(f"{fmt(ts)} ({fmt(kr, 0)} KF runs)")
        cells.append(fmt(sm))
        cells.append(" / ".join(fmt(ts / sm if ts and sm else None) for _, ts, _ in tune_s_all))
        t_cost.append(cells)

    def table(header, rows):
        print("| " + " | ".join(header) + " |")
        print("|" + "---|" * len(header))
        for r in rows:
            print("| " + " | ".join(r) + " |")
        print()

    print("Tuned / true noise, median [min-max] over the seeds (kept = not informed by the "
          "data, left at the wrong start; estimated = median over the other seeds). log-lik: "
          "the forward KF's GNSS-innovation log likelihood, tuned minus wrong start (gain) and "
          "tuned minus the true noise (median [range], seeds more than 2 below):\n")
    table(["preset", "start", "tuned", "ARW", "VRW", "gyro in-run bias std",
           "accel in-run bias std", "GNSS std N / E / D", "log-lik gain",
           "log-lik tuned - true noise"], t_params)
    print("Smoother (fg), medians over the seeds: outage drift against the truth (RMS over the "
          "outages of the maximum horizontal error), holdout err/std N / E / D and inside-95 "
          "share on the withheld outage fixes, with the true, the wrong (start) and the tuned "
          "noise:\n")
    table(["preset", "start", "drift true [m]", "drift wrong [m]", "drift tuned [m]",
           "tuned / true drift", "err/std true", "err/std wrong", "err/std tuned",
           "in 95 % true / wrong / tuned"], t_fg)
    print("Cost, medians over the seeds: `tune` (from x3 / x1/3) against `smooth` on the true "
          "config (total_seconds), same data:\n")
    table(["preset", "seeds", "tune from x3 [s]", "tune from x1/3 [s]", "smooth [s]",
           "tune / smooth (x3 / x1/3)"], t_cost)
    print(TARGETS + ".")
    for note in notes:
        print("\n" + note)
    failures = os.path.join(root, "failures.txt")
    if os.path.exists(failures) and os.path.getsize(failures) > 0:
        with open(failures) as f:
            n_fail = sum(1 for line in f if not line.startswith("    "))
        print(f"\n{n_fail} failed step(s), listed in failures.txt of the output folder.")


if __name__ == "__main__":
    main()
