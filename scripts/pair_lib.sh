# Sourced by the scripts that run an agent and its WIN counterpart side by side
# (scripts/mp3d_rl_long.sh, rl_stage_seeds.sh, win_grid_sweep.sh): `pair RESULTS` reads PAIR
# (vlnbert, the default: VLN-BERT and WIN + VLN-BERT; stp: TD-STP and WIN + STP) and sets base
# and win (the agents), b and w (their run-folder names), base_label and win_label, chain_pair
# (the PAIR=... prefix of a command line that makes such runs, empty for the default) and
# results (RESULTS, with _stp appended for PAIR=stp), or exits naming a PAIR it does not know.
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
