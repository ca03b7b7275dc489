# LF10: a finite-element model of a vertical stand, as FE codes export it (M, D, K, B, C).
# Benchmark of the Chahlaoui-Van Dooren / MORwiki collection (Oberwolfach "Vertical stand"),
# file data/LF10.mat; its damping is Rayleigh, D = 100 M + 0.01 K, stored in the file.
name: lf10
description: |
  LF10 second-order finite-element benchmark: 18 degrees of freedom (36 first-order states),
  one force input and one displacement output, read from data/LF10.mat with its sparse M, D, K.
  Badly scaled (the first-order state matrix has norm 1.9e13): the model on which Gramians formed
  in full lose their small Hankel singular values. Modal analysis (undamped and damped: every mode
  is overdamped), balanced truncation to orders 2 and 5, singular perturbation to order 5 and a
  second-order modal truncation to 4 modes, each with its measured error against the model as given.
model:
  type: second_order
  file: data/LF10.mat
  inputs: [force]
  outputs: [displacement]
analyses:
  modal: {}
  reduce:
    - {method: balanced, order: 2}
    - {method: balanced, order: 5}
    - {method: balanced-dc, order: 5}
    - {method: modal, order: 4}
