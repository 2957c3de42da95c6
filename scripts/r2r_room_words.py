#!/usr/bin/env python3
"""Does an R2R instruction's last room word name the goal's room type? (issue 17)

For each instruction of a split: the last room word in it ("kitchen", "living room", "stairs",
...; the list below, mapped to Matterport3D region codes) against the region label of the
reference path's last viewpoint in regions/vp2room_label.json. Prints the share of instructions
with a room word, the share of those whose last one names the goal's type, and the commonest
mismatches (said, labelled). A stop rule "stop only in the room the instruction names last",
like REVERIE's stop gate, is only worth building where that share is high.

Usage: scripts/r2r_room_words.py [--data ROOT] [--split val_unseen] [--json]
"""
import argparse
import collections
import json
import re
import sys

# Room words and the region code each names; longer phrases are matched first.
ROOM_WORDS = {
    "living room": "l", "dining room": "d", "family room": "f", "laundry room": "j",
    "tv room": "v", "game room": "r", "utility room": "u", "bathroom": "a", "bedroom": "b",
    "closet": "c", "entryway": "e", "foyer": "e", "garage": "g", "hallway": "h", "hall": "h",
    "library": "i", "kitchen": "k", "office": "o", "porch": "p", "stairs": "s",
    "staircase": "s", "stairway": "s", "toilet": "t", "gym": "w", "balcony": "y",
    "lounge": "n", "patio": "x",
}
PATTERN = re.compile(r"\b(" + "|".join(re.escape(w) for w in sorted(ROOM_WORDS, key=len, reverse=True)) + r")\b")


def last_room_code(text):
    matches = PATTERN.findall(text.lower())
    return ROOM_WORDS[matches[-1]] if matches else None


def fail(message):
    print(f"r2r_room_words: {message}", file=sys.stderr)
    sys.exit(1)


def load(path):
    try:
        return json.load(open(path))
    except (OSError, ValueError) as e:
        fail(f"{path}: {e}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", default="../shared/data/mp3d")
    ap.add_argument("--split", default="val_unseen")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    labels_file = f"{a.data}/regions/vp2room_label.json"
    episodes_file = f"{a.data}/R2R/R2R_{a.split}.json"
    labels = load(labels_file).get("pano_info")
    if not isinstance(labels, dict):
        fail(f"{labels_file}: no 'pano_info' object")
    instructions = with_word = named = 0
    mismatches = collections.Counter()
    for i, record in enumerate(load(episodes_file)):
        try:
            scan, goal, texts = record["scan"], record["path"][-1], record["instructions"]
        except (KeyError, IndexError, TypeError):
            fail(f"{episodes_file}: entry {i} lacks 'scan', a non-empty 'path' or 'instructions'")
        label = labels.get(scan, {}).get(goal, {}).get("label")
        for text in texts:
            instructions += 1
            code = last_room_code(text)
            if code is None:
                continue
            with_word += 1
            if code == label:
                named += 1
            else:
                mismatches[f"{code}->{label}"] += 1
    if instructions == 0:
        fail(f"{episodes_file}: no instructions")
    result = {"split": a.split, "instructions": instructions,
              "with_room_word": 100.0 * with_word / instructions,
              "last_names_goal_type": 100.0 * named / with_word if with_word else 0.0,
              "mismatches": dict(mismatches.most_common(10))}
    if a.json:
        print(json.dumps(result))
        return
    print(f"{a.split}: {instructions} instructions, {result['with_room_word']:.1f} % with a room word; "
          f"the last one names the goal's room type in {result['last_names_goal_type']:.1f} % of those")
    print("commonest mismatches (said->labelled, region codes):",
          ", ".join(f"{k} {v}" for k, v in result["mismatches"].items()))


if __name__ == "__main__":
    main()
