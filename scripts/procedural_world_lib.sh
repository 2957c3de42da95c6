# Sourced by the scripts that train on the default procedural world (scripts/procedural_long_runs.sh,
# scripts/mp3d_procedural_init_stp.sh): procedural_world DIR builds what is missing of
#  DIR/world      the world (seed 0: 80 houses), its semantic features and Locality Knowledge;
#  DIR/aug.json   28,666 augmented paths of its train houses (winnav augment --paths 30000 --seed 1);
#  DIR/loc5       a 5x5 Locality Predictor (4 epochs),
# as the demo makes them, in about a minute. Needs W (the winnav binary).
# shellcheck shell=bash
procedural_world() {
  local dir="$1"
  mkdir -p "$dir"
  [ -f "$dir/world/world.json" ] || $W world generate --out "$dir/world" --seed 0
  [ -s "$dir/world/features/sem.hdf5" ] || $W features build --data "$dir/world" --kind semantic --out "$dir/world/features/sem.hdf5"
  [ -d "$dir/world/knowledge" ] || $W knowledge build --data "$dir/world"
  [ -s "$dir/aug.json" ] || $W augment --data "$dir/world" --out "$dir/aug.json" --paths 30000 --seed 1
  [ -f "$dir/loc5/best.pt" ] || $W locality train --data "$dir/world" --features sem --grid 5 --epochs 4 --out "$dir/loc5"
}
