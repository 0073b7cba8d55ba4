# Smoke test: the same DAG as configs/default.yaml (every study, sweep and rule), 2 points per
# sweep and 20 trials, one chunk per sweep point (two for triangulation, so that merging chunks
# is exercised), finishing in under a minute. Merged over configs/default.yaml.
bootstrap:
  n_resamples: 200

eye_in_hand:
  trials: 20
  chunks: 1
  sweeps:
    sigma_px: [0.0, 0.5]
    psi_deg: [0.0, 10.0]
    lens_distance_mm: [0.0, 1000.0]
    known_error_mm: [0.0, 1.0]
    joint_sigma_deg: [0.0, 0.1]
    k1: [-0.3, 0.0]
    dist_scale: [0.0, 1.0]

real_data:  # the shipped sets, as in the default (both fixed-camera studies take seconds)
  rig: ["eyebench:heikkila1997"]
  stereo: ["eyebench:opencv_stereo"]

real_eye_in_hand:
  folds: 2  # of the KUKA set's 30 views (all 30: about 20 s; the tests pin the 30-fold numbers)

psi_map:
  grid_u: 16
  grid_v: 12

dlt:
  trials: 20
  chunks: 1
  sweeps:
    n_points: [8.0, 20.0]
    sigma_px: [0.0, 0.5]
    origin_depth_mm: [0.0, 1000.0]
    unit_scale: [0.001, 1.0]

locate:
  trials: 20
  chunks: 1
  sweeps:
    sigma_px: [0.0, 0.5]
    known_error_mm: [0.0, 1.0]

triangulation:
  trials: 20
  chunks: 2
  sweeps:
    sigma_px: [0.0, 0.5]
    convergence_deg: [10.0, 30.0]
    distance_mm: [1000.0, 2000.0]

handeye:
  trials: 4
  chunks: 1
  n_points: 10
  sweeps:
    calib_sigma_px: [0.0, 0.2]
    joint_sigma_deg: [0.0, 0.01]
    n_poses: [3.0, 10.0]
    rot_spread_deg: [5.0, 30.0]
    jitter_mm: [0.0, 30.0]
    meas_sigma_px: [0.0, 0.5, 1.0]
    known_error_mm: [0.0, 0.2, 1.0]
    psi_deg: [0.0, 5.0, 20.0]
    axis_cone_deg: [0.0, 180.0]
    budget: [0.0]

uncertainty:
  trials: 20
  chunks: 1
  handeye_trials: 2
  sweeps:
    eye_in_hand__joint_sigma_deg: [0.0, 0.01]
    eye_in_hand__k1: [1.0]
    eye_in_hand__psi_deg: [20.0]
    dlt__n_points: [8.0, 20.0]
    dlt__origin_depth_mm: [10.0]
    locate__known_error_mm: [0.0, 1.0]
    triangulation__convergence_deg: [5.0, 30.0]
    triangulation__sigma_px: [0.5]
    handeye__rot_spread_deg: [30.0]
    handeye__n_poses: [10.0]
  headline:
    sweep: triangulation__sigma_px
    x: 0.5
