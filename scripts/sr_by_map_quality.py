#!/usr/bin/env python3
"""R2R success by the quality of the locality map along the path, per agent (issue 18: where WIN's gain is won and lost).

The WIN agent reads the Locality Predictor's map at every step. Where that map is right it can
help; where it is wrong it can mislead. This joins the predictor's accuracy along each path of a
split (`winnav locality eval --per-path FILE`: the share of the known cells of the path's maps
that it got right, both start headings pooled) to the agents' episodes on that split (`winnav
eval --per-episode FILE`, instruction ids "<path_id>_<k>"), sorts the paths by that accuracy
(--field accuracy, the default, or hidden_accuracy: only the cells the agent cannot see) and
cuts them into --buckets groups of (nearly) equal size. Per group it prints the accuracy range,
the share of the known cells that are hidden (what the map tells beyond the views), and per agent the episodes, SR and SPL; with two agents or more, each one's SR minus the first's.
A WIN agent whose gain over its baseline grows with the map's accuracy is held back by the
predictor; one whose gain does not is held back elsewhere.

--run LABEL=EPISODES.jsonl may be given several times, and a LABEL given more than once pools
its files (e.g. one per seed). Paths with no known cell are counted apart ("unscored"). sr_se is
SR's binomial standard error, sqrt(SR (100 - SR) / episodes): a floor, since the seeds of one
label navigate the same instructions and their episodes are not independent.

Usage: scripts/sr_by_map_quality.py --paths PATHS.jsonl --run LABEL=EPISODES.jsonl ...
       [--field accuracy|hidden_accuracy] [--buckets N] [--json]
"""
import argparse
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sr_by_length import fail, read_episodes  # noqa: E402  (one reader of the episode files)


def read_paths(paths_file, field):
    """The value of FIELD of each path (None: no known cell), its (known, hidden) cells, and
    {episode id: path}, from a `locality eval --per-path` file (a path, one line, may hold
    several ids)."""
    try:
        lines = open(paths_file).read().splitlines()
    except OSError as e:
        fail(f"{paths_file}: {e}")
    values, cells, path_of = [], [], {}
    for n, line in enumerate(lines, 1):
        try:
            p = json.loads(line)
            ids, value, known, hidden = p["ids"], p[field], int(p["cells"]), int(p["hidden_cells"])
            if not isinstance(ids, list) or not ids or (value is not None and not 0 <= float(value) <= 1) or \
                    not 0 <= hidden <= known:
                raise ValueError(f"'ids' {ids!r}, '{field}' {value!r}, 'cells' {known}, 'hidden_cells' {hidden}")
        except (ValueError, KeyError, TypeError) as err:
            fail(f"{paths_file}: line {n}: not a path line of `winnav locality eval --per-path` ({err})")
        values.append(None if value is None else float(value))
        cells.append((known, hidden))
        for i in ids:
            path_of[str(i)] = len(values) - 1
    if not values:
        fail(f"{paths_file}: no paths")
    return values, cells, path_of


