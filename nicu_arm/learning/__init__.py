"""Goal-babbling learners of inverse kinematics: MLP, exploration methods, test sets, metrics."""

from nicu_arm.learning.environment import BabblingArm, GuardedArm, Sample
from nicu_arm.learning.evaluation import Evaluator, LearningCurve
from nicu_arm.learning.methods import METHODS, Method, make_method
from nicu_arm.learning.mlp import MLP, Adam
from nicu_arm.learning.model import TrainedModel, load_model
from nicu_arm.learning.run import BabblingRun, Progress
from nicu_arm.learning.test_sets import dense_set, fixed_set, seen_set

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
