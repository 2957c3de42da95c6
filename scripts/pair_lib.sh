# Sourced by the scripts that run an agent and its WIN counterpart side by side
# (scripts/mp3d_rl_long.sh, rl_stage_seeds.sh, win_grid_sweep.sh): `pair RESULTS` reads PAIR
# (vlnbert, the default: VLN-BERT and WIN + VLN-BERT; stp: TD-STP and WIN + STP) and sets base
# and win (the agents), b and w (their run-folder names), base_label and win_label, chain_pair
# (the PAIR=... prefix of a command line that makes such runs, empty for the default) and
# results (RESULTS, with _stp appended for PAIR=stp), or exits naming a PAIR it does not know.
# For the scripts that read the pair's RL seeds (scripts/rl_stage_seeds.sh), after they set chain
# and seeds_runs: `seed_run NAME SEED` names a seed's run and `require_seeds SEEDS` exits naming
# the first seed run without report.json. `label_of NAME` prints the label of b or w.
# shellcheck shell=bash disable=SC2034  # the sourcing script reads what pair() sets
pair() {
  results="$1"
  case "${PAIR:-vlnbert}" in
    vlnbert) base=vlnbert win=win-vlnbert base_label=VLN-BERT win_label="WIN + VLN-BERT" chain_pair="" ;;
    stp) base=tdstp win=win-stp base_label=TD-STP win_label="WIN + STP" chain_pair="PAIR=stp " results+=_stp ;;
    *) echo "$(basename "$0"): PAIR must be vlnbert or stp, not '$PAIR'" >&2; exit 1 ;;
  esac
  b="$base" w="${win//-/_}"
}
label_of() {  # label_of NAME: base_label for b, win_label for w
  if [ "$1" = "$b" ]; then echo "$base_label"; else echo "$win_label"; fi
}
seed_run() {  # seed_run NAME SEED: NAME's RL stage with that seed; seed 0 is the chain's own
  : "${chain:?set chain before seed_run}" "${seeds_runs:?set seeds_runs before seed_run}"
  if [ "$2" = 0 ]; then echo "$chain/${1}_rl"; else echo "$seeds_runs/${1}_rl_seed$2"; fi
}
require_seeds() {  # require_seeds SEEDS: both agents' seeds 0..SEEDS-1 have finished, or exit
  local r s run
  for r in "$b" "$w"; do
    for ((s = 0; s < $1; s++)); do
      run="$(seed_run "$r" "$s")"
      [ -f "$run/report.json" ] || { echo "$(basename "$0"): $run/report.json: missing (run ${chain_pair}bash scripts/rl_stage_seeds.sh $chain $seeds_runs first)" >&2; exit 1; }
    done
  done
}
