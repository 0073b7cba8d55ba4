# JSON Schema of configs/*.yaml, checked by workflow/rules/common.smk.
$schema: https://json-schema.org/draft/2020-12/schema
title: eyebench experiment config
description: The experiment only (sweeps, trials, seeds, chunking); threads and resources go on the command
  line.
type: object
additionalProperties: false
required:
- base_seed
- bootstrap
- eye_in_hand
- psi_map
- dlt
- locate
- triangulation
- handeye
- uncertainty
properties:
  base_seed:
    type: integer
    description: Base seed; every job's seed is a hash of (base_seed, study, sweep, x, chunk)
    default: 19900401
    minimum: 0
    maximum: 9223372036854775807
  bootstrap:
    type: object
    description: Bootstrap confidence intervals of the summary statistics
    default: {}
    additionalProperties: false
    required:
    - level
    - n_resamples
    properties:
      n_resamples:
        type: integer
        description: Bootstrap resamples per interval
        default: 1000
        minimum: 0
        maximum: 100000
      level:
        type: number
        description: Confidence level
        default: 0.95
        exclusiveMinimum: 0
        maximum: 0.999
  eye_in_hand:
    type: object
    description: 'Eye-in-hand study: PUMA 560 hand camera, weld seams with known height'
    default: {}
    additionalProperties: false
    required:
    - chunks
    - headline
    - n_points
    - nominal
    - scene_seed
    - sweeps
    - trials
    properties:
      camera:
        type: string
        description: 'The hand camera: a preset of eyebench.scenes.presets (image size, focal length, principal point and lens distortion of a real camera; legacy_hand / legacy_fixed are the first synthetic cameras, without distortion, with which configs/legacy.yaml reproduces the old numbers)'
        default: kuka_hand
        enum: [kuka_hand, heikkila_fixed, stereo_left, legacy_hand, legacy_fixed]
      seam_size:
        type: array
        description: Range (min, max) of a planar seam's size as a fraction of the smaller side of the field of view at the seam's distance (the seam is centred on the optical axis; 1.0-1.8 makes seams reach most of the image, the legacy scene used 0.3-0.6)
        default: [1.0, 1.8]
        items:
          type: number
          exclusiveMinimum: 0
          maximum: 5
        minItems: 2
        maxItems: 2
      methods:
        type: array
        description: 'The methods to run (labels as in the tables: method or method/variant; crlb is the Cramer-Rao bound). Omitted: all of them. Dropping one changes no number of the others (their random draws do not depend on it)'
        minItems: 1
        maxItems: 5
        uniqueItems: true
        items:
          type: string
          enum:
          - "paper/printed"
          - "paper/corrected"
          - "paper/corrected_psi0"
          - "opencv"
          - "crlb"
      trials:
        type: integer
        description: Monte-Carlo trials per sweep point (>= 1000 in the default study)
        default: 1000
        minimum: 1
        maximum: 1000000
      chunks:
        type: integer
        description: Jobs per sweep point; trials are split evenly between them
        default: 2
        minimum: 1
        maximum: 1000
      n_points:
        type: integer
        description: Seam points per trial
        default: 20
        minimum: 2
        maximum: 10000
      scene_seed:
        type: integer
        description: Seed of the robot poses shared by all sweep points (common random numbers)
        default: 560
        minimum: 0
        maximum: 9223372036854775807
      nominal:
        type: object
        description: 'Nominal condition: every sweep holds the other parameters here'
        default: {}
        additionalProperties: false
        required:
        - dist_scale
        - joint_sigma_deg
        - k1
        - known_error_mm
        - lens_distance_mm
        - psi_deg
        - sigma_px
        properties:
          sigma_px:
            type: number
            description: Pixel noise standard deviation, px
            default: 0.5
            minimum: 0
            maximum: 10
          psi_deg:
            type: number
            description: Camera roll about the optical axis (the paper's psi), degrees
            default: 5.0
            minimum: -45
            maximum: 45
          lens_distance_mm:
            type: number
            description: Distance of the lens from the base origin in the lens-distance sweep's free-camera
              scene, mm (used only by that sweep's nominal)
            default: 800.0
            minimum: 0
            maximum: 10000
          known_error_mm:
            type: number
            description: Standard deviation of the error in the known coordinate, mm
            default: 0.0
            minimum: 0
            maximum: 100
          joint_sigma_deg:
            type: number
            description: Standard deviation of the joint-angle error, degrees
            default: 0.0
            minimum: 0
            maximum: 5
          k1:
            type: [number, "null"]
            description: Radial distortion coefficient k1 of the lens the pixels are imaged through (OpenCV model, normalised coordinates; unmodelled by the paper's formulas, undistorted by the opencv route); null, the nominal, keeps the camera's own k1 (times dist_scale)
            default: null
            minimum: -1
            maximum: 1
          dist_scale:
            type: number
            description: Factor on the camera's real lens distortion (k1 k2 p1 p2 k3); 0 gives a pinhole camera, 1 the real lens
            default: 1.0
            minimum: 0
            maximum: 3
      sweeps:
        type: object
        description: 'Swept parameters: name -> list of values (one sweep point each). A config file that lists a study''s sweeps runs exactly those: the other sweeps of configs/default.yaml are dropped'
        default: {}
        additionalProperties: false
        minProperties: 1
        properties:
          sigma_px:
            type: array
            description: Pixel noise sweep, px
            default:
            - 0.0
            - 0.25
            - 0.5
            - 1.0
            - 1.5
            - 2.0
            items:
              type: number
              minimum: 0
              maximum: 10
            minItems: 1
            maxItems: 50
            uniqueItems: true
          psi_deg:
            type: array
            description: Camera roll sweep, degrees
            default:
            - 0.0
            - 1.0
            - 2.0
            - 5.0
            - 10.0
            - 15.0
            - 20.0
            items:
              type: number
              minimum: -45
              maximum: 45
            minItems: 1
            maxItems: 50
            uniqueItems: true
          lens_distance_mm:
            type: array
            description: Lens distance from the base origin, mm
            default:
            - 0.0
            - 1.0
            - 3.0
            - 10.0
            - 30.0
            - 100.0
            - 300.0
            - 1000.0
            - 2000.0
            items:
              type: number
              minimum: 0
              maximum: 10000
            minItems: 1
            maxItems: 50
            uniqueItems: true
          known_error_mm:
            type: array
            description: Known-coordinate error sweep, mm
            default:
            - 0.0
            - 0.1
            - 0.3
            - 1.0
            - 3.0
            - 10.0
            items:
              type: number
              minimum: 0
              maximum: 100
            minItems: 1
            maxItems: 50
            uniqueItems: true
          joint_sigma_deg:
            type: array
            description: Joint-angle noise sweep, degrees
            default:
            - 0.0
            - 0.01
            - 0.03
            - 0.1
            - 0.3
            items:
              type: number
              minimum: 0
              maximum: 5
            minItems: 1
            maxItems: 50
            uniqueItems: true
          k1:
            type: array
            description: Sweep of the lens's k1 over the range of real lenses (the three real cameras have k1 from -0.27 to -0.11; the other coefficients stay the camera's)
            default:
            - -0.3
            - -0.2
            - -0.1
            - -0.05
            - 0.0
            - 0.05
            - 0.1
            items:
              type: number
              minimum: -1
              maximum: 1
            minItems: 1
            maxItems: 50
            uniqueItems: true
          dist_scale:
            type: array
            description: Sweep of the factor on the camera's whole real distortion (k1 k2 p1 p2 k3)
            default:
            - 0.0
            - 0.25
            - 0.5
            - 1.0
            - 1.5
            items:
              type: number
              minimum: 0
              maximum: 3
            minItems: 1
            maxItems: 50
            uniqueItems: true
      headline:
        type: object
        description: The representative condition of the headline table
        default: {}
        additionalProperties: false
        required:
        - sweep
        - x
        properties:
          sweep:
            type: string
            description: Sweep of the headline condition
            default: sigma_px
            enum:
            - dist_scale
            - joint_sigma_deg
            - k1
            - known_error_mm
            - lens_distance_mm
            - psi_deg
            - sigma_px
          x:
            type: number
            description: Sweep value of the headline condition (must be one of the sweep's values,
              checked by eyebench.study.plan.check_config)
            minimum: -100000
            maximum: 100000
            default: 0.5
  real_data:
    type: object
    description: Real data sets recorded by others, one list of directories per kind (format of
      each kind in docs/real-data.md), relative to the project root or absolute
    default: {}
    additionalProperties: false
    properties:
      eye_in_hand:
        type: array
        description: 'Eye-in-hand data sets (kind: eye_in_hand), a camera on a robot''s hand and a fixed
          chessboard (dataset.yaml, RobotPosesVec.txt, corners.csv); the study real_eye_in_hand. Also
          eyebench:<name>, a data set shipped in the package (src/eyebench/data/<name>)'
        default: ['eyebench:ali2019_kuka1']
        items: {type: string, description: a directory, minLength: 1, maxLength: 4096, pattern: '^[^\x00]+$'}
        minItems: 1
        maxItems: 20
        uniqueItems: true
      rig:
        type: array
        description: 'Fixed-camera rig data sets (kind: rig), one image of a non-coplanar rig with
          known points; the study real_rig'
        default: ["eyebench:heikkila1997"]
        items: {type: string, description: a directory, minLength: 1, maxLength: 4096, pattern: '^[^\x00]+$'}
        minItems: 1
        maxItems: 20
        uniqueItems: true
      stereo:
        type: array
        description: 'Stereo data sets (kind: stereo), chessboard pairs of two fixed cameras; the
          study real_stereo'
        default: ["eyebench:opencv_stereo"]
        items: {type: string, description: a directory, minLength: 1, maxLength: 4096, pattern: '^[^\x00]+$'}
        minItems: 1
        maxItems: 20
        uniqueItems: true
  real_eye_in_hand:
    type: object
    description: The real eye-in-hand study (one deterministic job over the data sets of real_data.eye_in_hand)
    default: {}
    additionalProperties: false
    properties:
      folds:
        type:
        - integer
        - 'null'
        description: Held-out views per data set, evenly spaced over the views (null, the default, holds
          out every view in turn; fewer make a quick run)
        default: null
        minimum: 1
        maximum: 100000
  psi_map:
    type: object
    description: The psi = 0 error map over the image (one deterministic job)
    default: {}
    additionalProperties: false
    required:
    - grid_u
    - grid_v
    - psi_deg
    properties:
      camera:
        type: string
        description: 'The hand camera of the map: a preset of eyebench.scenes.presets (image size, focal length, principal point and lens distortion of a real camera; legacy_hand / legacy_fixed are the first synthetic cameras, without distortion, with which configs/legacy.yaml reproduces the old numbers)'
        default: kuka_hand
        enum: [kuka_hand, heikkila_fixed, stereo_left, legacy_hand, legacy_fixed]
      grid_u:
        type: integer
        description: Grid columns over the image width
        default: 64
        minimum: 2
        maximum: 2000
      grid_v:
        type: integer
        description: Grid rows over the image height
        default: 48
        minimum: 2
        maximum: 2000
      psi_deg:
        type: array
        description: Camera rolls of the map panels, degrees
        default:
        - 5.0
        - 10.0
        - 20.0
        items:
          type: number
          minimum: -45
          maximum: 45
        minItems: 1
        maxItems: 6
        uniqueItems: true
  dlt:
    type: object
    description: 'Fixed-camera calibration study: the paper''s DLT (a34 = 1) against the baselines'
    default: {}
    additionalProperties: false
    required:
    - chunks
    - headline
    - n_test
    - nominal
    - sweeps
    - trials
    properties:
      camera:
        type: string
        description: 'The fixed camera: a preset of eyebench.scenes.presets (image size, focal length, principal point and lens distortion of a real camera; legacy_hand / legacy_fixed are the first synthetic cameras, without distortion, with which configs/legacy.yaml reproduces the old numbers)'
        default: heikkila_fixed
        enum: [kuka_hand, heikkila_fixed, stereo_left, legacy_hand, legacy_fixed]
      volume:
        type: string
        description: 'Where the points are drawn: frustum (over image_fill of each image side, in a slab depth_mm thick around the base origin: the points cover the image) or cube (uniform in a cube of side cube_mm around the base origin: the legacy scene)'
        default: frustum
        enum: [frustum, cube]
      depth_mm:
        type: number
        description: Thickness along the optical axis of the frustum slab the points are drawn from (volume frustum), mm
        default: 300.0
        exclusiveMinimum: 0
        maximum: 1999
      image_fill:
        type: number
        description: Fraction of each image side the points span (volume frustum)
        default: 0.9
        exclusiveMinimum: 0
        maximum: 1
      cube_mm:
        type: number
        description: Side of the cube the points are drawn from (volume cube), mm
        default: 300.0
        exclusiveMinimum: 0
        maximum: 10000
      methods:
        type: array
        description: 'The methods to run (labels as in the tables: method or method/variant; crlb is the Cramer-Rao bound). Omitted: all of them. Dropping one changes no number of the others (their random draws do not depend on it)'
        minItems: 1
        maxItems: 5
        uniqueItems: true
        items:
          type: string
          enum:
          - "paper"
          - "normalized"
          - "gold"
          - "opencv"
          - "crlb"
      trials:
        type: integer
        description: Monte-Carlo trials per sweep point (>= 1000 in the default study)
        default: 1000
        minimum: 1
        maximum: 1000000
      chunks:
        type: integer
        description: Jobs per sweep point; trials are split evenly between them
        default: 2
        minimum: 1
        maximum: 1000
      n_test:
        type: integer
        description: Held-out test points per trial
        default: 50
        minimum: 1
        maximum: 10000
      nominal:
        type: object
        description: 'Nominal condition: every sweep holds the other parameters here'
        default: {}
        additionalProperties: false
        required:
        - n_points
        - origin_depth_mm
        - sigma_px
        - unit_scale
        properties:
          n_points:
            type: integer
            description: Calibration points (a whole number; 20.0 is accepted)
            default: 20
            minimum: 6
            maximum: 10000
          sigma_px:
            type: number
            description: Pixel noise standard deviation of the calibration images, px
            default: 0.5
            minimum: 0
            maximum: 10
          origin_depth_mm:
            type: number
            description: Signed depth of the world origin along the optical axis, mm
            default: 1000.0
            minimum: -100000
            maximum: 100000
          unit_scale:
            type: number
            description: 'World units per mm (1: mm, 0.001: m)'
            default: 1.0
            exclusiveMinimum: 0
            maximum: 1000
      sweeps:
        type: object
        description: 'Swept parameters: name -> list of values (one sweep point each). A config file that lists a study''s sweeps runs exactly those: the other sweeps of configs/default.yaml are dropped'
        default: {}
        additionalProperties: false
        minProperties: 1
        properties:
          n_points:
            type: array
            description: Calibration point count sweep (whole numbers; 8.0 is accepted)
            default:
            - 6.0
            - 8.0
            - 12.0
            - 20.0
            - 50.0
            - 100.0
            - 200.0
            items:
              type: integer
              minimum: 6
              maximum: 10000
            minItems: 1
            maxItems: 50
            uniqueItems: true
          sigma_px:
            type: array
            description: Pixel noise sweep, px
            default:
            - 0.0
            - 0.25
            - 0.5
            - 1.0
            - 2.0
            items:
              type: number
              minimum: 0
              maximum: 10
            minItems: 1
            maxItems: 50
            uniqueItems: true
          origin_depth_mm:
            type: array
            description: World origin depth sweep, mm
            default:
            - -1000.0
            - -100.0
            - -10.0
            - -1.0
            - 0.0
            - 1.0
            - 10.0
            - 100.0
            - 1000.0
            - 3000.0
            items:
              type: number
              minimum: -100000
              maximum: 100000
            minItems: 1
            maxItems: 50
            uniqueItems: true
          unit_scale:
            type: array
            description: Unit of the world coordinates, mm per unit
            default:
            - 0.001
            - 1.0
            items:
              type: number
              minimum: 1.0e-09
              maximum: 1000
            minItems: 1
            maxItems: 50
            uniqueItems: true
      headline:
        type: object
        description: The representative condition of the headline table
        default: {}
        additionalProperties: false
        required:
        - sweep
        - x
        properties:
          sweep:
            type: string
            description: Sweep of the headline condition
            default: n_points
            enum:
            - n_points
            - origin_depth_mm
            - sigma_px
            - unit_scale
          x:
            type: number
            description: Sweep value of the headline condition (must be one of the sweep's values,
              checked by eyebench.study.plan.check_config)
            minimum: -100000
            maximum: 100000
            default: 20.0
  locate:
    type: object
    description: Single-image location with one known coordinate (section 3.2)
    default: {}
    additionalProperties: false
    required:
    - chunks
    - headline
    - n_cal
    - n_test
    - nominal
    - sweeps
    - trials
    properties:
      camera:
        type: string
        description: 'The fixed camera: a preset of eyebench.scenes.presets (image size, focal length, principal point and lens distortion of a real camera; legacy_hand / legacy_fixed are the first synthetic cameras, without distortion, with which configs/legacy.yaml reproduces the old numbers)'
        default: heikkila_fixed
        enum: [kuka_hand, heikkila_fixed, stereo_left, legacy_hand, legacy_fixed]
      volume:
        type: string
        description: 'Where the points are drawn: frustum (over image_fill of each image side, in a slab depth_mm thick around the base origin: the points cover the image) or cube (uniform in a cube of side cube_mm around the base origin: the legacy scene)'
        default: frustum
        enum: [frustum, cube]
      depth_mm:
        type: number
        description: Thickness along the optical axis of the frustum slab the points are drawn from (volume frustum), mm
        default: 300.0
        exclusiveMinimum: 0
        maximum: 1999
      image_fill:
        type: number
        description: Fraction of each image side the points span (volume frustum)
        default: 0.9
        exclusiveMinimum: 0
        maximum: 1
      cube_mm:
        type: number
        description: Side of the cube the points are drawn from (volume cube), mm
        default: 300.0
        exclusiveMinimum: 0
        maximum: 10000
      methods:
        type: array
        description: 'The methods to run (labels as in the tables: method or method/variant; crlb is the Cramer-Rao bound). Omitted: all of them. Dropping one changes no number of the others (their random draws do not depend on it)'
        minItems: 1
        maxItems: 4
        uniqueItems: true
        items:
          type: string
          enum:
          - "paper"
          - "gold"
          - "true"
          - "crlb"
      trials:
        type: integer
        description: Monte-Carlo trials per sweep point (>= 1000 in the default study)
        default: 1000
        minimum: 1
        maximum: 1000000
      chunks:
        type: integer
        description: Jobs per sweep point; trials are split evenly between them
        default: 2
        minimum: 1
        maximum: 1000
      n_cal:
        type: integer
        description: Calibration points per trial
        default: 20
        minimum: 6
        maximum: 10000
      n_test:
        type: integer
        description: Located points per trial
        default: 20
        minimum: 1
        maximum: 10000
      nominal:
        type: object
        description: 'Nominal condition: every sweep holds the other parameters here'
        default: {}
        additionalProperties: false
        required:
        - known_error_mm
        - sigma_px
        properties:
          sigma_px:
            type: number
            description: Pixel noise of the calibration and measurement images, px
            default: 0.5
            minimum: 0
            maximum: 10
          known_error_mm:
            type: number
            description: Standard deviation of the error in the known coordinate, mm
            default: 0.0
            minimum: 0
            maximum: 100
      sweeps:
        type: object
        description: 'Swept parameters: name -> list of values (one sweep point each). A config file that lists a study''s sweeps runs exactly those: the other sweeps of configs/default.yaml are dropped'
        default: {}
        additionalProperties: false
        minProperties: 1
        properties:
          sigma_px:
            type: array
            description: Pixel noise sweep, px
            default:
            - 0.0
            - 0.25
            - 0.5
            - 1.0
            - 2.0
            items:
              type: number
              minimum: 0
              maximum: 10
            minItems: 1
            maxItems: 50
            uniqueItems: true
          known_error_mm:
            type: array
            description: Known-coordinate error sweep, mm
            default:
            - 0.0
            - 0.3
            - 1.0
            - 3.0
            - 10.0
            items:
              type: number
              minimum: 0
              maximum: 100
            minItems: 1
            maxItems: 50
            uniqueItems: true
      headline:
        type: object
        description: The representative condition of the headline table
        default: {}
        additionalProperties: false
        required:
        - sweep
        - x
        properties:
          sweep:
            type: string
            description: Sweep of the headline condition
            default: sigma_px
            enum:
            - known_error_mm
            - sigma_px
          x:
            type: number
            description: Sweep value of the headline condition (must be one of the sweep's values,
              checked by eyebench.study.plan.check_config)
            minimum: -100000
            maximum: 100000
            default: 0.5
  triangulation:
    type: object
    description: Two-camera triangulation study
    default: {}
    additionalProperties: false
    required:
    - chunks
    - extent_mm
    - headline
    - n_points
    - nominal
    - sweeps
    - trials
    properties:
      camera:
        type: string
        description: 'Both cameras of the stereo rig: a preset of eyebench.scenes.presets (image size, focal length, principal point and lens distortion of a real camera; legacy_hand / legacy_fixed are the first synthetic cameras, without distortion, with which configs/legacy.yaml reproduces the old numbers)'
        default: stereo_left
        enum: [kuka_hand, heikkila_fixed, stereo_left, legacy_hand, legacy_fixed]
      methods:
        type: array
        description: 'The methods to run (labels as in the tables: method or method/variant; crlb is the Cramer-Rao bound). Omitted: all of them. Dropping one changes no number of the others (their random draws do not depend on it)'
        minItems: 1
        maxItems: 11
        uniqueItems: true
        items:
          type: string
          enum:
          - "paper"
          - "opencv"
          - "midpoint"
          - "optimal"
          - "mid2"
          - "wmid2"
          - "lindstrom"
          - "mrcal/mid2"
          - "mrcal/wmid2"
          - "mrcal/lindstrom"
          - "crlb"
      trials:
        type: integer
        description: Monte-Carlo trials per sweep point (>= 1000 in the default study)
        default: 1000
        minimum: 1
        maximum: 1000000
      chunks:
        type: integer
        description: Jobs per sweep point; trials are split evenly between them
        default: 2
        minimum: 1
        maximum: 1000
      n_points:
        type: integer
        description: Points per trial
        default: 10
        minimum: 1
        maximum: 10000
      extent_mm:
        type: number
        description: Side of the cube the points are drawn from, mm (400 is the largest cube in view of both stereo_left cameras at every default sweep point; the legacy scene used 200)
        default: 400.0
        exclusiveMinimum: 0
        maximum: 10000
      nominal:
        type: object
        description: 'Nominal condition: every sweep holds the other parameters here'
        default: {}
        additionalProperties: false
        required:
        - convergence_deg
        - distance_mm
        - sigma_px
        properties:
          sigma_px:
            type: number
            description: Pixel noise standard deviation, px
            default: 0.5
            minimum: 0
            maximum: 10
          convergence_deg:
            type: number
            description: Total convergence angle between the optical axes, degrees
            default: 30.0
            exclusiveMinimum: 0
            maximum: 170
          distance_mm:
            type: number
            description: Working distance from the baseline midpoint to the volume centre, mm
            default: 1000.0
            exclusiveMinimum: 0
            maximum: 100000
      sweeps:
        type: object
        description: 'Swept parameters: name -> list of values (one sweep point each). A config file that lists a study''s sweeps runs exactly those: the other sweeps of configs/default.yaml are dropped'
        default: {}
        additionalProperties: false
        minProperties: 1
        properties:
          sigma_px:
            type: array
            description: Pixel noise sweep, px
            default:
            - 0.0
            - 0.25
            - 0.5
            - 1.0
            - 2.0
            items:
              type: number
              minimum: 0
              maximum: 10
            minItems: 1
            maxItems: 50
            uniqueItems: true
          convergence_deg:
            type: array
            description: Convergence angle sweep (narrow to wide baseline), degrees
            default:
            - 2.0
            - 5.0
            - 10.0
            - 20.0
            - 30.0
            - 60.0
            - 90.0
            - 120.0
            items:
              type: number
              minimum: 0.001
              maximum: 170
            minItems: 1
            maxItems: 50
            uniqueItems: true
          distance_mm:
            type: array
            description: Working distance sweep, mm
            default:
            - 750.0
            - 1000.0
            - 1500.0
            - 2000.0
            - 3000.0
            - 4000.0
            items:
              type: number
              minimum: 1
              maximum: 100000
            minItems: 1
            maxItems: 50
            uniqueItems: true
      headline:
        type: object
        description: The representative condition of the headline table
        default: {}
        additionalProperties: false
        required:
        - sweep
        - x
        properties:
          sweep:
            type: string
            description: Sweep of the headline condition
            default: sigma_px
            enum:
            - convergence_deg
            - distance_mm
            - sigma_px
          x:
            type: number
            description: Sweep value of the headline condition (must be one of the sweep's values,
              checked by eyebench.study.plan.check_config)
            minimum: -100000
            maximum: 100000
            default: 0.5
  handeye:
    type: object
    description: 'Eye-in-hand end to end: hand-camera calibration (intrinsics, OpenCV hand-eye methods) and the seam error with the estimated parameters'
    default: {}
    additionalProperties: false
    required:
    - board_center_mm
    - board_cols
    - board_rows
    - chunks
    - distortion
    - headline
    - max_f_deviation
    - n_meas_poses
    - n_points
    - nominal
    - rms_factor
    - square_mm
    - sweeps
    - trials
    - view_distance_mm
    properties:
      camera:
        type: string
        description: 'The hand camera: a preset of eyebench.scenes.presets (image size, focal length, principal point and lens distortion of a real camera; legacy_hand / legacy_fixed are the first synthetic cameras, without distortion, with which configs/legacy.yaml reproduces the old numbers)'
        default: kuka_hand
        enum: [kuka_hand, heikkila_fixed, stereo_left, legacy_hand, legacy_fixed]
      seam_size:
        type: array
        description: Range (min, max) of a planar seam's size as a fraction of the smaller side of the field of view at the seam's distance (the seam is centred on the optical axis; 1.0-1.8 makes seams reach most of the image, the legacy scene used 0.3-0.6)
        default: [1.0, 1.8]
        items:
          type: number
          exclusiveMinimum: 0
          maximum: 5
        minItems: 2
        maxItems: 2
      methods:
        type: array
        description: 'The hand-eye methods to run (labels as in the tables; oracle: the true intrinsics and mount). Omitted: all of them. The intrinsic calibration always runs. Dropping one changes no number of the others (their random draws do not depend on it)'
        minItems: 1
        maxItems: 9
        uniqueItems: true
        items:
          type: string
          enum:
          - "TSAI"
          - "PARK"
          - "HORAUD"
          - "ANDREFF"
          - "DANIILIDIS"
          - "SHAH"
          - "LI"
          - "REPROJ(PARK)"
          - "oracle"
      trials:
        type: integer
        description: Monte-Carlo trials per sweep point (each a full calibration, 0.1-0.2 s)
        default: 40
        minimum: 1
        maximum: 1000000
      chunks:
        type: integer
        description: Jobs per sweep point; trials are split evenly between them
        default: 1
        minimum: 1
        maximum: 1000
      board_rows:
        type: integer
        description: Inner corners per chessboard column
        default: 8
        minimum: 2
        maximum: 50
      board_cols:
        type: integer
        description: Inner corners per chessboard row
        default: 11
        minimum: 2
        maximum: 50
      square_mm:
        type: number
        description: Chessboard square edge, mm (20 mm makes the 8 x 11 board fill about two thirds of the kuka_hand image at 450 mm; the legacy scene used 8)
        default: 20.0
        exclusiveMinimum: 0
        maximum: 200
      board_center_mm:
        type: array
        description: Centre of the chessboard (lying flat on the table) in the robot base frame, mm
        default: [450.0, -150.0, -200.0]
        items:
          type: number
          minimum: -2000
          maximum: 2000
        minItems: 3
        maxItems: 3
      view_distance_mm:
        type: number
        description: Lens to board-centre distance of the reference calibration view (straight down), mm
        default: 450.0
        exclusiveMinimum: 0
        maximum: 2000
      n_meas_poses:
        type: integer
        description: Measurement poses per trial (one seam each)
        default: 2
        minimum: 1
        maximum: 100
      n_points:
        type: integer
        description: Seam points per measurement pose
        default: 20
        minimum: 2
        maximum: 10000
      distortion:
        type: string
        description: Distortion terms estimated by the intrinsic calibration; auto is the full k1k2p1p2k3 for a camera with lens distortion and k1k2 for the distortion-free legacy camera
        default: auto
        enum: [auto, none, k1k2, k1k2p1p2k3]
      rms_factor:
        type: number
        description: A calibration is flagged when its RMS exceeds rms_factor * sqrt(2) * calib_sigma_px + 0.02 px
        default: 2.0
        exclusiveMinimum: 1
        maximum: 100
      max_f_deviation:
        type: number
        description: A calibration is flagged when fx or fy is further than this (relative) from the datasheet value
        default: 0.2
        exclusiveMinimum: 0
        maximum: 10
      nominal:
        type: object
        description: 'Nominal condition: every sweep holds the other parameters here'
        default: {}
        additionalProperties: false
        required:
        - calib_sigma_px
        - jitter_mm
        - joint_sigma_deg
        - known_error_mm
        - meas_sigma_px
        - n_poses
        - psi_deg
        - rot_spread_deg
        properties:
          calib_sigma_px:
            type: number
            description: Pixel noise of the chessboard corners, px
            default: 0.2
            minimum: 0
            maximum: 10
          meas_sigma_px:
            type: number
            description: Pixel noise of the seam points, px
            default: 0.5
            minimum: 0
            maximum: 10
          joint_sigma_deg:
            type: number
            description: Standard deviation of the reported joint angles (calibration and measurement), degrees
            default: 0.01
            minimum: 0
            maximum: 5
          n_poses:
            type: integer
            description: Calibration poses (a whole number >= 1, 10.0 is accepted; hand-eye needs >= 3)
            default: 10.0
            minimum: 1
            maximum: 200
          rot_spread_deg:
            type: number
            description: Largest rotation of a calibration pose from the reference view, about a random axis through the board centre, degrees
            default: 30.0
            minimum: 0
            maximum: 60
          jitter_mm:
            type: number
            description: Largest shift of a calibration pose along each base axis, mm
            default: 30.0
            minimum: 0
            maximum: 100
          known_error_mm:
            type: number
            description: Standard deviation of the per-trial error of the known seam height, mm
            default: 0.2
            minimum: 0
            maximum: 100
          psi_deg:
            type: number
            description: Measurement camera's paper angle psi drawn uniformly in +-psi_deg, degrees
            default: 5.0
            minimum: 0
            maximum: 45
          axis_cone_deg:
            type: number
            description: Half-angle of the cone of calibration rotation axes around 45 degrees from the vertical (0 - parallel axes, degenerate; 180 - uniform on the sphere), degrees
            default: 180.0
            minimum: 0
            maximum: 180
      sweeps:
        type: object
        description: 'Swept parameters: name -> list of values; "budget" (x unused, [0.0]) is the error budget at the nominal condition. A config file that lists the study''s sweeps runs exactly those: the other sweeps of configs/default.yaml are dropped'
        default: {}
        additionalProperties: false
        minProperties: 1
        properties:
          calib_sigma_px:
            type: array
            description: Chessboard corner noise sweep, px
            default: [0.0, 0.1, 0.2, 0.5, 1.0]
            items: {type: number, minimum: 0, maximum: 10}
            minItems: 1
            maxItems: 50
            uniqueItems: true
          meas_sigma_px:
            type: array
            description: Seam pixel noise sweep, px
            default: [0.0, 0.5, 1.0]
            items: {type: number, minimum: 0, maximum: 10}
            minItems: 1
            maxItems: 50
            uniqueItems: true
          joint_sigma_deg:
            type: array
            description: Joint-angle noise sweep, degrees
            default: [0.0, 0.003, 0.01, 0.03, 0.1]
            items: {type: number, minimum: 0, maximum: 5}
            minItems: 1
            maxItems: 50
            uniqueItems: true
          n_poses:
            type: array
            description: Number of calibration poses sweep
            default: [3.0, 5.0, 10.0, 20.0]
            items: {type: integer, minimum: 1, maximum: 200}
            minItems: 1
            maxItems: 50
            uniqueItems: true
          rot_spread_deg:
            type: array
            description: Rotation spread sweep (where TSAI fails silently), degrees
            default: [0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 30.0, 45.0]
            items: {type: number, minimum: 0, maximum: 60}
            minItems: 1
            maxItems: 50
            uniqueItems: true
          jitter_mm:
            type: array
            description: Calibration pose shift sweep (0 defeats ANDREFF and LI), mm
            default: [0.0, 30.0]
            items: {type: number, minimum: 0, maximum: 100}
            minItems: 1
            maxItems: 50
            uniqueItems: true
          known_error_mm:
            type: array
            description: Known-height error sweep, mm
            default: [0.0, 0.2, 1.0]
            items: {type: number, minimum: 0, maximum: 100}
            minItems: 1
            maxItems: 50
            uniqueItems: true
          psi_deg:
            type: array
            description: psi range sweep, degrees
            default: [0.0, 5.0, 20.0]
            items: {type: number, minimum: 0, maximum: 45}
            minItems: 1
            maxItems: 50
            uniqueItems: true
          axis_cone_deg:
            type: array
            description: Axis diversity sweep (where each method stops being determined), degrees
            default: [0.0, 1.0, 2.0, 5.0, 10.0, 20.0, 45.0, 90.0, 180.0]
            items: {type: number, minimum: 0, maximum: 180}
            minItems: 1
            maxItems: 50
            uniqueItems: true
          budget:
            type: array
            description: The error budget (one point, x unused)
            default: [0.0]
            items: {type: number, const: 0.0}
            minItems: 1
            maxItems: 1
      headline:
        type: object
        description: The representative condition of the headline table
        default: {}
        additionalProperties: false
        required:
        - sweep
        - x
        properties:
          sweep:
            type: string
            description: Sweep of the headline condition (one of the configured sweeps)
            default: calib_sigma_px
            enum: [calib_sigma_px, meas_sigma_px, joint_sigma_deg, n_poses, rot_spread_deg, jitter_mm,
              known_error_mm, psi_deg, axis_cone_deg, budget]
          x:
            type: number
            description: Sweep value of the headline condition (must be one of the sweep's values,
              checked by eyebench.study.plan.check_config)
            minimum: -100000
            maximum: 100000
            default: 0.2
  uncertainty:
    type: object
    description: Do the error bars tell the truth? Each method's predicted covariance of every measured
      point against its Monte-Carlo spread, on the target studies' scenes (issue 14)
    default: {}
    additionalProperties: false
    required:
    - chunks
    - handeye_setup
    - handeye_trials
    - headline
    - n_points
    - nominal
    - scene_seed
    - sweeps
    - trials
    properties:
      methods:
        type: array
        description: 'The error bars to compute (labels estimator/prediction as in the tables). Omitted:
          all of them'
        minItems: 1
        maxItems: 18
        uniqueItems: true
        items:
          type: string
          enum:
          - paper/propagated
          - paper/crlb
          - opencv/propagated
          - midpoint/propagated
          - optimal/propagated
          - optimal/crlb
          - paper/sigma_hat
          - gold/propagated
          - gold/crlb
          - opencv/opencv_std
          - true/propagated
          - corrected/propagated
          - corrected/crlb
          - corrected_psi0/propagated
          - printed/propagated
          - park/measurement
          - park/calibration
          - reproj_park/refined
      trials:
        type: integer
        description: Monte-Carlo trials per sweep point (the scene fixed, the noise repeated)
        default: 200
        minimum: 2
        maximum: 1000000
      chunks:
        type: integer
        description: Jobs per sweep point; trials are split evenly between them
        default: 1
        minimum: 1
        maximum: 1000
      n_points:
        type: integer
        description: Measured points per scene (held-out points of the calibrations)
        default: 4
        minimum: 1
        maximum: 1000
      scene_seed:
        type: integer
        description: Seed of the scenes (the same points at every sweep point and chunk)
        default: 14
        minimum: 0
        maximum: 2147483647
      handeye_trials:
        type: integer
        description: Trials per sweep point of the hand-eye target (a trial is a full calibration)
        default: 30
        minimum: 2
        maximum: 1000000
      nominal:
        type: object
        description: 'Nominal condition of each target study (copied from its own section: the uncertainty
          study draws its own scenes)'
        default: {}
        additionalProperties: false
        required:
        - eye_in_hand
        - dlt
        - locate
        - triangulation
        - handeye
        properties:
          eye_in_hand:
            type: object
            description: Nominal condition of the eye_in_hand target
            default: {}
            additionalProperties: false
            required:
            - joint_sigma_deg
            - k1
            - known_error_mm
            - psi_deg
            - sigma_px
            properties:
              sigma_px:
                type: number
                description: Pixel noise standard deviation, px
                default: 0.5
                minimum: 0
                maximum: 10
              psi_deg:
                type: number
                description: Camera roll psi of the robot pose, degrees
                default: 5.0
                minimum: -45
                maximum: 45
              known_error_mm:
                type: number
                description: Error (sigma) of the known coordinate, mm
                default: 0.0
                minimum: 0
                maximum: 100
              joint_sigma_deg:
                type: number
                description: Joint-angle noise (sigma) of the reported robot pose, degrees
                default: 0.0
                minimum: 0
                maximum: 10
              k1:
                type: number
                description: Unmodelled radial distortion k1
                default: 0.0
                minimum: -5
                maximum: 5
          dlt:
            type: object
            description: Nominal condition of the dlt target
            default: {}
            additionalProperties: false
            required:
            - n_points
            - origin_depth_mm
            - sigma_px
            - unit_scale
            properties:
              n_points:
                type: number
                description: Calibration points (a whole number >= 6)
                default: 20.0
                minimum: 6
                maximum: 10000
              sigma_px:
                type: number
                description: 'Pixel noise standard deviation, px (> 0: the predictions scale with it)'
                default: 0.5
                minimum: 0
                maximum: 10
              origin_depth_mm:
                type: number
                description: Signed depth of the world origin along the optical axis, mm
                default: 1000.0
                minimum: -100000
                maximum: 100000
              unit_scale:
                type: number
                description: World units per mm
                default: 1.0
                minimum: 1.0e-06
                maximum: 1000000.0
          locate:
            type: object
            description: Nominal condition of the locate target
            default: {}
            additionalProperties: false
            required:
            - known_error_mm
            - n_cal
            - sigma_px
            properties:
              sigma_px:
                type: number
                description: Pixel noise of calibration and test images, px
                default: 0.5
                minimum: 0
                maximum: 10
              known_error_mm:
                type: number
                description: Error (sigma) of the known z, mm
                default: 0.0
                minimum: 0
                maximum: 100
              n_cal:
                type: number
                description: Calibration points (a whole number >= 6)
                default: 20.0
                minimum: 6
                maximum: 10000
          triangulation:
            type: object
            description: Nominal condition of the triangulation target
            default: {}
            additionalProperties: false
            required:
            - convergence_deg
            - distance_mm
            - extent_mm
            - sigma_px
            properties:
              sigma_px:
                type: number
                description: Pixel noise standard deviation, px
                default: 0.5
                minimum: 0
                maximum: 10
              convergence_deg:
                type: number
                description: Convergence angle between the optical axes, degrees
                default: 30.0
                minimum: 0.001
                maximum: 170
              distance_mm:
                type: number
                description: Working distance, mm
                default: 1000.0
                minimum: 1
                maximum: 100000
              extent_mm:
                type: number
                description: Side of the cube the points are drawn from, mm
                default: 200.0
                minimum: 1
                maximum: 10000
          handeye:
            type: object
            description: Nominal condition of the handeye target
            default: {}
            additionalProperties: false
            required:
            - calib_sigma_px
            - jitter_mm
            - joint_sigma_deg
            - known_error_mm
            - meas_sigma_px
            - n_poses
            - psi_deg
            - rot_spread_deg
            properties:
              calib_sigma_px:
                type: number
                description: Chessboard corner noise, px
                default: 0.2
                minimum: 0
                maximum: 10
              meas_sigma_px:
                type: number
                description: Seam pixel noise, px
                default: 0.5
                minimum: 0
                maximum: 10
              joint_sigma_deg:
                type: number
                description: Joint-angle noise, degrees
                default: 0.01
                minimum: 0
                maximum: 10
              n_poses:
                type: number
                description: Calibration poses (a whole number >= 3)
                default: 10.0
                minimum: 3
                maximum: 100
              rot_spread_deg:
                type: number
                description: Rotation spread of the calibration poses, degrees
                default: 30.0
                minimum: 0
                maximum: 60
              jitter_mm:
                type: number
                description: Shift of the calibration poses, mm
                default: 30.0
                minimum: 0
                maximum: 100
              known_error_mm:
                type: number
                description: Known seam height error (per trial), mm
                default: 0.2
                minimum: 0
                maximum: 100
              psi_deg:
                type: number
                description: Range of the measurement camera's psi, degrees
                default: 5.0
                minimum: 0
                maximum: 45
      handeye_setup:
        type: object
        description: Set-up of the hand-eye target (as the handeye study's section)
        default: {}
        additionalProperties: false
        required:
        - board_center_mm
        - board_cols
        - board_rows
        - distortion
        - max_f_deviation
        - n_meas_poses
        - n_points
        - rms_factor
        - square_mm
        - view_distance_mm
        properties:
          board_rows:
            type: integer
            description: Chessboard inner corners per column
            default: 8
            minimum: 2
            maximum: 100
          board_cols:
            type: integer
            description: Chessboard inner corners per row
            default: 11
            minimum: 2
            maximum: 100
          square_mm:
            type: number
            description: Chessboard square side, mm
            default: 8.0
            exclusiveMinimum: 0
            maximum: 1000
          board_center_mm:
            type: array
            description: Board centre in base, mm
            default:
            - 450.0
            - -150.0
            - -200.0
            items:
              type: number
              minimum: -10000
              maximum: 10000
            minItems: 3
            maxItems: 3
          view_distance_mm:
            type: number
            description: Camera distance from the board in the calibration views, mm
            default: 450.0
            exclusiveMinimum: 0
            maximum: 10000
          n_meas_poses:
            type: integer
            description: Measurement poses per trial
            default: 2
            minimum: 1
            maximum: 100
          n_points:
            type: integer
            description: Seam points per measurement pose
            default: 20
            minimum: 1
            maximum: 1000
          distortion:
            type: string
            description: Distortion terms estimated by OpenCV
            default: k1k2
            enum:
            - none
            - k1k2
            - k1k2p1p2k3
          rms_factor:
            type: number
            description: A calibration whose RMS exceeds this times the injected noise is flagged
            default: 2.0
            exclusiveMinimum: 0
            maximum: 100
          max_f_deviation:
            type: number
            description: Largest accepted relative focal-length deviation from the datasheet
            default: 0.2
            exclusiveMinimum: 0
            maximum: 10
      sweeps:
        type: object
        description: 'Swept parameters: <target>__<parameter> -> list of values (a subset of the target
          study''s sweep points). A config file that lists the study''s sweeps runs exactly those'
        default: {}
        additionalProperties: false
        minProperties: 1
        properties:
          eye_in_hand__psi_deg:
            type: array
            description: 'eye_in_hand: camera roll psi of the robot pose, degrees sweep'
            default:
            - 0.0
            - 5.0
            - 20.0
            items:
              type: number
              minimum: -45
              maximum: 45
            minItems: 1
            maxItems: 50
            uniqueItems: true
          eye_in_hand__joint_sigma_deg:
            type: array
            description: 'eye_in_hand: joint-angle noise (sigma) of the reported robot pose, degrees sweep'
            default:
            - 0.0
            - 0.003
            - 0.01
            - 0.1
            items:
              type: number
              minimum: 0
              maximum: 10
            minItems: 1
            maxItems: 50
            uniqueItems: true
          eye_in_hand__k1:
            type: array
            description: 'eye_in_hand: unmodelled radial distortion k1 sweep'
            default:
            - 0.0
            - 0.2
            - 1.0
            items:
              type: number
              minimum: -5
              maximum: 5
            minItems: 1
            maxItems: 50
            uniqueItems: true
          dlt__n_points:
            type: array
            description: 'dlt: calibration points (a whole number >= 6) sweep'
            default:
            - 6.0
            - 8.0
            - 12.0
            - 20.0
            - 50.0
            items:
              type: number
              minimum: 6
              maximum: 10000
            minItems: 1
            maxItems: 50
            uniqueItems: true
          dlt__origin_depth_mm:
            type: array
            description: 'dlt: signed depth of the world origin along the optical axis, mm sweep'
            default:
            - 1.0
            - 10.0
            - 100.0
            - 1000.0
            items:
              type: number
              minimum: -100000
              maximum: 100000
            minItems: 1
            maxItems: 50
            uniqueItems: true
          locate__known_error_mm:
            type: array
            description: 'locate: error (sigma) of the known z, mm sweep'
            default:
            - 0.0
            - 1.0
            - 10.0
            items:
              type: number
              minimum: 0
              maximum: 100
            minItems: 1
            maxItems: 50
            uniqueItems: true
          triangulation__sigma_px:
            type: array
            description: 'triangulation: pixel noise standard deviation, px sweep'
            default:
            - 0.5
            - 2.0
            items:
              type: number
              minimum: 0
              maximum: 10
            minItems: 1
            maxItems: 50
            uniqueItems: true
          triangulation__convergence_deg:
            type: array
            description: 'triangulation: convergence angle between the optical axes, degrees sweep'
            default:
            - 2.0
            - 5.0
            - 10.0
            - 30.0
            - 90.0
            items:
              type: number
              minimum: 0.001
              maximum: 170
            minItems: 1
            maxItems: 50
            uniqueItems: true
          handeye__n_poses:
            type: array
            description: 'handeye: calibration poses (a whole number >= 3) sweep'
            default:
            - 3.0
            - 10.0
            items:
              type: number
              minimum: 3
              maximum: 100
            minItems: 1
            maxItems: 50
            uniqueItems: true
          handeye__rot_spread_deg:
            type: array
            description: 'handeye: rotation spread of the calibration poses, degrees sweep'
            default:
            - 5.0
            - 30.0
            items:
              type: number
              minimum: 0
              maximum: 60
            minItems: 1
            maxItems: 50
            uniqueItems: true
        patternProperties:
          ^(eye_in_hand|dlt|locate|triangulation|handeye)__[a-z0-9_]+$:
            type: array
            description: Another sweep of a target's nominal parameter (run_chunk checks the name)
            items:
              type: number
              minimum: -100000
              maximum: 100000
            minItems: 1
            maxItems: 50
            uniqueItems: true
      headline:
        type: object
        description: A representative condition (the study stays out of the headline table; the plan checks
          it)
        default: {}
        additionalProperties: false
        required:
        - sweep
        - x
        properties:
          sweep:
            type: string
            description: Sweep of the representative condition
            default: triangulation__sigma_px
            enum:
            - eye_in_hand__psi_deg
            - eye_in_hand__joint_sigma_deg
            - eye_in_hand__k1
            - dlt__n_points
            - dlt__origin_depth_mm
            - locate__known_error_mm
            - triangulation__sigma_px
            - triangulation__convergence_deg
            - handeye__n_poses
            - handeye__rot_spread_deg
          x:
            type: number
            description: Its value (one of the sweep's values, checked by eyebench.study.plan.check_config)
            minimum: -100000
            maximum: 100000
            default: 0.5
