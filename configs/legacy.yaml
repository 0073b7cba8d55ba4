# The first synthetic cameras and the scene sizes tuned for them: with this file every number
# of the study is what it was before the camera presets (tests/test_legacy_cameras.py checks
# it). `make report CONFIG=configs/legacy.yaml` runs the whole study with them; merged over
# configs/default.yaml like any config file.
eye_in_hand:
  camera: legacy_hand
  seam_size: [0.3, 0.6]
  sweeps:
    sigma_px: [0.0, 0.25, 0.5, 1.0, 1.5, 2.0]
    psi_deg: [0.0, 1.0, 2.0, 5.0, 10.0, 15.0, 20.0]
    lens_distance_mm: [0.0, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1000.0, 2000.0]
    known_error_mm: [0.0, 0.1, 0.3, 1.0, 3.0, 10.0]
    joint_sigma_deg: [0.0, 0.01, 0.03, 0.1, 0.3]
    k1: [-1.0, -0.5, -0.2, 0.0, 0.2, 0.5, 1.0]

psi_map:
  camera: legacy_hand

dlt:
  camera: legacy_fixed
  volume: cube
  cube_mm: 300.0

locate:
  camera: legacy_fixed
  volume: cube
  cube_mm: 300.0

triangulation:
  camera: legacy_fixed
  extent_mm: 200.0

handeye:
  camera: legacy_hand
  seam_size: [0.3, 0.6]
  board_rows: 8
  board_cols: 11
  square_mm: 8.0
  view_distance_mm: 450.0
  distortion: k1k2
