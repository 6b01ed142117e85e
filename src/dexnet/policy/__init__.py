"""Grasp planning on depth images: observations, candidate samplers, qualities, policies.

>>> obs = dexnet.policy.Observation.create(depth, intrinsics, segmask)   # checks, inpaints
>>> policy = dexnet.policy.load("cem", model)                             # or "igq", ...
>>> action = policy.plan(obs)                                             # GraspAction
>>> action.grasp.centers, action.pose, action.q, action.gripper

Every policy implements ``plan(observation) -> GraspAction`` (:class:`Policy`); the action
holds the image grasp and ``T_camera_grasp`` (OpenCV camera frame, DESIGN.md section 3),
q, the gripper name, timing and the top-k alternatives. Plotting lives in
:mod:`dexnet.viz.plans`, file reading in :mod:`dexnet.render.image_files`. Per-grasp GQ-CNNs
given as model directories are scored with onnxruntime when the directory holds a fresh
model.onnx (:mod:`dexnet.onnx_gqcnn`), so planning need not import torch.
"""

from __future__ import annotations

from dexnet.onnx_gqcnn import OnnxGQCNN, load_onnx_model
from dexnet.policy.action import GraspAction
from dexnet.policy.base import NoGraspFoundError, Policy, ScoredCandidates, select_top_k
from dexnet.policy.candidates import (
    ParallelJawCandidates,
    SuctionCandidates,
    grasp_poses,
    opening_pixels,
    suction_frames,
)
from dexnet.policy.cem import CEMPolicy
from dexnet.policy.composite import CompositePolicy
from dexnet.policy.config import (
    AntipodalSamplerConfig,
    CEMConfig,
    FullyConvolutionalConfig,
    HeuristicConfig,
    MemoryConfig,
    PolicyConfig,
    PushConfig,
    SegmentationConfig,
    SuctionSamplerConfig,
)
from dexnet.policy.fully_conv import (
    DenseQualityFunction,
    DenseScores,
    FullyConvolutionalPolicy,
    GQCNNDenseQuality,
    JawClearanceMap,
)
from dexnet.policy.gmm import GaussianMixture, fit_gmm
from dexnet.policy.image_samplers import antipodal_candidates, depth_edges, suction_candidates
from dexnet.policy.memory import FailureMemory, MemoryPolicy
from dexnet.policy.observation import Observation
from dexnet.policy.ranking import RandomPolicy, RankingPolicy
from dexnet.policy.registry import (
    canonical_name,
    describe_policies,
    load,
    policy_grippers,
    policy_names,
    quality_names,
    requires_model,
)
from dexnet.policy.scoring import (
    GQCNNQuality,
    GraspQualityFunction,
    IGQQuality,
    ImageForceClosureQuality,
    JawClearanceQuality,
    ModelContractError,
    PlanarityCentroidQuality,
)

__all__ = [
    "AntipodalSamplerConfig",
    "CEMConfig",
    "CEMPolicy",
    "CompositePolicy",
    "DenseQualityFunction",
    "DenseScores",
    "FailureMemory",
    "FullyConvolutionalConfig",
    "FullyConvolutionalPolicy",
    "GQCNNDenseQuality",
    "GQCNNQuality",
    "GaussianMixture",
    "GraspAction",
    "GraspQualityFunction",
    "HeuristicConfig",
    "IGQQuality",
    "ImageForceClosureQuality",
    "JawClearanceMap",
    "JawClearanceQuality",
    "MemoryConfig",
    "MemoryPolicy",
    "ModelContractError",
    "NoGraspFoundError",
    "Observation",
    "OnnxGQCNN",
    "ParallelJawCandidates",
    "PlanarityCentroidQuality",
    "Policy",
    "PolicyConfig",
    "PushConfig",
    "RandomPolicy",
    "RankingPolicy",
    "ScoredCandidates",
    "SegmentationConfig",
    "SuctionCandidates",
    "SuctionSamplerConfig",
    "antipodal_candidates",
    "canonical_name",
    "depth_edges",
    "describe_policies",
    "fit_gmm",
    "grasp_poses",
    "load",
    "load_onnx_model",
    "opening_pixels",
    "policy_grippers",
    "policy_names",
    "quality_names",
    "requires_model",
    "select_top_k",
    "suction_candidates",
    "suction_frames",
]
