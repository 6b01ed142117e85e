# Dex-Net 2.0-style parallel-jaw dataset (thesis 4.1, 4.2.2; DESIGN.md section 5).
# dexnet generate database db/ --config configs/dexnet2.yaml
# dexnet generate dataset db/ dataset-pj/ --config configs/dexnet2.yaml
seed: 0
objects:
  rescale: min_extent   # fit the smallest dimension inside the 5 cm YuMi opening [4.2.2]
  rescale_to: 0.04
  rescale_only_shrinks: true
database:
  source: builtin
  grippers: [yumi, suction]
  num_grasps: 100       # "up to 100 parallel-jaw grasps" per object [4.2.2]
  max_stable_poses: 5
robust_quality:
  metric: ferrari_canny
  num_samples: 25
  label_threshold: 0.002
dataset:
  gripper: yumi
  images_per_pose: 20
  thumbnail: {crop_size: 96, size: 32}
