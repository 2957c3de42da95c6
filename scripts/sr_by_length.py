#!/usr/bin/env python3
"""R2R success by the reference path's length or branching, for val_seen against val_unseen (issue 17).

R2R's val_seen paths are longer than val_unseen's (10.19 against 9.50 m on average), and
longer paths fail more often; they also pass through more branching viewpoints (4.61 against
4.16 navigable neighbours on average), and every neighbour is one more way to go wrong. This
splits each split's episodes by the length of the shortest path from start to goal (the R2R
file's "distance"; --by length, the default), by the mean number of navigable neighbours of the
reference path's viewpoints before the goal (--by branching, read from the root's connectivity
graphs), or by both (--by both, each length bucket split by branching), and prints, per bucket,
the share of episodes and SR and SPL; then val_seen's SR reweighted to val_unseen's mix of
buckets: what val_seen would score if its paths were as long (as branching) as val_unseen's.

The per-episode files are what `winnav eval --per-episode FILE` writes (one JSON line per
instruction with instr_id, sr, spl, ...); --seen and --unseen may each be given several times
(e.g. one file per seed), and their episodes are pooled.

Usage: scripts/sr_by_length.py [--data ROOT] [--by length|branching|both] --seen SEEN.jsonl ...
       --unseen UNSEEN.jsonl ... [--json]
"""
import argparse
import json
import os
import sys

EDGES = [8.0, 10.0, 12.0]  # metres: buckets < 8, 8-10, 10-12, >= 12
BRANCHING = [3.5, 4.5, 5.5]  # navigable neighbours: buckets < 3.5, 3.5-4.5, 4.5-5.5, >= 5.5


def index(value, edges):
    for i, edge in enumerate(edges):
        if value < edge:
            return i
    return len(edges)


def names(edges, unit):
    out = [f"< {edges[0]:g}{unit}"]
    out += [f"{a:g}-{b:g}{unit}" for a, b in zip(edges, edges[1:])]
    out.append(f">= {edges[-1]:g}{unit}")
    return out


def bucket_names(by="length"):
    lengths, branching = names(EDGES, " m"), names(BRANCHING, " neighbours")
    if by == "length":
        return lengths
    if by == "branching":
        return branching
    return [f"{a}, {b}" for a in lengths for b in branching]


def fail(message):
    print(f"{os.path.basename(sys.argv[0]).removesuffix('.py')}: {message}", file=sys.stderr)
    sys.exit(1)


def read_episodes(episodes_file):
    """(line number, instr_id, path_id, sr, spl) of each line of a `winnav eval --per-episode` file."""
    try:
        lines = open(episodes_file).read().splitlines()
    except OSError as e:
        fail(f"{episodes_file}: {e}")
    for n, line in enumerate(lines, 1):
        try:
            e = json.loads(line)
            yield n, e["instr_id"], e["instr_id"].rsplit("_", 1)[0], float(e["sr"]), float(e["spl"])
        except (ValueError, KeyError, AttributeError, TypeError) as err:
            fail(f"{episodes_file}: line {n}: not an episode line of `winnav eval --per-episode` ({err})")


def neighbours(root, scan, cache):
    """Navigable neighbours (included and unobstructed) of each included viewpoint of SCAN."""
    if scan not in cache:
        path = f"{root}/connectivity/{scan}_connectivity.json"
        try:
            nodes = json.load(open(path))
            cache[scan] = {n["image_id"]: sum(1 for j, u in enumerate(n["unobstructed"]) if u and nodes[j]["included"])
                           for n in nodes if n["included"]}
        except (OSError, ValueError, KeyError, TypeError, IndexError) as e:
            fail(f"{path}: not a Matterport3D connectivity graph ({e!r})")
    return cache[scan]


