# The default study: every sweep varies one parameter around the nominal condition of its
# study; >= 1000 Monte-Carlo trials per sweep point, split into chunks (one job each).
# Threads and resources belong on the command line (snakemake --cores 2), not here.
base_seed: 19900401

bootstrap:
  n_resamples: 1000
  level: 0.95

# Cameras (`camera`): presets of eyebench.scenes.presets, copies of the real cameras of the
# shipped data (image size, focal length, principal point, lens distortion); configs/legacy.yaml
# selects the first synthetic cameras and scene sizes, and reproduces the old numbers.
eye_in_hand:
  trials: 1000
  chunks: 2
  # methods: [paper/printed, paper/corrected, paper/corrected_psi0, opencv, crlb]  # default: all
  camera: kuka_hand
  seam_size: [1.0, 1.8]
  n_points: 20
  scene_seed: 560
  nominal:
    sigma_px: 0.5
    psi_deg: 5.0
    lens_distance_mm: 800.0
    known_error_mm: 0.0
    joint_sigma_deg: 0.0
    k1: null  # the camera's own k1 (times dist_scale)
    dist_scale: 1.0  # the camera's real lens distortion
  sweeps:
    sigma_px: [0.0, 0.25, 0.5, 1.0, 1.5, 2.0]
    psi_deg: [0.0, 1.0, 2.0, 5.0, 10.0, 15.0, 20.0]
    lens_distance_mm: [0.0, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1000.0, 2000.0]
    known_error_mm: [0.0, 0.1, 0.3, 1.0, 3.0, 10.0]
    joint_sigma_deg: [0.0, 0.01, 0.03, 0.1, 0.3]
    k1: [-0.3, -0.2, -0.1, -0.05, 0.0, 0.05, 0.1]  # the range of real lenses
    dist_scale: [0.0, 0.25, 0.5, 1.0, 1.5]
  headline:
    sweep: sigma_px
    x: 0.5

# Real data recorded by others: data set directories per kind, relative to the project root or
# absolute (format of each kind: docs/real-data.md). Default: the project's own copies.
real_data:
  # eyebench:<name> is a data set shipped inside the package (src/eyebench/data/<name>),
  # found wherever the workflow runs
  eye_in_hand: ["eyebench:ali2019_kuka1"]
  rig: ["eyebench:heikkila1997"]
  stereo: ["eyebench:opencv_stereo"]

real_eye_in_hand:
  folds: null  # every view held out in turn

psi_map:
  camera: kuka_hand
  grid_u: 64
  grid_v: 48
  psi_deg: [5.0, 10.0, 20.0]

dlt:
  trials: 1000
  chunks: 2
  # methods: [paper, normalized, gold, opencv, crlb]  # default: all
  camera: heikkila_fixed
  volume: frustum  # points over 90 % of each image side, in a 300 mm slab
  depth_mm: 300.0
  image_fill: 0.9
  n_test: 50
  nominal:
    n_points: 20
    sigma_px: 0.5
    origin_depth_mm: 1000.0
    unit_scale: 1.0
  sweeps:
    n_points: [6.0, 8.0, 12.0, 20.0, 50.0, 100.0, 200.0]
    sigma_px: [0.0, 0.25, 0.5, 1.0, 2.0]
    origin_depth_mm: [-1000.0, -100.0, -10.0, -1.0, 0.0, 1.0, 10.0, 100.0, 1000.0, 3000.0]
    unit_scale: [0.001, 1.0]
  headline:
    sweep: n_points
    x: 20.0

locate:
  trials: 1000
  chunks: 2
  # methods: [paper, gold, true, crlb]  # default: all
  camera: heikkila_fixed
  volume: frustum
  depth_mm: 300.0
  image_fill: 0.9
  n_cal: 20
  n_test: 20
  nominal:
    sigma_px: 0.5
    known_error_mm: 0.0
  sweeps:
    sigma_px: [0.0, 0.25, 0.5, 1.0, 2.0]
    known_error_mm: [0.0, 0.3, 1.0, 3.0, 10.0]
  headline:
    sweep: sigma_px
    x: 0.5

triangulation:
  trials: 1000
  chunks: 2
  # methods: [paper, opencv, midpoint, optimal, crlb]  # default: all
  camera: stereo_left
  n_points: 10
  extent_mm: 400.0  # the largest cube in view of both cameras at every sweep point
  nominal:
    sigma_px: 0.5
    convergence_deg: 30.0
    distance_mm: 1000.0
  sweeps:
    sigma_px: [0.0, 0.25, 0.5, 1.0, 2.0]
    convergence_deg: [2.0, 5.0, 10.0, 20.0, 30.0, 60.0, 90.0, 120.0]
    distance_mm: [750.0, 1000.0, 1500.0, 2000.0, 3000.0, 4000.0]
  headline:
    sweep: sigma_px
    x: 0.5

