"""
==============================
Hand-engineered laser features
==============================

Before features were learnt, laser-based place classification computed
geometric statistics of every scan (Mozos et al. 2005) and fed them to
AdaBoost or an SVM; SPCoGVG (Shi et al. 2013) added a conditional random
field on the GVG. :class:`~sklearn_gvgplace.baselines.LaserScanFeatures`
computes such features for scans of any size. This example shows how a few
of them separate the three classes on a synthetic building, and trains a
supervised SVM on one building to label another.
"""

# %%
# Features of every scan
# ----------------------
import matplotlib.pyplot as plt
import numpy as np
from sklearn.calibration import CalibratedClassifierCV
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.svm import SVC

from sklearn_gvgplace import labeled_accuracy_score
from sklearn_gvgplace.baselines import LaserScanFeatures
from sklearn_gvgplace.datasets import make_buildings

train, test = make_buildings(n_buildings=2, scale=0.3, random_state=0)
features = LaserScanFeatures(max_range=train.max_range)
F = features.fit_transform(train.scans)
names = features.get_feature_names_out()
print(F.shape[1], "features:", ", ".join(names[:8]), "...")

# %%
# Four features by class: the mean beam length and the polygon area grow with
# the room, compactness tells elongated corridors from rooms, and the number
# of gaps counts openings such as doors.
shown = ["beam_mean", "area", "compactness", "gap_count_1"]
fig, axes = plt.subplots(1, len(shown), figsize=(14, 3.8))
classes = [c for c in sorted(train.class_names) if np.any(train.labels == c)]
for ax, name in zip(axes, shown):
    column = F[:, list(names).index(name)]
    ax.boxplot(
        [column[train.labels == c] for c in classes],
        tick_labels=[train.class_names[c] for c in classes],
    )
    ax.set_title(name)
    ax.tick_params(axis="x", labelrotation=20)
fig.suptitle(f"{train.name}: hand-engineered features by class")
fig.tight_layout()

# %%
# A supervised baseline
# ---------------------
# An RBF SVM on the scaled features, with calibrated probabilities (what the
# CRF of SPCoGVG needs), trained on one building and scored on the other.
svm = make_pipeline(
    LaserScanFeatures(max_range=train.max_range),
    StandardScaler(),
    CalibratedClassifierCV(SVC(), ensemble=False),
)
svm.fit(train.scans, train.labels)
y_pred = svm.predict(test.scans)
print(
    f"SVM trained on {train.name}, tested on {test.name}: "
    f"{labeled_accuracy_score(test.labels, y_pred):.3f}"
)