def path_buckets(root, split, by):
    """The bucket of each R2R path of SPLIT, by path_id."""
    path = f"{root}/R2R/R2R_{split}.json"
    try:
        records = json.load(open(path))
    except (OSError, ValueError) as e:
        fail(f"{path}: {e}")
    graphs, out = {}, {}
    for i, r in enumerate(records):
        if not isinstance(r.get("distance"), (int, float)) or "path_id" not in r:
            fail(f"{path}: entry {i} has no numeric 'distance' or no 'path_id'")
        length = index(float(r["distance"]), EDGES)
        if by == "length":
            out[str(r["path_id"])] = length
            continue
        if not isinstance(r.get("scan"), str) or not isinstance(r.get("path"), list) or len(r["path"]) < 2:
            fail(f"{path}: entry {i} has no 'scan' or no 'path' of two viewpoints or more")
        graph = neighbours(root, r["scan"], graphs)
        missing = [v for v in r["path"][:-1] if v not in graph]
        if missing:
            fail(f"{path}: entry {i}: viewpoint '{missing[0]}' is not an included node of scan '{r['scan']}'")
        branching = index(sum(graph[v] for v in r["path"][:-1]) / (len(r["path"]) - 1), BRANCHING)
        out[str(r["path_id"])] = branching if by == "branching" else length * (len(BRANCHING) + 1) + branching
    return out


def by_bucket(root, split, episodes_files, by="length"):
    buckets = path_buckets(root, split, by)
    rows = [[0, 0.0, 0.0] for _ in bucket_names(by)]  # episodes, sum sr, sum spl
    for episodes_file in episodes_files:
        for n, instr_id, path_id, sr, spl in read_episodes(episodes_file):
            if path_id not in buckets:
                fail(f"{episodes_file}: line {n}: instr_id '{instr_id}' is not in R2R_{split}.json")
            row = rows[buckets[path_id]]
            row[0] += 1
            row[1] += sr
            row[2] += spl
    total = sum(r[0] for r in rows)
    if total == 0:
        fail(f"{', '.join(episodes_files)}: no episodes")
    return [{"share": 100.0 * r[0] / total, "episodes": r[0],
             "sr": r[1] / r[0] if r[0] else None, "spl": r[2] / r[0] if r[0] else None} for r in rows]


def cell(value):
    return f"{value:6.1f}" if value is not None else f"{'-':>6}"


def overall(rows, key):
    total = sum(r["episodes"] for r in rows)
    return sum(r[key] * r["episodes"] for r in rows if r["episodes"]) / total


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", default="../shared/data/mp3d")
    ap.add_argument("--by", choices=["length", "branching", "both"], default="length")
    ap.add_argument("--seen", required=True, action="append", help="winnav eval --per-episode file of val_seen")
    ap.add_argument("--unseen", required=True, action="append", help="winnav eval --per-episode file of val_unseen")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    seen = by_bucket(a.data, "val_seen", a.seen, a.by)
    unseen = by_bucket(a.data, "val_unseen", a.unseen, a.by)
    # val_seen's SR with each bucket weighted by val_unseen's share of it; a bucket val_seen
    # lacks keeps val_unseen's own SR there (none does on R2R by length).
    matched = sum(u["share"] / 100.0 * (s["sr"] if s["episodes"] else u["sr"])
                  for s, u in zip(seen, unseen) if u["episodes"])
    result = {"buckets": bucket_names(a.by), "val_seen": seen, "val_unseen": unseen,
              "sr_val_seen": overall(seen, "sr"), "sr_val_unseen": overall(unseen, "sr")}
    mix = {"length": "path lengths", "branching": "branching", "both": "path lengths and branching"}[a.by]
    if a.by == "length":
        result["sr_val_seen_at_val_unseen_lengths"] = matched
    else:
        result["by"] = a.by
        result["sr_val_seen_at_val_unseen_mix"] = matched
        result["val_seen_buckets_missing"] = sum(1 for s, u in zip(seen, unseen) if u["episodes"] and not s["episodes"])
    if a.json:
        print(json.dumps(result))
        return
    width = max(12, max(len(n) for n in result["buckets"]))
    print(f"{'bucket':<{width}} {'val_seen %':>10} {'SR':>6} {'SPL':>6}   {'val_unseen %':>12} {'SR':>6} {'SPL':>6}")
    for name, s, u in zip(result["buckets"], seen, unseen):
        print(f"{name:<{width}} {s['share']:10.1f} {cell(s['sr'])} {cell(s['spl'])}   {u['share']:12.1f} {cell(u['sr'])} {cell(u['spl'])}")
    print(f"SR: val_seen {result['sr_val_seen']:.1f}, val_unseen {result['sr_val_unseen']:.1f}, "
          f"val_seen at val_unseen's {mix} {matched:.1f}")


if __name__ == "__main__":
    main()
