# Dex-Net 3.0-style suction dataset (thesis 7.3, 7.7.3, 7.7.4). Shares the database with
# configs/dexnet2.yaml (same objects, both grippers).
# dexnet generate dataset db/ dataset-suction/ --config configs/dexnet3.yaml
seed: 0
objects:
  rescale: min_extent
  rescale_to: 0.04
  rescale_only_shrinks: true
database:
  source: builtin
  grippers: [yumi, suction]
  num_grasps: 100
  max_stable_poses: 5
suction_quality:
  num_samples: 25
  label_threshold: 0.5
dataset:
  gripper: suction
  images_per_pose: 20
  camera:               # Dex-Net 3.0 camera distribution [7.7.3]
    radius_range: [0.5, 0.7]
    polar_range: [0.0314159, 0.314159]
  thumbnail: {crop_size: 96, size: 32}
