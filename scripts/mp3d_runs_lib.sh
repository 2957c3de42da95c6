# Sourced by the Matterport3D training scripts (scripts/reverie_mp3d.sh,
# scripts/mp3d_cosine_runs.sh) after they set `runs` (their first argument's default): reads
# their second and third arguments as MP3D_RUNS (default ../runs/mp3d) and MP3D_ROOT, builds
# what is missing of MP3D_RUNS/mp3d_sem.hdf5 (semantic features) and MP3D_RUNS/loc5 (the 5x5
# Locality Predictor, 2 epochs), and defines train() and finished() (exit naming the first run
# without report.json). MAX_MINUTES stops every train call at a checkpoint after that many
# minutes (rerun to continue). WINNAV names another winnav binary (e.g. a copy that a rebuild
# during a long run leaves alone).
# shellcheck shell=bash
: "${runs:?set runs before sourcing scripts/mp3d_runs_lib.sh}"
W="${WINNAV:-./build/release/winnav}"
mp3d="${2:-../runs/mp3d}"
D="${3:-../shared/data/mp3d}"
F="$mp3d/mp3d_sem.hdf5"
mkdir -p "$runs" "$mp3d"
[ -s "$F" ] || $W features build --data "$D" --kind semantic --out "$F"
[ -f "$mp3d/loc5/best.pt" ] || $W locality train --data "$D" --features "$F" --grid 5 --epochs 2 --threads 1 --out "$mp3d/loc5"
limit=()  # --max-minutes for every train call: MAX_MINUTES minutes per call, if set
if [ -n "${MAX_MINUTES:-}" ]; then limit=(--max-minutes "$MAX_MINUTES"); fi
train() {  # train RUN ARGS...: a fresh `winnav train ARGS` run, or the rest of an interrupted one
  # (a resume reads the run's own config.json; its --data is the one in ARGS, else MP3D_ROOT, and
  # its --nproc the one in ARGS)
  local run="$1"; shift
  if [ -f "$run/report.json" ]; then return; fi
  if [ -f "$run/last.json" ]; then
    local data="$D" previous="" ranks=()  # a resume needs the run's --nproc again
    for a in "$@"; do
      [ "$previous" = --data ] && data="$a"
      [ "$previous" = --nproc ] && ranks=(--nproc "$a")
      previous="$a"
    done
    $W train --data "$data" --out "$run" --resume "${ranks[@]}" "${limit[@]}"
  else
    $W train "$@" "${limit[@]}" --out "$run"
  fi
}
finished() {  # finished RUN_NAME...: exit 1 naming the first of $runs/RUN_NAME without report.json
  local r
  for r in "$@"; do
    [ -f "$runs/$r/report.json" ] || { echo "$(basename "$0"): $runs/$r has not finished (see $runs/$r.log); run the script again to continue it" >&2; exit 1; }
  done
}
