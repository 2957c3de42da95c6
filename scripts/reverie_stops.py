#!/usr/bin/env python3
"""Where a REVERIE submission's episodes end, against where they start (issue 19).

For each instruction: the hops (over the navigation graph) from the start viewpoint and from
the stop viewpoint to the nearest viewpoint that sees the goal object (the REVERIE success
set, from the BBox files), the number of moves taken, and whether the stop lies in a region
with the goal viewpoint's room label. Prints the distributions in percent of instructions.

With --start-only it reads no submission and prints what the start viewpoint offers: the
share of items whose goal room label is the start's, or is seen from the start (a visible
viewpoint within 10 m carries it), and the share of first moves that bring the agent closer
to the goal, for the neighbour whose direction sees most of the goal room and for a random
neighbour.

Usage: scripts/reverie_stops.py [--data ROOT] [--split val_unseen] PREDS.json
       scripts/reverie_stops.py [--data ROOT] [--split train] --start-only
"""
import argparse
import collections
import glob
import json
import math
import os
import sys


def load_graphs(root, scans):
    graphs = {}
    for scan in scans:
        nodes = json.load(open(f"{root}/connectivity/{scan}_connectivity.json"))
        ids = [n["image_id"] for n in nodes]
        pos = {n["image_id"]: (n["pose"][3], n["pose"][7], n["pose"][11]) for n in nodes}
        adj, vis = {}, {}
        for n in nodes:
            if not n["included"]:
                continue
            adj[n["image_id"]] = [ids[j] for j, u in enumerate(n["unobstructed"]) if u and nodes[j]["included"]]
            vis[n["image_id"]] = [ids[j] for j, v in enumerate(n["visible"]) if v and nodes[j]["included"]]
        graphs[scan] = (pos, adj, vis)
    return graphs


def hops_from(adj, sources):
    dist = {s: 0 for s in sources}
    frontier = list(sources)
    while frontier:
        nxt = []
        for u in frontier:
            for v in adj.get(u, ()):
                if v not in dist:
                    dist[v] = dist[u] + 1
                    nxt.append(v)
        frontier = nxt
    return dist


def percent(counter, n, cap):
    out = collections.Counter()
    for k, v in counter.items():
        out[min(k, cap)] += v
    return ", ".join(f"{k if k < cap else str(cap) + '+'}: {100 * v / n:.1f}" for k, v in sorted(out.items()))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--data", default="../shared/data/mp3d")
    ap.add_argument("--split", default="val_unseen")
    ap.add_argument("--start-only", action="store_true")
    ap.add_argument("preds", nargs="?")
    a = ap.parse_args()
    if not a.start_only and not a.preds:
        ap.error("give PREDS.json, or --start-only")
    items = {i["id"]: i for i in json.load(open(f"{a.data}/REVERIE/REVERIE_{a.split}.json"))}
    scans = {i["scan"] for i in items.values()}
    graphs = load_graphs(a.data, scans)
    pano = json.load(open(f"{a.data}/regions/vp2room_label.json"))["pano_info"]
    label = lambda scan, vp: pano.get(scan, {}).get(vp, {}).get("label")
    sees = collections.defaultdict(set)  # (scan, objId) -> viewpoints whose BBox file has it
    for f in glob.glob(f"{a.data}/REVERIE/BBox/*.json"):
        scan, vp = os.path.basename(f)[:-5].split("_", 1)
        if scan in scans:
            for obj in json.load(open(f)).get(vp, {}):
                sees[(scan, int(obj))].add(vp)
    if a.start_only:
        return start_offer(items, graphs, label)
    preds = json.load(open(a.preds))
    start, stop, moves = collections.Counter(), collections.Counter(), collections.Counter()
    in_room = in_room_failed = 0  # stops in a region with the goal's room label (and not a success)
    for p in preds:
        item_id = "_".join(p["instr_id"].split("_")[:2])
        if item_id not in items:
            sys.exit(f"{a.preds}: instr_id '{p['instr_id']}': no item '{item_id}' in REVERIE_{a.split}.json")
        it = items[item_id]
        scan = it["scan"]
        dist = hops_from(graphs[scan][1], sees[(scan, it["objId"])])
        traj = [t[0] for t in p["trajectory"]]
        start[dist.get(traj[0], 99)] += 1
        stop[dist.get(traj[-1], 99)] += 1
        moves[sum(1 for x, y in zip(traj, traj[1:]) if x != y)] += 1
        if label(scan, traj[-1]) == label(scan, it["path"][-1]):
            in_room += 1
            in_room_failed += dist.get(traj[-1], 99) > 0
    n = len(preds)
    print(f"{a.preds}: {n} instructions of REVERIE {a.split}, percent")
    print("hops from the start to the success set:", percent(start, n, 6))
    print("hops from the stop to the success set: ", percent(stop, n, 6))
    print("moves taken:", percent(moves, n, 8))
    print(f"stop in a region with the goal's room label: {100 * in_room / n:.1f} "
          f"(of which failed: {100 * in_room_failed / n:.1f})")


def start_offer(items, graphs, label):
    n = same = seen = best_ok = random_ok = 0
    for it in items.values():
        scan, start, goal = it["scan"], it["path"][0], it["path"][-1]
        pos, adj, vis = graphs[scan]
        goal_label = label(scan, goal)
        if goal_label is None:
            continue
        n += 1
        same += label(scan, start) == goal_label
        p = pos[start]
        rooms = [pos[j] for j in vis[start] if math.dist(p, pos[j]) <= 10 and label(scan, j) == goal_label]
        seen += bool(rooms)
        dist = hops_from(adj, [goal])
        closer = [v for v in adj[start] if dist.get(v, 99) < dist.get(start, 99)]
        random_ok += len(closer) / max(1, len(adj[start]))

        def weight(v):  # the goal room seen within ±40° of the move to v, nearer counts more
            h = math.atan2(pos[v][0] - p[0], pos[v][1] - p[1])
            return sum(1 / (1 + math.dist(p, q)) for q in rooms
                       if math.cos(math.atan2(q[0] - p[0], q[1] - p[1]) - h) >= math.cos(math.radians(40)))
        best = max(adj[start], key=weight, default=None)
        best_ok += best in closer and weight(best) > 0
    print(f"{n} items with a labelled goal viewpoint, percent")
    print(f"goal room label = the start's: {100 * same / n:.1f}; seen from the start: {100 * seen / n:.1f}")
    print(f"first move closer to the goal: the neighbour seeing most of the goal room {100 * best_ok / n:.1f}, "
          f"a random neighbour {100 * random_ok / n:.1f}")


if __name__ == "__main__":
    main()