def cut(values, buckets):
    """The paths with a value sorted by it (ties in file order), cut into BUCKETS contiguous
    groups of (nearly) equal size."""
    order = sorted((p for p, v in enumerate(values) if v is not None), key=lambda p: (values[p], p))
    if len(order) < buckets:
        fail(f"--buckets {buckets}: more buckets than the {len(order)} scored paths")
    return [order[len(order) * b // buckets:len(order) * (b + 1) // buckets] for b in range(buckets)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--paths", required=True, help="`winnav locality eval --per-path` output of the split")
    ap.add_argument("--run", action="append", required=True, metavar="LABEL=EPISODES.jsonl",
                    help="an agent's `winnav eval --per-episode` file; a label given again pools its files")
    ap.add_argument("--field", choices=["accuracy", "hidden_accuracy"], default="accuracy")
    ap.add_argument("--buckets", type=int, default=4)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    if a.buckets < 1:
        fail(f"--buckets {a.buckets}: give 1 or more")
    values, cells, path_of = read_paths(a.paths, a.field)
    groups = cut(values, a.buckets)
    group_of = {p: g for g, paths in enumerate(groups) for p in paths}
    scored = sum(len(g) for g in groups)
    labels, sums = [], {}  # sums[label][group or "unscored"] = [episodes, sum sr, sum spl]
    for spec in a.run:
        label, sep, episodes_file = spec.rpartition("=")
        if not sep or not label or not episodes_file:
            fail(f"--run '{spec}': give LABEL=EPISODES.jsonl")
        if label not in sums:
            labels.append(label)
            sums[label] = {g: [0, 0.0, 0.0] for g in list(range(a.buckets)) + ["unscored"]}
        for n, instr_id, path_id, sr, spl in read_episodes(episodes_file):
            if path_id not in path_of:
                fail(f"{episodes_file}: line {n}: instr_id '{instr_id}': path '{path_id}' is not in {a.paths}")
            row = sums[label][group_of.get(path_of[path_id], "unscored")]
            row[0] += 1
            row[1] += sr
            row[2] += spl

    def scores(row):
        if not row[0]:
            return {"episodes": 0, "sr": None, "sr_se": None, "spl": None}
        sr = row[1] / row[0]
        return {"episodes": row[0], "sr": sr, "sr_se": math.sqrt(sr * (100 - sr) / row[0]), "spl": row[2] / row[0]}

    out = {"paths": a.paths, "field": a.field, "labels": labels, "scored_paths": scored,
           "unscored_paths": len(values) - scored, "buckets": []}
    for g, paths in enumerate(groups):
        vs = [values[p] for p in paths]
        known = sum(cells[p][0] for p in paths)
        b = {"paths": len(paths), "min": min(vs), "max": max(vs), "mean": sum(vs) / len(vs),
             "hidden_share": sum(cells[p][1] for p in paths) / known if known else None,
             "agents": {label: scores(sums[label][g]) for label in labels}}
        first = b["agents"][labels[0]]["sr"]
        b["sr_minus_first"] = {label: (b["agents"][label]["sr"] - first
                                       if first is not None and b["agents"][label]["sr"] is not None else None)
                               for label in labels[1:]}
        out["buckets"].append(b)
    out["unscored"] = {label: scores(sums[label]["unscored"]) for label in labels}
    out["overall"] = {}
    for label in labels:
        rows = list(sums[label].values())
        out["overall"][label] = scores([sum(r[k] for r in rows) for k in range(3)])
    if a.json:
        print(json.dumps(out, indent=1))
        return
    print(f"SR by the predictor's {a.field.replace('_', ' ')} along the path ({scored} paths in "
          f"{a.buckets} groups, {out['unscored_paths']} without a known cell), {a.paths}")
    head = f"{'map ' + a.field.replace('_', ' '):<26}{'paths':>6}{'hidden':>8}" + "".join(f"  {label[:22]:>22}" for label in labels)
    print(head)
    for b in out["buckets"]:
        cells = ""
        for label in labels:
            sr = b["agents"][label]["sr"]
            text = "-" if sr is None else f"{sr:.1f}"
            if label != labels[0] and b["sr_minus_first"][label] is not None:
                text += f" ({b['sr_minus_first'][label]:+.1f})"
            cells += f"  {text:>22}"
        hidden = "-" if b["hidden_share"] is None else f"{100 * b['hidden_share']:.1f} %"
        print(f"{100 * b['min']:5.1f}-{100 * b['max']:5.1f} % (mean {100 * b['mean']:5.1f})  {b['paths']:>6}{hidden:>8}{cells}")
    print(f"{'all':<26}{len(values):>6}{'':>8}" + "".join(f"  {out['overall'][label]['sr']:>22.1f}" for label in labels))


if __name__ == "__main__":
    main()
