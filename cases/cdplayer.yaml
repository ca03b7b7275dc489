# The CD-player benchmark of Chahlaoui and Van Dooren's model-reduction collection (NICONET):
# a state-space model brought from another tool, read from a .mat file.
name: cdplayer
description: |
  Swing arm and lens positioning of a CD player: 120 states, 2 inputs, 2 outputs (the
  Chahlaoui-Van Dooren benchmark, file data/CDplayer.mat with its reference Hankel singular
  values). Reduced by balanced truncation to 10 and 20 states, by singular perturbation, and
  by eigenmode truncation; each with its measured H-infinity error.
model:
  type: state_space
  file: data/CDplayer.mat
  inputs: [u1, u2]
  outputs: [y1, y2]
analyses:
  modal: {modes: 12}
  reduce:
    - {method: balanced, order: 10}
    - {method: balanced, order: 20}
    - {method: balanced-dc, order: 20}
    - {method: modal, order: 20}
