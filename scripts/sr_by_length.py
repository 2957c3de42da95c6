#!/usr/bin/env python3
"""R2R success by the reference path's length, for val_seen against val_unseen (issue 17).

R2R's val_seen paths are longer than val_unseen's (10.19 against 9.50 m on average), and
longer paths fail more often. This splits each split's episodes by the length of the shortest
path from start to goal (the R2R file's "distance") and prints, per bucket, the share of
episodes and SR and SPL; then val_seen's SR reweighted to val_unseen's mix of lengths: what
val_seen would score if its paths were as long as val_unseen's.

The per-episode files are what `winnav eval --per-episode FILE` writes (one JSON line per
instruction with instr_id, sr, spl, ...).

Usage: scripts/sr_by_length.py [--data ROOT] --seen SEEN.jsonl --unseen UNSEEN.jsonl [--json]
"""
import argparse
import json
import sys

EDGES = [8.0, 10.0, 12.0]  # metres: buckets < 8, 8-10, 10-12, >= 12


def bucket(distance):
    for i, edge in enumerate(EDGES):
        if distance < edge:
            return i
    return len(EDGES)


def bucket_names():
    names = [f"< {EDGES[0]:g} m"]
    names += [f"{a:g}-{b:g} m" for a, b in zip(EDGES, EDGES[1:])]
    names.append(f">= {EDGES[-1]:g} m")
    return names


def fail(message):
    print(f"sr_by_length: {message}", file=sys.stderr)
    sys.exit(1)


def distances(root, split):
    path = f"{root}/R2R/R2R_{split}.json"
    try:
        records = json.load(open(path))
    except (OSError, ValueError) as e:
        fail(f"{path}: {e}")
    out = {}
    for i, r in enumerate(records):
        if not isinstance(r.get("distance"), (int, float)) or "path_id" not in r:
            fail(f"{path}: entry {i} has no numeric 'distance' or no 'path_id'")
        out[str(r["path_id"])] = float(r["distance"])
    return out


def by_bucket(root, split, episodes_file):
    dist = distances(root, split)
    rows = [[0, 0.0, 0.0] for _ in range(len(EDGES) + 1)]  # episodes, sum sr, sum spl
    try:
        lines = open(episodes_file).read().splitlines()
    except OSError as e:
        fail(f"{episodes_file}: {e}")
    for n, line in enumerate(lines, 1):
        try:
            e = json.loads(line)
            path_id = e["instr_id"].rsplit("_", 1)[0]
            sr, spl = float(e["sr"]), float(e["spl"])
        except (ValueError, KeyError, AttributeError) as err:
            fail(f"{episodes_file}: line {n}: not an episode line of `winnav eval --per-episode` ({err})")
        if path_id not in dist:
            fail(f"{episodes_file}: line {n}: instr_id '{e['instr_id']}' is not in R2R_{split}.json")
        row = rows[bucket(dist[path_id])]
        row[0] += 1
        row[1] += sr
        row[2] += spl
    total = sum(r[0] for r in rows)
    if total == 0:
        fail(f"{episodes_file}: no episodes")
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
    ap.add_argument("--seen", required=True, help="winnav eval --per-episode file of val_seen")
    ap.add_argument("--unseen", required=True, help="winnav eval --per-episode file of val_unseen")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    seen = by_bucket(a.data, "val_seen", a.seen)
    unseen = by_bucket(a.data, "val_unseen", a.unseen)
    # val_seen's SR with each bucket weighted by val_unseen's share of it; a bucket val_seen
    # lacks keeps val_unseen's own SR there (none does on R2R).
    matched = sum(u["share"] / 100.0 * (s["sr"] if s["episodes"] else u["sr"])
                  for s, u in zip(seen, unseen) if u["episodes"])
    result = {"buckets": bucket_names(), "val_seen": seen, "val_unseen": unseen,
              "sr_val_seen": overall(seen, "sr"), "sr_val_unseen": overall(unseen, "sr"),
              "sr_val_seen_at_val_unseen_lengths": matched}
    if a.json:
        print(json.dumps(result))
        return
    print(f"{'path length':<12} {'val_seen %':>10} {'SR':>6} {'SPL':>6}   {'val_unseen %':>12} {'SR':>6} {'SPL':>6}")
    for name, s, u in zip(result["buckets"], seen, unseen):
        print(f"{name:<12} {s['share']:10.1f} {cell(s['sr'])} {cell(s['spl'])}   {u['share']:12.1f} {cell(u['sr'])} {cell(u['spl'])}")
    print(f"SR: val_seen {result['sr_val_seen']:.1f}, val_unseen {result['sr_val_unseen']:.1f}, "
          f"val_seen at val_unseen's path lengths {matched:.1f}")


if __name__ == "__main__":
    main()
