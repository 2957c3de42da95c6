"""Regenerates tests/data/bad and tests/data/good (run: python3 tests/data/make_data.py)."""
import json, os, copy
root = os.path.dirname(os.path.abspath(__file__))
bad = os.path.join(root, 'bad'); good = os.path.join(root, 'good')
for d in ['connectivity', 'R2R', 'REVERIE', 'BBox', 'objpos', 'regions']:
    os.makedirs(os.path.join(bad, d), exist_ok=True)
os.makedirs(os.path.join(good, 'connectivity'), exist_ok=True)
os.makedirs(os.path.join(good, 'R2R'), exist_ok=True)
os.makedirs(os.path.join(good, 'REVERIE', 'BBox'), exist_ok=True)
os.makedirs(os.path.join(good, 'regions'), exist_ok=True)

def dump(path, obj):
    with open(path, 'w') as f:
        json.dump(obj, f, indent=1)
        f.write('\n')

def pose(x, y, z):
    return [1, 0, 0, x, 0, 1, 0, y, 0, 0, 1, z, 0, 0, 0, 1]

# a valid 3-viewpoint scan: aaa - bbb - ccc in a line, ccc excluded? keep all included
base = [
 {"image_id": "aaa", "pose": pose(0, 0, 1.5), "included": True,
  "visible": [False, True, True], "unobstructed": [False, True, False], "height": 1.5},
 {"image_id": "bbb", "pose": pose(0, 2, 1.5), "included": True,
  "visible": [True, False, True], "unobstructed": [True, False, True], "height": 1.5},
 {"image_id": "ccc", "pose": pose(3, 6, 1.5), "included": True,
  "visible": [True, True, False], "unobstructed": [False, True, False], "height": 1.4},
]
C = os.path.join(bad, 'connectivity')
def conn(name, mutate):
    doc = copy.deepcopy(base); mutate(doc); dump(os.path.join(C, name + '_connectivity.json'), doc)

