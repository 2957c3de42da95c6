#!/usr/bin/env python3
"""Reference R2R evaluator in Python/networkx, following the official formulas.

Used by `winnav bench eval` as the baseline (timing) and as a cross-check (the metric means
must agree with winnav's). Prints one JSON object: {"load_ms", "score_ms", "total_ms",
"count", "metrics": {tl, ne, sr, osr, spl, ndtw, sdtw, cls}}.
"""
import argparse
import json
import math
import os
import time

import networkx as nx


def load_graph(root, scan):
    with open(os.path.join(root, "connectivity", scan + "_connectivity.json")) as f:
        data = json.load(f)
    g = nx.Graph()
    pos = {}
    for item in data:
        if item["included"]:
            pos[item["image_id"]] = (item["pose"][3], item["pose"][7], item["pose"][11])
    for i, item in enumerate(data):
        if not item["included"]:
            continue
        for j, flag in enumerate(item["unobstructed"]):
            if flag and data[j]["included"]:
                a, b = item["image_id"], data[j]["image_id"]
                g.add_edge(a, b, weight=math.dist(pos[a], pos[b]))
    for vp in pos:
        g.add_node(vp)
    return g


def dtw(dist, pred, ref):
    n, m = len(pred), len(ref)
    table = [[math.inf] * (m + 1) for _ in range(n + 1)]
    table[0][0] = 0.0
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            best = min(table[i - 1][j], table[i][j - 1], table[i - 1][j - 1])
            table[i][j] = dist[pred[i - 1]][ref[j - 1]] + best
    return table[n][m]


def length(dist, path):
    return sum(dist[a][b] for a, b in zip(path[:-1], path[1:]))


def score(dist, pred, ref, margin=3.0):
    goal = ref[-1]
    tl = length(dist, pred)
    ne = dist[pred[-1]][goal]
    sr = float(ne < margin)
    osr = float(min(dist[p][goal] for p in pred) < margin)
    shortest = dist[ref[0]][goal]
    spl = sr * shortest / max(tl, shortest, 0.01)
    moves = [p for k, p in enumerate(pred) if k == 0 or p != pred[k - 1]]
    ndtw = math.exp(-dtw(dist, moves, ref) / (len(ref) * margin))
    pc = sum(math.exp(-min(dist[r][p] for p in moves) / margin) for r in ref) / len(ref)
    epl = pc * length(dist, ref)
    denom = epl + abs(epl - length(dist, moves))
    ls = epl / denom if denom > 0 else 0.0
    return {"tl": tl, "ne": ne, "sr": 100 * sr, "osr": 100 * osr, "spl": 100 * spl,
            "ndtw": 100 * ndtw, "sdtw": 100 * sr * ndtw, "cls": 100 * pc * ls}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--data", required=True)
    parser.add_argument("--split", required=True)
    parser.add_argument("--preds", required=True)
    args = parser.parse_args()
    t0 = time.perf_counter()
    with open(os.path.join(args.data, "R2R", "R2R_%s.json" % args.split)) as f:
        episodes = json.load(f)
    refs, scans = {}, {}
    for ep in episodes:
        for k in range(len(ep["instructions"])):
            refs["%s_%d" % (ep["path_id"], k)] = ep["path"]
            scans["%s_%d" % (ep["path_id"], k)] = ep["scan"]
    dists, graphs = {}, {}
    for scan in sorted(set(scans.values())):
        graphs[scan] = load_graph(args.data, scan)
        dists[scan] = dict(nx.all_pairs_dijkstra_path_length(graphs[scan]))
    with open(args.preds) as f:
        preds = json.load(f)
    t1 = time.perf_counter()
    totals = {}
    for item in preds:
        iid = item["instr_id"]
        path = [p[0] for p in item["trajectory"]]
        # The official evaluator's checks: the start, and every move is an edge.
        assert path[0] == refs[iid][0], "%s: does not start at the episode start" % iid
        for a, b in zip(path[:-1], path[1:]):
            assert a == b or graphs[scans[iid]].has_edge(a, b), "%s: %s -> %s is no edge" % (iid, a, b)
        for key, value in score(dists[scans[iid]], path, refs[iid]).items():
            totals[key] = totals.get(key, 0.0) + value
    t2 = time.perf_counter()
    assert len(preds) == len(refs), "every instruction of the split must be present"
    metrics = {k: v / len(preds) for k, v in totals.items()}
    print(json.dumps({"load_ms": 1000 * (t1 - t0), "score_ms": 1000 * (t2 - t1),
                      "total_ms": 1000 * (t2 - t0), "count": len(preds), "metrics": metrics}))


if __name__ == "__main__":
    main()
