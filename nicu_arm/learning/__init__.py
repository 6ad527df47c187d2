"""Goal-babbling learners of inverse kinematics: MLP, exploration methods, test sets, metrics."""

from nicu_arm.learning.babbling_arm import BabblingArm, GuardedArm, Sample
from nicu_arm.learning.babbling_run import BabblingRun, Progress
from nicu_arm.learning.evaluation import Evaluator, LearningCurve
from nicu_arm.learning.goal_sets import dense_set, fixed_set, seen_set
from nicu_arm.learning.methods import METHODS, Method, make_method
from nicu_arm.learning.mlp import MLP, Adam
from nicu_arm.learning.model import TrainedModel, load_model

__all__ = [
    "METHODS",
    "MLP",
    "Adam",
    "BabblingArm",
    "BabblingRun",
    "Evaluator",
    "GuardedArm",
    "LearningCurve",
    "Method",
    "Progress",
    "Sample",
    "TrainedModel",
    "dense_set",
    "fixed_set",
    "load_model",
    "make_method",
    "seen_set",
]