with open(os.path.join(C, 'notjson_connectivity.json'), 'w') as f: f.write('this is not JSON\n')
text = json.dumps(base, indent=1)
with open(os.path.join(C, 'truncated_connectivity.json'), 'w') as f: f.write(text[:len(text)//2])
open(os.path.join(C, 'empty_connectivity.json'), 'w').close()
conn('imageidtype', lambda d: d[1].__setitem__('image_id', 42))
conn('pose15', lambda d: d[1]['pose'].pop())
conn('posestring', lambda d: d[1]['pose'].__setitem__(7, "2.0"))
conn('poselastrow', lambda d: d[2].__setitem__('pose', pose(3, 6, 1.5)[:12] + [0, 0, 1, 1]))
conn('visiblelen', lambda d: d[2]['visible'].pop())
conn('asymmetric', lambda d: d[2]['unobstructed'].__setitem__(1, False))
conn('selfunobstructed', lambda d: d[1]['unobstructed'].__setitem__(1, True))
conn('duplicateid', lambda d: d[2].__setitem__('image_id', 'aaa'))
conn('missingincluded', lambda d: d[2].pop('included'))
conn('notarray', lambda d: None)
dump(os.path.join(C, 'notarray_connectivity.json'), {"aaa": base[0]})
conn('flagtype', lambda d: d[0]['visible'].__setitem__(2, 1))
# 1e400 overflows a double: no JSON writer should produce it, but a loader must not crash
t = json.dumps(base, indent=1).replace('"pose": [\n   1,', '"pose": [\n   1e400,', 1)
with open(os.path.join(C, 'posehuge_connectivity.json'), 'w') as f: f.write(t)
assert '1e400' in t

# good connectivity + scans.txt (a minimal dataset root)
dump(os.path.join(good, 'connectivity', 'tiny_connectivity.json'), base)
with open(os.path.join(good, 'connectivity', 'scans.txt'), 'w') as f: f.write('tiny\n')

# R2R
r2r_base = [
 {"distance": 2.0, "scan": "tiny", "path_id": 7, "path": ["aaa", "bbb"], "heading": 1.0,
  "instructions": ["go to bbb", "walk forward", "stop at bbb"]},
 {"distance": 7.0, "scan": "tiny", "path_id": 8, "path": ["aaa", "bbb", "ccc"], "heading": 3.5,
  "instructions": ["go to ccc", "walk to the end"]},
]
dump(os.path.join(good, 'R2R', 'R2R_val_seen.json'), r2r_base)
R = os.path.join(bad, 'R2R')
def r2r(name, mutate):
    doc = copy.deepcopy(r2r_base); mutate(doc); dump(os.path.join(R, name + '.json'), doc)
r2r('missing_path', lambda d: d[1].pop('path'))
r2r('path_not_array', lambda d: d[1].__setitem__('path', 'aaa bbb'))
r2r('heading_string', lambda d: d[1].__setitem__('heading', '3.5'))
r2r('instructions_empty', lambda d: d[1].__setitem__('instructions', []))
r2r('duplicate_path_id', lambda d: d[1].__setitem__('path_id', 7))
r2r('negative_distance', lambda d: d[1].__setitem__('distance', -1.25))
r2r('path_id_float', lambda d: d[1].__setitem__('path_id', 8.5))
r2r('path_element_int', lambda d: d[1]['path'].__setitem__(1, 5))
r2r('not_a_list', lambda d: None)
dump(os.path.join(R, 'not_a_list.json'), {"episodes": r2r_base})

# REVERIE
rev_base = [
 {"id": "7_3", "scan": "tiny", "path_id": 7, "path": ["aaa", "bbb"], "heading": 1.0, "objId": 3,
  "instructions": ["find the lamp", "go to the lamp"]},
 {"id": "8_5", "scan": "tiny", "path_id": 8, "path": ["aaa", "bbb", "ccc"], "heading": 0.5,
  "objId": 5, "instructions": ["find the chair"]},
]
dump(os.path.join(good, 'REVERIE', 'REVERIE_val_seen.json'), rev_base)
V = os.path.join(bad, 'REVERIE')
def rev(name, mutate):
    doc = copy.deepcopy(rev_base); mutate(doc); dump(os.path.join(V, name + '.json'), doc)
rev('id_mismatch', lambda d: d[1].__setitem__('id', '8_6'))
rev('objid_float', lambda d: d[1].__setitem__('objId', 1.5))
rev('missing_id', lambda d: d[1].pop('id'))

# BBox
def bbox(vp, objs):
    return {vp: objs}
good_objs = {"3": {"name": "lamp", "visible_pos": [12, 13], "bbox2d": [[10, 20, 30, 40], [0, 0, 5, 6]]},
             "4": {"name": "bath#cabinet", "visible_pos": [], "bbox2d": []}}
dump(os.path.join(good, 'REVERIE', 'BBox', 'tiny_bbb.json'), bbox('bbb', good_objs))
dump(os.path.join(good, 'REVERIE', 'BBox', 'tiny_ccc.json'),
     bbox('ccc', {"5": {"name": "chair", "visible_pos": [0], "bbox2d": [[1, 2, 3, 4]]},
                  "3": {"name": "lamp", "visible_pos": [35], "bbox2d": [[1, 1, 1, 1]]}}))
dump(os.path.join(good, 'REVERIE', 'objpos.json'), {"tiny": {"3": [0.5, 2.0, 1.0], "5": [3, 6.5, 0.2]}})
B = os.path.join(bad, 'BBox')
o = copy.deepcopy(good_objs); o["3"]["visible_pos"][1] = 36
dump(os.path.join(B, 'tiny_view36.json'), bbox('view36', o))
o = copy.deepcopy(good_objs); o["3"]["bbox2d"].pop()
dump(os.path.join(B, 'tiny_boxcount.json'), bbox('boxcount', o))
dump(os.path.join(B, 'tiny_wrongkey.json'), bbox('otherviewpoint', good_objs))
o = copy.deepcopy(good_objs); o["abc"] = o.pop("3")
dump(os.path.join(B, 'tiny_objkey.json'), bbox('objkey', o))
# objpos
dump(os.path.join(bad, 'objpos', 'objpos_2elem.json'), {"tiny": {"3": [0.5, 2.0, 1.0], "5": [3, 6.5]}})
dump(os.path.join(bad, 'objpos', 'objpos_string.json'), {"tiny": {"3": [0.5, "x", 1.0]}})

# room labels
labels = {"label_name": {"a": "bathroom", "b": "bedroom", "k": "kitchen"},
          "label2index": {"a": 0, "b": 1, "k": 2},
          "index2label": {"0": "a", "1": "b", "2": "k"}}
pano = {"tiny": {
  "aaa": {"name": "aaa", "region_index": "0", "position": ["0", "0", "1.5"], "label": "k", "label_index": 2},
  "bbb": {"name": "bbb", "region_index": 3, "position": [0, 2, 1.5], "label": "b", "label_index": 1},
  "ccc": {"name": "ccc", "region_index": "1", "position": ["3", "6", "1.4"], "label": "a"}}}
dump(os.path.join(good, 'regions', 'vp2room_label.json'), {"label_info": labels, "pano_info": pano})
G = os.path.join(bad, 'regions')
def rooms(name, mutate):
    p = copy.deepcopy(pano); mutate(p['tiny']); dump(os.path.join(G, name + '.json'), {"label_info": labels, "pano_info": p})
rooms('unknown_label', lambda t: t['bbb'].__setitem__('label', 'q'))
rooms('label_index_mismatch', lambda t: t['bbb'].__setitem__('label_index', 0))
rooms('region_index_abc', lambda t: t['ccc'].__setitem__('region_index', 'abc'))
rooms('position_2', lambda t: t['aaa']['position'].pop())
