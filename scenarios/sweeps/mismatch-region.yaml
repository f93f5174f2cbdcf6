name: mismatch-region
description: >-
  Theorem est asks for "sufficiently small" mismatches mu; this study measures how small on the
  paper's tetrahedron (side 70, d² = 4900 m², the mismatches of eq. (muex), max |mu| = 41.12 m²,
  estimator-velocity law). The mismatch vector is multiplied by 33 factors from 0.1 to 21500 (6
  per decade), each run from 20 random initial conditions (initial.seed 0-19: positions uniform in
  a 100 m cube, speeds up to 2 m/s), 40 s each: 660 runs of about 0.25 s (3 min 40 s measured on 2
  cores shared with other work). Success: the estimates converged (max |mu_hat - mu| below 0.1 %
  of max |mu|) and the shape with them (max |e_k| below 0.01 m²). The base's expectations (written
  for 100 s) are cleared. Measured (docs/sweep-mismatch-region.png): every run succeeds up to
  factor 1470 (max |mu| = 6.0e4 m², 12 times d²); 95 % at 2150, 55 % at 3160, 20 % at 4640, none
  from 6810 to 14700; at 21500 8 of 20 diverge and 1 succeeds. A failure is a collapse: |e_k| of
  3000-4900 m² (near d²) with the speeds at zero, the estimator stalled. Convergence slows as mu
  grows (median time to 1 % error 8.8 s up to factor 68, 13 s at 1000, 16 s at 3160). The region
  of attraction in mu is three orders of magnitude wider than the paper's example.
base: paper/tetra-estimator
vary:
  mismatch_scale: [0.1, 0.147, 0.215, 0.316, 0.464, 0.681, 1, 1.47, 2.15, 3.16, 4.64, 6.81, 10, 14.7,
                   21.5, 31.6, 46.4, 68.1, 100, 147, 215, 316, 464, 681, 1000, 1470, 2150, 3160, 4640,
                   6810, 10000, 14700, 21500]
  initial.seed: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19]
scale:
  formation.mismatch: mismatch_scale
set:
  sim.duration: 40
  expect: []
metrics:
  - final.mu_hat_relative_error
  - final.mu_hat_error
  - final.max_abs_squared_error
  - final.max_abs_distance_error
  - final.max_speed
  - final.time_to_1pct
  - final.max_error_norm
  - final.within_estimator_bound
  - analysis.estimator_bound
success:
  - {metric: final.mu_hat_relative_error, below: 1.0e-3}
  - {metric: final.max_abs_squared_error, below: 1.0e-2}
figure:
  x: mismatch_scale
  y: null
  metric: [success, final.max_abs_squared_error]
  title: "Theorem est on the tetrahedron: success rate against mismatch size (20 initial conditions each)"