# Eye-in-hand end to end (issue 5): calibrate the hand camera (intrinsics + OpenCV hand-eye
# methods) from chessboard views at IK-chosen PUMA 560 poses, then measure weld seams with the
# estimated parameters. 40 trials per sweep point keep the study near 2 minutes on 2 cores
# (a trial is a full calibration, 0.1-0.2 s); sweep "budget" (x unused) is the error budget.
handeye:
  trials: 40
  chunks: 1
  # methods: [TSAI, PARK, HORAUD, ANDREFF, DANIILIDIS, SHAH, LI, REPROJ(PARK), oracle]  # default: all
  camera: kuka_hand
  seam_size: [1.0, 1.8]
  board_rows: 8
  board_cols: 11
  square_mm: 20.0
  board_center_mm: [450.0, -150.0, -200.0]
  view_distance_mm: 450.0
  n_meas_poses: 2
  n_points: 20
  distortion: auto  # k1k2p1p2k3 for a distorted camera, k1k2 for the legacy one
  rms_factor: 2.0
  max_f_deviation: 0.2
  nominal:
    calib_sigma_px: 0.2
    meas_sigma_px: 0.5
    joint_sigma_deg: 0.01
    n_poses: 10.0
    rot_spread_deg: 30.0
    jitter_mm: 30.0
    known_error_mm: 0.2
    psi_deg: 5.0
    axis_cone_deg: 180.0
  sweeps:
    calib_sigma_px: [0.0, 0.1, 0.2, 0.5, 1.0]
    joint_sigma_deg: [0.0, 0.003, 0.01, 0.03, 0.1]
    n_poses: [3.0, 5.0, 10.0, 20.0]
    rot_spread_deg: [0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 30.0, 45.0]
    jitter_mm: [0.0, 30.0]
    meas_sigma_px: [0.0, 0.5, 1.0]
    known_error_mm: [0.0, 0.2, 1.0]
    psi_deg: [0.0, 5.0, 20.0]
    axis_cone_deg: [0.0, 1.0, 2.0, 5.0, 10.0, 20.0, 45.0, 90.0, 180.0]
    budget: [0.0]
  headline:
    sweep: calib_sigma_px
    x: 0.2

# Do the error bars tell the truth? (issue 14): each method's predicted covariance of every
# measured point against its Monte-Carlo spread, on the scenes of the other studies (fixed points,
# repeated noise). Sweeps are <target>__<parameter> at a subset of the target study's points;
# nominal.<target> copies the target study's nominal (and set-up) values. ~1 minute of CPU.
uncertainty:
  trials: 200
  chunks: 1
  # methods: [paper/propagated, paper/crlb, ...]  # default: all (see the schema's enum)
  n_points: 4
  scene_seed: 14
  handeye_trials: 30
  nominal:
    eye_in_hand: {sigma_px: 0.5, psi_deg: 5.0, known_error_mm: 0.0, joint_sigma_deg: 0.0, k1: 0.0}
    dlt: {n_points: 20.0, sigma_px: 0.5, origin_depth_mm: 1000.0, unit_scale: 1.0}
    locate: {sigma_px: 0.5, known_error_mm: 0.0, n_cal: 20.0}
    triangulation: {sigma_px: 0.5, convergence_deg: 30.0, distance_mm: 1000.0, extent_mm: 200.0}
    handeye:
      calib_sigma_px: 0.2
      meas_sigma_px: 0.5
      joint_sigma_deg: 0.01
      n_poses: 10.0
      rot_spread_deg: 30.0
      jitter_mm: 30.0
      known_error_mm: 0.2
      psi_deg: 5.0
  handeye_setup:
    board_rows: 8
    board_cols: 11
    square_mm: 8.0
    board_center_mm: [450.0, -150.0, -200.0]
    view_distance_mm: 450.0
    n_meas_poses: 2
    n_points: 20
    distortion: k1k2
    rms_factor: 2.0
    max_f_deviation: 0.2
  sweeps:
    eye_in_hand__joint_sigma_deg: [0.0, 0.003, 0.01, 0.1]
    eye_in_hand__k1: [0.0, 0.2, 1.0]
    eye_in_hand__psi_deg: [0.0, 5.0, 20.0]
    dlt__n_points: [6.0, 8.0, 12.0, 20.0, 50.0]
    dlt__origin_depth_mm: [1.0, 10.0, 100.0, 1000.0]
    locate__known_error_mm: [0.0, 1.0, 10.0]
    triangulation__convergence_deg: [2.0, 5.0, 10.0, 30.0, 90.0]
    triangulation__sigma_px: [0.5, 2.0]
    handeye__rot_spread_deg: [5.0, 30.0]
    handeye__n_poses: [3.0, 10.0]
  headline:
    sweep: triangulation__sigma_px
    x: 0.5
